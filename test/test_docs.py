"""The README documents every parameter each node declares, with its default."""

import math
from pathlib import Path

import pytest

from wrist_singularity.nodes import command_node, controller_node, plant_node

README = (Path(__file__).resolve().parents[1] / 'README.md').read_text()


@pytest.mark.parametrize('module', [command_node, controller_node, plant_node])
def test_every_parameter_is_in_the_readme(module):
    for spec in module.PARAMETERS:
        rows = [line for line in README.splitlines() if line.startswith(f'| `{spec.name}` |')]
        assert rows, f'{spec.name} is missing from the README'
        if isinstance(spec.default, float):
            assert any(f'{spec.default:.4f}'.rstrip('0').rstrip('.') in row
                       or f'{spec.default:.1f}' in row for row in rows), spec.name


def test_readme_states_the_paper_theta_default():
    assert controller_node.PARAMETERS[2].default == pytest.approx(math.pi / 8)
    assert '0.3927 (π/8' in README
