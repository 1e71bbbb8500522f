"""
The controller on a real arm's interfaces: its joint names, zero, senses and controller.

A six-joint arm's ``joint_states`` (shoulder, elbow, three wrist joints),
a wrist mapped with an offset and a reversed joint, and a six-element
Float64MultiArray for its ``forward_velocity_controller``.
"""

import math
from pathlib import Path

from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.core.kinematics import hand_quaternion, tip_position
from wrist_singularity.core.policies import make_policy, PolicySettings
from wrist_singularity.core.wrist import Wrist
from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.conversions import hand_rates_to_msg
from wrist_singularity.nodes.markers_node import MarkersNode
from wrist_singularity.nodes.parameters import ParameterError
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.nodes.tip_pose_node import TipPoseNode

ARM = ['shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', 'wrist_1_joint',
       'wrist_2_joint', 'wrist_3_joint']
WRIST = JointMap(('wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint'), (0.3, -math.pi / 2, 0.0),
                 (1, -1, 1))
OUTPUT = '/forward_velocity_controller/commands'


def arm_controller(context, *extra):
    """
    Return a controller mapped onto the arm's wrist.

    :param context: rclpy context
    :param extra: more ``Parameter`` overrides
    :returns: the node
    """
    return ControllerNode(context=context, parameter_overrides=[
        Parameter('joint_names', value=list(WRIST.names)),
        Parameter('joint_offsets', value=list(WRIST.offsets)),
        Parameter('joint_directions', value=list(WRIST.directions)),
        Parameter('output_topic', value=OUTPUT), Parameter('output_joints', value=ARM),
        Parameter('command_timeout', value=5.0), *extra])


def test_the_controller_alone_on_a_six_joint_arm_through_the_singularity(loop, reliability):
    loop.add(arm_controller(loop.context))
    arm = loop.add(Node('arm', context=loop.context))
    states = arm.create_publisher(JointState, 'joint_states', 10)
    twists = arm.create_publisher(type(hand_rates_to_msg((0, 0, 0))), 'hand_rates', 10)
    arrays, commands = [], []
    arm.create_subscription(Float64MultiArray, OUTPUT, arrays.append, 100)
    arm.create_subscription(JointState, 'joint_rate_cmd', commands.append, 100)
    loop.spin_for(0.5)
    hand = (0.0, 0.0, -math.radians(30))
    twists.publish(hand_rates_to_msg(hand))
    loop.spin_for(0.1)
    policy = make_policy('scaled', PolicySettings())
    expected = []
    for theta_deg in np.linspace(80.0, 100.0, 21):
        package = np.array([1.2, math.radians(theta_deg), 0.1, 0.0])
        robot = dict(zip(WRIST.names, WRIST.robot_angles(package)))
        msg = JointState(name=ARM, position=[0.4, -1.0, 1.7] + [robot[n] for n in ARM[3:]])
        loop.spin_for(1 / 30)
        msg.header.stamp = arm.get_clock().now().to_msg()
        count = len(arrays)
        states.publish(msg)
        assert loop.spin_until(lambda: len(arrays) > count, 2.0)
        expected.append(WRIST.output(policy.step(package, hand, 1 / 30).joint_rates, ARM))
    loop.spin_for(0.1)
    received = np.array([list(a.data) for a in arrays[-21:]])
    # before: every message was dropped whole (unknown joint names), and the output had 3-4 entries
    assert received.shape == (21, 6)
    np.testing.assert_allclose(received, expected, rtol=1e-9, atol=1e-12)
    assert np.all(received[:, :3] == 0.0)
    assert np.max(np.abs(received)) == pytest.approx(math.radians(60))
    assert list(commands[-1].name) == list(WRIST.names)
    np.testing.assert_allclose(commands[-1].velocity, arrays[-1].data[3:])
    reliability('six-joint arm states, wrist offset and a reversed joint, through theta = 90 deg',
                21, "every rate in the robot's names and sense, into all six slots (0 outside "
                "the wrist), equal to the core's to 1e-9", 'nothing')


@pytest.mark.parametrize('policy', ['redundant', 'gradient'])
def test_a_three_axis_wrist_refuses_the_four_axis_policies(loop, context, policy):
    with pytest.raises(ParameterError, match='turns the redundant fourth joint'):
        arm_controller(context, Parameter('policy', value=policy))
    node = loop.add(arm_controller(context))
    client_node = loop.add(Node('setter', context=context))
    client = AsyncParameterClient(client_node, 'controller')
    assert client.wait_for_services(timeout_sec=5.0)
    result = loop.wait_for(client.set_parameters([Parameter('policy', value=policy)])).results[0]
    assert not result.successful and 'choose raw, scaled or dls' in result.reason
    assert node.policy.name == 'scaled'


