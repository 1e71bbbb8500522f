"""A free tool axis: the task without it, its spare joint, and when freeing it gains nothing."""

import math

from arm_cases import near_miss
import numpy as np
import pytest
from wrist_singularity.core.arm import Arm, DescriptionError, parse_free_axes
from wrist_singularity.core.arm_motion import run
from wrist_singularity.core.hand_input import TwistInput
from wrist_singularity.core.policies import make_policy
from wrist_singularity.core.policies.settings import arm_settings
from wrist_singularity.core.robots import robot_description, ROBOTS, TORCH


@pytest.fixture(scope='module')
def torch():
    robot = ROBOTS['ur5e_torch']
    return Arm(robot_description('ur5e_torch'), robot.base_link, robot.tip_link, ('rz',))


@pytest.fixture(scope='module')
def straight():
    return Arm(robot_description('ur5e'), free_axes=('rz',))


def test_the_torch_tip_is_its_neck_from_the_flange():
    flange = Arm(robot_description('ur5e_torch'))
    tip = Arm(robot_description('ur5e_torch'), tip_link='torch_tip')
    joints = np.array([0.3, -1.3, 1.6, -1.9, 0.5, 0.4])
    position, rotation = flange.pose(joints)
    tip_position, tip_rotation = tip.pose(joints)
    assert np.linalg.norm(tip_position - position) == pytest.approx(0.12, abs=1e-12)
    angle = math.acos(float(rotation[:, 2] @ tip_rotation[:, 2]))
    assert math.degrees(angle) == pytest.approx(30.0, abs=1e-9)
    assert TORCH.tip == 'torch_tip'


@pytest.mark.parametrize('name', ['raw', 'scaled', 'dls', 'pinv', 'nullspace', 'tolerance'])
@pytest.mark.parametrize('twist', [(0.1, 0.0, 0.0, 0.0, 0.0, 0.2), (0.0,) * 6])
def test_a_whole_twist_given_for_the_task_is_refused_with_the_task_size(torch, name, twist):
    # with rz free the task has five components (Arm.task_rates): the six of a twist, moving or
    # not, were a numpy shape error or a zero command taken as it came
    policy = make_policy(name, arm_settings(torch, orientation_tolerance=0.05))
    with pytest.raises(ValueError, match='task_rates needs 5 components, got 6'):
        policy.step(np.array([0.3, -1.3, 1.6, -1.9, 0.5, 0.4]), twist, 0.005)


def test_the_task_is_the_twist_without_the_free_rotation(torch):
    assert torch.task_size == 5 and torch.redundant
    for joints in np.random.default_rng(3).uniform(-2.0, 2.0, (10, 6)):
        rates = np.random.default_rng(4).uniform(-1.0, 1.0, 6)
        twist = torch.jacobian(joints) @ rates
        rotation = torch.pose(joints)[1]
        # the task: the linear twist, then the tool's rotation rates about its x and y
        expected = np.concatenate((twist[:3], (rotation.T @ twist[3:])[:2]))
        assert torch.task_jacobian(joints) @ rates == pytest.approx(expected, abs=1e-12)
        assert torch.task_rates(joints, twist) == pytest.approx(expected, abs=1e-12)
        # a turn about the tool's own axis is no command at all
        spin = np.concatenate((np.zeros(3), rotation[:, 2]))
        assert torch.task_rates(joints, spin) == pytest.approx(np.zeros(5), abs=1e-12)


def test_freeing_the_last_joints_axis_is_warned_and_a_bent_tools_is_not(torch, straight):
    assert 'is the axis of the last joint wrist_3_joint' in straight.free_axis_problem()
    assert torch.free_axis_problem() is None
    assert Arm(robot_description('ur5e')).free_axis_problem() is None


@pytest.mark.parametrize('text, reason', [
    ('rw', r"names \['rw'\]: each must be one of rx, ry, rz"),
    ('rz rz', 'names an axis twice'),
    ('rx, ry, rz', 'frees all three rotations'),
])
def test_bad_free_axes_are_refused_with_the_reason(text, reason):
    with pytest.raises(DescriptionError, match=reason):
        Arm(robot_description('ur5e'), free_axes=parse_free_axes(text))


def test_the_null_space_policies_run_on_six_joints_with_a_free_axis(torch):
    with pytest.raises(ValueError, match='6 task components: it needs exactly 7'):
        make_policy('pinv', arm_settings(Arm(robot_description('ur5e'))))
    joints = np.array([0.3, -1.3, 1.6, -1.9, 0.5, 0.4])
    twist = torch.task_rates(joints, [0.05, -0.02, 0.03, 0.1, 0.0, 0.0])
    for name in ('pinv', 'nullspace'):
        rates = make_policy(name, arm_settings(torch)).step(joints, twist, 0.005).joint_rates
        assert torch.hand_rates(joints, rates) == pytest.approx(twist, abs=1e-9)


def test_a_twist_input_gives_the_task_without_the_free_axis(torch):
    command = TwistInput(0.5, arm=torch)
    joints = np.array([0.3, -1.3, 1.6, -1.9, 0.5, 0.4])
    rotation = torch.pose(joints)[1]
    command.take(tuple([0.0, 0.0, 0.1] + (0.2 * rotation[:, 2]).tolist()), 'base', 0, 0)
    assert command.current(joints, 1, 1) == pytest.approx([0.0, 0.0, 0.1, 0.0, 0.0],
                                                          abs=1e-12)
    command.forget()
    assert command.none == (0.0,) * 5


def test_a_bent_tool_free_about_its_axis_passes_the_near_miss_on_time(torch, straight):
    full = Arm(robot_description('ur5e_torch'), tip_link='torch_tip')
    start, line = near_miss(full)
    whole = run(full, make_policy('scaled', arm_settings(full)), start, line)
    # the whole twist pays for the near miss, as on the straight tool
    assert whole.arrival - line.duration > 0.3
    free = run(torch, make_policy('pinv', arm_settings(torch)), start, line)
    assert free.arrival - line.duration <= 0.05
    assert np.max(free.position_error) < 1e-3
    # the torch's axis: within 0.1 deg of the line's
    assert math.degrees(np.max(free.orientation_error)) < 0.1
    assert np.max(np.abs(free.rates) / np.array(torch.velocity_limits)) <= 1.0 + 1e-9
    # freeing a straight tool's own axis (the last joint's) gains nothing
    start, line = near_miss(Arm(robot_description('ur5e')))
    plain = run(straight, make_policy('pinv', arm_settings(straight)), start, line)
    assert plain.arrival - line.duration > 0.3
