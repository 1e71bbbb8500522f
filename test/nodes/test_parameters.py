"""
Parameters through the real parameter services (AsyncParameterClient).

A bad value is refused with a reason that ``ros2 param set`` would print, and
the old value stays; a bad value at start stops the node with a clear error.
"""

import math

import pytest
from rcl_interfaces.msg import Log
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient

from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.parameters import ParameterError
from wrist_singularity.nodes.plant_node import PlantNode


def set_remote(loop, node_name, name, value):
    """
    Set one parameter of a node through its parameter service.

    :param loop: the test Loop holding the node
    :param node_name: the remote node's name
    :param name: parameter name
    :param value: new value
    :returns: the ``SetParametersResult``
    """
    client_node = loop.add(Node('parameter_test_client', context=loop.context))
    client = AsyncParameterClient(client_node, node_name)
    assert client.wait_for_services(timeout_sec=5.0)
    return loop.wait_for(client.set_parameters([Parameter(name, value=value)])).results[0]


@pytest.mark.parametrize('value, reason', [
    ('fast', 'must be one of: raw, scaled, redundant'),
    ('', 'must be one of'),
])
def test_unknown_policy_is_refused_and_the_old_one_stays(loop, reliability, value, reason):
    controller = loop.add(ControllerNode(context=loop.context))
    result = set_remote(loop, 'controller', 'policy', value)
    assert not result.successful
    assert reason in result.reason
    assert controller.get_parameter('policy').value == 'scaled'
    assert controller.policy.name == 'scaled'
    reliability(f'set `policy` to {value!r}', 1, f'refused: "{result.reason}"',
                'nothing: policy stays scaled')


def test_policy_switch_through_the_service(loop):
    controller = loop.add(ControllerNode(context=loop.context))
    result = set_remote(loop, 'controller', 'policy', 'redundant')
    assert result.successful
    assert controller.policy.name == 'redundant'


@pytest.mark.parametrize('name, value, reason', [
    ('max_joint_rate', -1.0, 'out of range'),
    ('max_joint_rate', 0.0, 'must be positive'),
    ('max_joint_rate', math.inf, 'out of range'),
    ('max_joint_rate', math.nan, 'out of range'),
    ('control_rate', -30.0, 'out of range'),
    ('redundancy_rate', math.inf, 'out of range'),
    ('max_joint_rate', 'fast', 'Wrong parameter type'),
    ('max_joint_rate', 2, 'Wrong parameter type'),
    ('joint_rate_limits', [1.0, 0.0, 1.0, 1.0], 'limits above 0'),
    ('joint_rate_limits', [1.0, math.nan, 1.0, 1.0], 'limits above 0'),
    ('joint_rate_limits', [1.0, 100.0, 1.0, 1.0], 'at most 12.5664'),
    ('joint_rate_limits', [1.0, 1.0], 'one limit per joint name'),
    ('joint_rate_limits', [1.0, 1.0, 1.0], 'has 3 values for 4 joint names'),
])
def test_bad_rates_are_refused_with_a_reason(loop, reliability, name, value, reason):
    controller = loop.add(ControllerNode(context=loop.context))
    before = controller.get_parameter(name).value
    result = set_remote(loop, 'controller', name, value)
    assert not result.successful
    assert reason in result.reason
    assert controller.get_parameter(name).value == before
    reliability(f'set `{name}` to {value!r} through the parameter service', 1,
                f'refused: "{result.reason}"', 'nothing: old value kept')


def test_good_rate_is_applied(loop):
    controller = loop.add(ControllerNode(context=loop.context))
    assert set_remote(loop, 'controller', 'max_joint_rate', 0.5).successful
    assert controller.policy.settings.max_joint_rate == 0.5
    assert set_remote(loop, 'controller', 'joint_rate_limits', [0.4, 0.2, 1.0, 1.0]).successful
    assert controller.policy.rate_limits == (0.4, 0.2, 0.5, 0.5)


@pytest.mark.parametrize('value, reason', [
    ([0.0, 0.0, 0.0], 'exactly 4'),
    ([0.0, 0.0, 0.0, 0.0, 0.0], 'exactly 4'),
    ([0.0, math.nan, 0.0, 0.0], 'finite'),
])
def test_plant_initial_positions_need_four_finite_numbers(loop, value, reason):
    plant = loop.add(PlantNode(context=loop.context))
    result = set_remote(loop, 'plant', 'initial_positions', value)
    assert not result.successful
    assert reason in result.reason
    assert len(plant.get_parameter('initial_positions').value) == 4


@pytest.mark.parametrize('value, reason', [
    ([0.0, 6.0], 'multiple of 3'),
    ([0.0, 6.0, 0.0, 0.0, 0.0, 0.0], 'has no direction'),
    ([0.0, 6.0, math.inf], 'finite'),
])
def test_command_waypoints_are_checked(loop, value, reason):
    command = loop.add(CommandNode(context=loop.context))
    result = set_remote(loop, 'command', 'waypoints', value)
    assert not result.successful
    assert reason in result.reason
    assert len(command.get_parameter('waypoints').value) == 9


