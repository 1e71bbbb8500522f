"""The comparison run, end to end: table values against the paper's bands."""

import csv

import pytest

from wrist_singularity.core.policies import WRIST_POLICIES as POLICIES
from wrist_singularity.core.wrist import Wrist
from wrist_singularity.tools import compare
from wrist_singularity.tools.singular_starts import GEOMETRIES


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
    # eq. 2, filtered within singular_band of the set only: about 35 times the limit
    assert float(raw['peak_joint_rate_deg']) > 20 * 60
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


@pytest.mark.parametrize('axes', ['zyz', 'yzy', 'zyzy'])
def test_a_roll_pitch_roll_wrist_leaves_the_default_start_under_every_policy(axes, tmp_path):
    # the plant's default start (pi/2, 0, 0, 0) is exactly the pole of every proper-Euler wrist
    assert compare.main(['--wrist-axes', axes, '--output', str(tmp_path), '--no-sweep']) == 0
    with open(tmp_path / 'comparison.csv') as stream:
        rows = {row['policy']: row for row in csv.DictReader(stream)}
    wrist = Wrist(axes)
    assert set(rows) == {name for name, policy in POLICIES.items()
                         if policy.unsupported(wrist) is None}
    for policy, row in rows.items():
        assert row['limit_exceeded'] == 'False', policy
        assert float(row['max_path_error']) < 0.02, policy


def test_refused_parameters_are_a_reason_and_status_2(tmp_path, capfd):
    status = compare.main(['--wrist-axes', 'zyz', '--initial-positions', '0', '3', '0', '0',
                           '--joint-position-limits', '-1', '1', '-1', '1', '-1', '1', '-1',
                           '1', '--output', str(tmp_path), '--no-sweep'])
    assert status == 2
    error = capfd.readouterr().err
    assert 'initial_positions puts theta outside joint_position_limits' in error
    assert 'Traceback' not in error


@pytest.mark.parametrize('axes', GEOMETRIES)
def test_every_geometry_is_taken_by_the_nodes_compare_starts(axes, context):
    from rclpy.parameter import Parameter

    from wrist_singularity.tools.in_process import InProcessLoop

    geometry = [Parameter('wrist_axes', value=axes)]
    loop = InProcessLoop(context, {'controller': geometry, 'plant': geometry},
                         autostart=False, simulated_time=True, executor='events')
    try:
        expected = 4 if len(axes) == 4 else 3
        assert len(loop.controller.get_parameter('joint_names').value) == 4  # the default

        def states():
            return [record.message() for record in loop.recorder.messages
                    if record.topic == 'joint_states']

        assert loop.spin_until(states, 5.0)
        assert len(states()[0].name) == expected
    finally:
        loop.close()
