"""ament lint as tests: flake8 (ROS 2 style) and pep257 docstrings."""

from pathlib import Path

from ament_flake8.main import main_with_errors as flake8_main
from ament_pep257.main import main as pep257_main
import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [str(ROOT / name)
           for name in ('wrist_singularity', 'benchmarks', 'test', 'launch', 'setup.py')]


@pytest.mark.linter
def test_flake8():
    status, errors = flake8_main(argv=SOURCES)
    assert status == 0, f'{len(errors)} flake8 errors:\n' + '\n'.join(errors)


@pytest.mark.linter
def test_pep257():
    assert pep257_main(argv=SOURCES) == 0, 'pep257 errors, see the output above'
