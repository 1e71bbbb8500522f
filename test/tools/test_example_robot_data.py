"""
compare on manufacturers' URDFs a user brings: the UR5 and the Panda of example-robot-data.

Optional: skipped where ``example-robot-data`` (PyPI, about 400 MB) is not
installed; CI does not install it.  ``pip install example-robot-data`` runs it.
"""

import csv
import importlib.metadata
from pathlib import Path

import pytest

from wrist_singularity.tools.compare import main

UR5E_REFERENCE = ['0.3', '-1.3', '1.6', '-1.9', '0.5', '0.4']
PANDA_READY = ['0', '-0.785', '0', '-2.356', '0', '1.571', '0.785']
"""Franka's ready pose: the Panda's all-zero pose is outside joint 4's limits."""


def robots_folder():
    try:
        distribution = importlib.metadata.distribution('example-robot-data')
    except importlib.metadata.PackageNotFoundError:
        pytest.skip('example-robot-data is not installed (pip install example-robot-data)')
    return Path(distribution.locate_file('cmeel.prefix/share/example-robot-data/robots'))


def rows_of(folder):
    with open(folder / 'arm_comparison.csv') as stream:
        return list(csv.DictReader(line for line in stream if not line.startswith('#')))


def test_the_ur5_urdf_under_every_policy_and_servos_rule(tmp_path):
    urdf = robots_folder() / 'ur_description' / 'urdf' / 'ur5_robot.urdf'
    assert main(['--urdf', str(urdf), '--reference', *UR5E_REFERENCE,
                 '--output', str(tmp_path)]) == 0
    rows = rows_of(tmp_path)
    cases = {row['case'] for row in rows}
    assert cases == {'line exact', 'line near', 'rotation exact', 'rotation near', 'wrist lost',
                     'start lost', 'start feasible', 'elbow reach', 'elbow retract'}
    scaled = {row['case']: row for row in rows if row['policy'] == 'scaled'}
    servo = {row['case']: row for row in rows if row['policy'] == 'servo'}
    tolerance = {row['case']: row for row in rows if row['policy'] == 'tolerance'}
    for case in ('line exact', 'line near', 'rotation exact', 'rotation near'):
        assert scaled[case]['outcome'] == 'arrived', case
        assert float(scaled[case]['position_error']) < 1.0, case
        assert not servo[case]['outcome'].startswith('arrived'), case
        # the arm issue's goals for the tolerance at 3 deg, on a manufacturer's URDF
        assert float(tolerance[case]['time_lost']) <= 0.05, case
        assert float(tolerance[case]['position_error']) < 1.0, case
        assert float(tolerance[case]['orientation_error']) <= 3.0 + 1e-6, case
        assert float(tolerance[case]['final_orientation_error']) < 0.1, case
    assert tolerance['wrist lost']['outcome'].startswith('followed after 0.')
    assert scaled['start feasible']['outcome'].startswith('followed after 0.0')
    shipped = Path(__file__).resolve().parents[2] / 'docs/results/arm_erd_ur5/arm_comparison.md'
    assert (tmp_path / 'arm_comparison.md').read_text() == shipped.read_text()


def test_the_panda_urdf_runs_from_its_ready_pose_and_says_what_it_leaves_out(tmp_path, capsys):
    urdf = robots_folder() / 'panda_description' / 'urdf' / 'panda.urdf'
    assert main(['--urdf', str(urdf), '--base-link', 'panda_link0', '--tip-link',
                 'panda_hand_tcp', '--reference', *PANDA_READY,
                 '--output', str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert 'panda.urdf: 7 joints, panda_link0 to panda_hand_tcp' in printed
    # the all-zero pose is outside joint 4's range (-176 to -4 deg); the elbow is straight at
    # joint 4 = -27 deg; the wrist is singular with joint 5 at 90 deg and joint 6 at 3.35 rad,
    # which turning joint 6 alone did not find, and the wrist cases were left out
    assert 'left out: start: the all-zero pose is beyond the limits of panda_joint4' in printed
    assert 'cannot straighten' not in printed
    assert 'finds no singular pose' not in printed
    rows = rows_of(tmp_path)
    for row in rows:
        if row['policy'] == 'scaled':
            assert float(row['peak_rate']) <= 1.0 + 1e-9
    elbow = {(row['case'], row['policy']): row for row in rows}
    assert float(elbow['elbow retract', 'nullspace']['smallest']) <= 1e-6
    for policy in ('scaled', 'nullspace', 'tolerance'):
        retract = elbow['elbow retract', policy]
        assert retract['outcome'].startswith('followed after 0.0'), policy
        assert float(retract['position_error']) <= 5.2, policy
        assert float(retract['orientation_error']) <= 2.0, policy
        assert (elbow['elbow reach', policy]['outcome']
                == 'stopped (beyond the reach), 0 % at most'), policy
    # the recommended 7-joint policy within the singular starts' goal, and on time through
    # the wrist singularity
    assert float(elbow['elbow retract', 'nullspace']['position_error']) <= 5.0
    for case in ('line exact', 'line near', 'rotation exact', 'rotation near'):
        assert float(elbow[case, 'nullspace']['time_lost']) <= 0.05, case
    lost = elbow['wrist lost', 'nullspace']
    assert float(lost['smallest']) <= 1e-6
    assert lost['outcome'].startswith('followed after 0.0'), lost['outcome']
    assert float(lost['position_error']) <= 5.0
    assert float(lost['orientation_error']) <= 2.0
    shipped = Path(__file__).resolve().parents[2] / 'docs/results/arm_erd_panda/arm_comparison.md'
    assert (tmp_path / 'arm_comparison.md').read_text() == shipped.read_text()


def shipped_table(folder):
    return (Path(__file__).resolve().parents[2] / 'docs/results' / folder
            / 'arm_comparison.md').read_text()


def test_the_ur5_urdf_from_compares_own_reference_meets_the_goals(tmp_path, capsys):
    # with no --reference, what a user bringing a UR runs first; before, the default pose's
    # passages straightened the elbow, and tolerance stopped on two of the wrist cases
    urdf = robots_folder() / 'ur_description' / 'urdf' / 'ur5_robot.urdf'
    assert main(['--urdf', str(urdf), '--output', str(tmp_path)]) == 0
    assert 'reference pose (rad, --reference to choose one): -1.2 1.2 -1.2 1.2 -1.2 1.2' in (
        capsys.readouterr().out)
    tolerance = {row['case']: row for row in rows_of(tmp_path) if row['policy'] == 'tolerance'}
    for case in ('line exact', 'line near', 'rotation exact', 'rotation near'):
        assert float(tolerance[case]['time_lost']) <= 0.05, case
        assert float(tolerance[case]['position_error']) < 1.0, case
        assert float(tolerance[case]['orientation_error']) <= 3.0 + 1e-6, case
        assert float(tolerance[case]['final_orientation_error']) < 0.1, case
    lost = tolerance['wrist lost']
    assert lost['outcome'].startswith('followed after 0.')
    assert float(lost['position_error']) <= 5.0 and float(lost['orientation_error']) <= 2.0
    assert tolerance['elbow retract']['outcome'].startswith('followed after 0.0')
    assert (tmp_path / 'arm_comparison.md').read_text() == shipped_table('arm_erd_ur5_default')
