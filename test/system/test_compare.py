"""The comparison run, end to end: table values against the paper's bands."""

import csv

import pytest

from wrist_singularity.core.policies import POLICIES
from wrist_singularity.tools import compare


@pytest.fixture(scope='module')
def comparison(tmp_path_factory):
    """
    Run the main command once (all policies, no sweep) and read its table.

    :returns: ``(output folder, rows by policy)``
    """
    output = tmp_path_factory.mktemp('comparison')
    assert compare.main(['--output', str(output), '--no-sweep']) == 0
    with open(output / 'comparison.csv') as stream:
        rows = {row['policy']: row for row in csv.DictReader(stream)}
    return output, rows


def test_raw_row_blows_up(comparison):
    _, rows = comparison
    raw = rows['raw']
    assert float(raw['peak_joint_rate_deg']) > 100 * 60
    assert raw['limit_exceeded'] == 'True'
    assert float(raw['max_abs_theta_deg']) == pytest.approx(90.0, abs=0.5)


def test_scaled_row_is_about_1_4_s_late_within_the_limit(comparison):
    _, rows = comparison
    scaled = rows['scaled']
    assert 1.3 <= float(scaled['delay']) <= 1.8
    assert scaled['limit_exceeded'] == 'False'
    assert float(scaled['peak_joint_rate_deg']) <= 60.0 + 1e-6
    assert float(scaled['final_tip_error']) < 0.02
    assert float(scaled['max_path_error']) < 0.05


def test_redundant_row_stays_near_45_deg_on_time(comparison):
    _, rows = comparison
    redundant = rows['redundant']
    assert 40.0 <= float(redundant['max_abs_theta_deg']) <= 50.0
    assert abs(float(redundant['delay'])) <= 0.07
    assert redundant['limit_exceeded'] == 'False'
    assert float(redundant['min_cos_theta']) > 0.6


def test_outputs_are_written(comparison):
    output, _ = comparison
    for name in ('comparison.md', 'fig06_desired_output.png', 'rates_raw.png',
                 'rates_scaled.png', 'rates_redundant.png', 'tip_paths.png'):
        assert (output / name).stat().st_size > 0, name
    for policy in ('raw', 'scaled', 'redundant'):
        assert (output / 'bags' / policy / 'metadata.yaml').is_file()
    table = (output / 'comparison.md').read_text()
    assert table.count('\n') == 2 + len(POLICIES) and '| gradient |' in table