@pytest.mark.parametrize('name, value, reason', [
    ('rotation_axis', [0.0, 0.0, 0.0], 'to give a direction'),
    ('line_offset', [0.0, 0.0, 0.0], 'to give a direction'),
    ('rotation_axis', [0.0, math.nan, 1.0], 'finite'),
    ('line_offset', [0.1, 0.0], 'exactly 3'),
])
def test_an_arm_motions_direction_is_checked_when_set(loop, name, value, reason):
    # before: a zero axis or offset was taken, documented as refused, and the motion was
    # refused only at the next start
    command = loop.add(CommandNode(context=loop.context))
    before = command.get_parameter(name).value
    result = set_remote(loop, 'command', name, value)
    assert not result.successful
    assert reason in result.reason
    assert list(command.get_parameter(name).value) == list(before)


@pytest.mark.parametrize('node_class, overrides, words', [
    (ControllerNode, [Parameter('policy', value='fast')], "'policy' refused"),
    (CommandNode, [Parameter('rotation_axis', value=[0.0, 0.0, 0.0])], 'to give a direction'),
    (ControllerNode, [Parameter('max_joint_rate', value='60')], 'wrong type'),
    (ControllerNode, [Parameter('control_rate', value=-1.0)], "'control_rate' refused"),
    (PlantNode, [Parameter('initial_positions', value=[0.0, 1.0])], 'exactly 4'),
    (CommandNode, [Parameter('waypoints', value=[1.0, 2.0])], 'multiple of 3'),
])
def test_bad_start_parameters_stop_the_node_with_a_reason(context, node_class, overrides,
                                                          words):
    with pytest.raises(ParameterError, match=words):
        node_class(context=context, parameter_overrides=overrides)


def test_descriptors_carry_description_and_range(loop):
    controller = loop.add(ControllerNode(context=loop.context))
    descriptor = controller.describe_parameter('max_joint_rate')
    assert 'rad/s' in descriptor.description
    assert math.degrees(descriptor.floating_point_range[0].to_value) == pytest.approx(720.0)
    assert 'raw' in controller.describe_parameter('policy').additional_constraints


def test_every_policy_setting_is_applied_at_run_time(loop):
    controller = loop.add(ControllerNode(context=loop.context))
    for name, value in (('max_joint_rate', 0.5), ('redundancy_rate', 0.4),
                        ('max_joint_accel', 3.0)):
        assert set_remote(loop, 'controller', name, value).successful
        assert getattr(controller.policy.settings, name) == value


def test_a_node_that_refuses_its_parameters_leaves_nothing_behind(loop):
    # a half-built node kept its /rosout entry, and the next node of its name logged into it
    with pytest.raises(ParameterError):
        ControllerNode(context=loop.context, parameter_overrides=[
            Parameter('policy', value='fast')])
    listener = loop.add(Node('listener', context=loop.context))
    logs = []
    listener.create_subscription(Log, '/rosout', logs.append, 100)
    controller = loop.add(ControllerNode(context=loop.context))
    loop.spin_until(lambda: listener.count_publishers('/rosout') >= 2, 5.0)
    loop.spin_for(0.3)
    controller.get_logger().warning('still heard')
    assert loop.spin_until(lambda: any(log.msg == 'still heard' for log in logs), 5.0)


@pytest.mark.parametrize('node_class, overrides, words', [
    (ControllerNode, [Parameter('wrist_axes', value='zzy')], 'twice in a row'),
    (ControllerNode, [Parameter('wrist_axes', value='zyzy')], "paper's sign law"),
    (ControllerNode, [Parameter('wrist_axes', value='zyz'),
                      Parameter('joint_names', value=['a1', 'a2', 'a3', 'a4'])], 'only 3'),
    (PlantNode, [Parameter('tool_axis', value='w')], 'one of: x, y, z'),
    (PlantNode, [Parameter('wrist_axes', value='zyxx')], 'adds nothing'),
])
def test_a_geometry_that_is_no_wrist_or_does_not_fit_is_refused_at_start(
        context, node_class, overrides, words):
    policy = [Parameter('policy', value='redundant')] if 'sign law' in words else []
    with pytest.raises(ParameterError, match=words):
        node_class(context=context, parameter_overrides=policy + overrides)


def test_a_roll_pitch_roll_controller_refuses_eq7_at_run_time(loop):
    controller = loop.add(ControllerNode(context=loop.context, parameter_overrides=[
        Parameter('wrist_axes', value='zyzy')]))
    result = set_remote(loop, 'controller', 'policy', 'redundant')
    assert not result.successful and "paper's sign law" in result.reason
    assert set_remote(loop, 'controller', 'policy', 'nullspace').successful
    assert controller.policy.settings.chain.axes == 'zyzy'