def test_an_output_that_would_drop_a_wrist_joint_is_refused(context):
    with pytest.raises(ParameterError, match='output_joints lacks the wrist joints'):
        arm_controller(context, Parameter('output_joints', value=ARM[:5]))


def test_the_plant_speaks_the_robot_convention(loop):
    plant = loop.add(PlantNode(context=loop.context, parameter_overrides=[
        Parameter('joint_names', value=['a', 'b', 'c', 'd']),
        Parameter('joint_offsets', value=[0.5, 0.0, 0.0, 0.0]),
        Parameter('joint_directions', value=[-1, 1, 1, 1])]))
    listener = loop.add(Node('listener', context=loop.context))
    states = []
    listener.create_subscription(JointState, 'joint_states', states.append, 10)
    assert loop.spin_until(lambda: states, 3.0)
    assert list(states[-1].name) == ['a', 'b', 'c', 'd']
    assert states[-1].position[0] == pytest.approx(-plant.model.joints[0] + 0.5)


def test_the_tip_pose_of_a_real_arm_comes_from_its_joint_states(loop):
    loop.add(TipPoseNode(context=loop.context, parameter_overrides=[
        Parameter('joint_names', value=list(WRIST.names)),
        Parameter('joint_offsets', value=list(WRIST.offsets)),
        Parameter('joint_directions', value=list(WRIST.directions))]))
    arm = loop.add(Node('arm', context=loop.context))
    states = arm.create_publisher(JointState, 'joint_states', 10)
    poses = []
    arm.create_subscription(PoseStamped, 'tip_pose', poses.append, 10)
    loop.spin_for(0.5)
    package = np.array([1.2, 0.7, -0.4, 0.0])
    robot = dict(zip(WRIST.names, WRIST.robot_angles(package)))
    msg = JointState(name=ARM, position=[0.4, -1.0, 1.7] + [robot[n] for n in ARM[3:]])
    msg.header.stamp = arm.get_clock().now().to_msg()
    states.publish(msg)
    assert loop.spin_until(lambda: poses, 3.0)
    pose = poses[-1]
    # before: nothing published a tip pose on hardware, so the path did nothing
    position = pose.pose.position
    np.testing.assert_allclose([position.x, position.y, position.z],
                               tip_position(package, 6.0), atol=1e-12)
    e = np.array(hand_quaternion(package))
    e = -e if e[0] < 0 else e
    q = pose.pose.orientation
    np.testing.assert_allclose([q.w, q.x, q.y, q.z], e, atol=1e-12)
    assert pose.header.stamp == msg.header.stamp and pose.header.frame_id == 'forearm'


def test_every_node_starts_with_the_example_arm_file_and_maps_the_wrist_as_tested_here(loop):
    config = Path(__file__).resolve().parents[2] / 'config'
    arguments = ['--ros-args', '--params-file', str(config / 'wrist_singularity.yaml'),
                 '--params-file', str(config / 'arm_example.yaml')]
    nodes = {cls: loop.add(cls(context=loop.context, cli_args=arguments))
             for cls in (ControllerNode, TipPoseNode, MarkersNode, CommandNode)}
    for cls in (ControllerNode, TipPoseNode, MarkersNode):
        node = nodes[cls]
        assert node.get_parameter('joint_names').value == list(WRIST.names)
        assert node.get_parameter('joint_offsets').value == pytest.approx(list(WRIST.offsets))
        assert list(node.get_parameter('joint_directions').value) == list(WRIST.directions)
    controller = nodes[ControllerNode]
    assert controller.get_parameter('output_joints').value == ARM
    assert controller.get_parameter('output_topic').value == OUTPUT
    assert controller.policy.rate_limits == pytest.approx((math.radians(60), math.radians(45),
                                                           math.radians(60), math.radians(60)))
    assert nodes[CommandNode].get_parameter('autostart').value is False
    assert controller.policy.settings.chain.axes == 'yzy'
    assert nodes[TipPoseNode]._wrist == nodes[MarkersNode]._wrist == Wrist('yzy', 'y')
