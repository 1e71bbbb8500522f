"""A robot's joint names, offsets and directions against the package's convention."""

import math

import numpy as np
import pytest

from wrist_singularity.core.joint_map import joint_map_problem, JointMap

UR = JointMap(('wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint'), (0.5, -math.pi / 2, 0.0),
              (1, -1, 1))


def test_angles_round_trip_through_the_robot_convention():
    joints = np.array([0.3, -0.2, 1.1, 0.0])
    robot = dict(zip(UR.names, UR.robot_angles(joints)))
    assert robot['wrist_1_joint'] == pytest.approx(0.3 + 0.5)
    assert robot['wrist_2_joint'] == pytest.approx(0.2 - math.pi / 2)
    np.testing.assert_allclose(UR.package_joints({**robot, 'elbow_joint': 9.0}), joints)


def test_rates_take_the_direction_and_not_the_offset():
    rates = [0.1, 0.2, -0.3, 0.4]
    assert UR.robot_rates(rates) == [0.1, -0.2, -0.3]
    np.testing.assert_allclose(UR.package_rates(dict(zip(UR.names, UR.robot_rates(rates)))),
                               [0.1, 0.2, -0.3, 0.0])


def test_an_output_gives_joints_outside_the_wrist_zero():
    order = ['shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', 'wrist_1_joint',
             'wrist_2_joint', 'wrist_3_joint']
    assert UR.output([0.1, 0.2, 0.3, 0.0], order) == [0.0, 0.0, 0.0, 0.1, -0.2, 0.3]


def test_three_names_are_a_three_axis_wrist():
    assert not UR.redundant and JointMap().redundant
    with pytest.raises(KeyError):
        UR.package_joints({'wrist_1_joint': 0.0, 'wrist_2_joint': 0.0})


@pytest.mark.parametrize('names, offsets, directions, words', [
    (('a', 'b'), (0.0, 0.0), (1, 1), '3 names'),
    (('a', 'a', 'b'), (0.0, 0.0, 0.0), (1, 1, 1), 'distinct'),
    (('a', 'b', 'c'), (0.0, 0.0), (1, 1, 1), 'one value per joint name'),
    (('a', 'b', 'c'), (0.0, math.nan, 0.0), (1, 1, 1), 'finite'),
    (('a', 'b', 'c'), (0.0, 0.0, 0.0), (1, 0, 1), '+1 or -1'),
])
def test_unusable_mappings_say_why(names, offsets, directions, words):
    assert words in joint_map_problem(names, offsets, directions)
    assert joint_map_problem(('a', 'b', 'c'), (0.0, 0.0, 0.0), (1, -1, 1)) is None
