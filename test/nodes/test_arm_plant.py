"""The plant on a whole arm: chain joints integrated in chain order, the tip in the base frame."""

import math

from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.robots import robot_description
from wrist_singularity.nodes.parameters import ParameterError
from wrist_singularity.nodes.plant_node import PlantNode

UR5E = robot_description('ur5e')
START = [0.3, -1.3, 1.6, -1.9, 0.5, 0.4]


def listen(loop):
    node = loop.add(Node('listener', context=loop.context))
    states, poses = [], []
    node.create_subscription(JointState, 'joint_states', states.append, 100)
    node.create_subscription(PoseStamped, 'tip_pose', poses.append, 100)
    return node, states, poses


def test_the_arm_plant_publishes_its_chain_and_the_tip_in_the_base_frame(loop):
    arm = Arm(UR5E)
    loop.add(PlantNode(context=loop.context, parameter_overrides=[
        Parameter('robot_description', value=UR5E),
        Parameter('initial_positions', value=START)]))
    _, states, poses = listen(loop)
    assert loop.spin_until(lambda: states and poses, 3.0)
    assert list(states[-1].name) == list(arm.joint_names)
    assert list(states[-1].position) == pytest.approx(START)
    pose = poses[-1]
    assert pose.header.frame_id == 'base_link'
    position, _ = arm.pose(START)
    assert [pose.pose.position.x, pose.pose.position.y, pose.pose.position.z] == pytest.approx(
        position.tolist())


def test_the_arm_plant_turns_each_joint_at_most_at_its_urdf_limit(loop):
    arm = Arm(UR5E)
    plant = loop.add(PlantNode(context=loop.context, parameter_overrides=[
        Parameter('robot_description', value=UR5E),
        Parameter('initial_positions', value=START), Parameter('integration_rate', value=100.0)]))
    node, states, _ = listen(loop)
    commands = node.create_publisher(JointState, 'joint_rate_cmd', 10)
    assert loop.spin_until(lambda: states, 3.0)
    for _ in range(20):
        commands.publish(JointState(name=list(arm.joint_names),
                                    velocity=[10.0, 0.0, 0.0, 0.0, 0.0, -0.1]))
        loop.spin_for(0.01)
    assert np.max(np.abs(plant.model.rates)) <= math.pi + 1e-12
    assert plant.model.rates[0] == pytest.approx(math.pi)
    assert plant.model.rates[5] == pytest.approx(-0.1)


@pytest.mark.parametrize('overrides, reason', [
    ([Parameter('robot_description', value=UR5E), Parameter('initial_positions', value=[0.0])],
     '1 values for the 6 joints'),
    ([Parameter('robot_description', value=UR5E),
      Parameter('initial_positions', value=[0.0, 0.0, 4.0, 0.0, 0.0, 0.0])],
     'puts elbow_joint outside its URDF position limits'),
    ([Parameter('robot_description', value='<robot name="x"/>')], "base link 'base_link'"),
])
def test_the_arm_plant_refuses_a_start_that_does_not_fit(loop, overrides, reason):
    with pytest.raises(ParameterError, match=reason):
        PlantNode(context=loop.context, parameter_overrides=overrides)


def test_tip_pose_computes_an_arms_tip_from_its_joint_states(loop):
    from wrist_singularity.nodes.tip_pose_node import TipPoseNode
    arm = Arm(UR5E)
    loop.add(TipPoseNode(context=loop.context, parameter_overrides=[
        Parameter('robot_description', value=UR5E)]))
    node, _, poses = listen(loop)
    states = node.create_publisher(JointState, 'joint_states', 10)
    loop.spin_for(0.3)
    # a driver's order and an extra joint: matched by name
    names = list(reversed(arm.joint_names)) + ['finger']
    states.publish(JointState(name=names, position=list(reversed(START)) + [0.01]))
    assert loop.spin_until(lambda: poses, 2.0)
    position, rotation = arm.pose(START)
    got = poses[-1].pose
    assert poses[-1].header.frame_id == 'base_link'
    assert [got.position.x, got.position.y, got.position.z] == pytest.approx(position.tolist())
    w, x, y, z = (got.orientation.w, got.orientation.x, got.orientation.y, got.orientation.z)
    matrix = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                       [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                       [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    assert matrix == pytest.approx(rotation, abs=1e-12)


def test_markers_draw_an_arms_tool_trail_and_lost_direction_in_its_base_frame(loop):
    from visualization_msgs.msg import MarkerArray
    from wrist_singularity.nodes.markers_node import MARKERS_TOPIC, MarkersNode
    arm = Arm(UR5E)
    loop.add(MarkersNode(context=loop.context, parameter_overrides=[
        Parameter('robot_description', value=UR5E), Parameter('probe_length', value=0.1)]))
    node = loop.add(Node('viewer', context=loop.context))
    arrays = []
    node.create_subscription(MarkerArray, MARKERS_TOPIC, arrays.append, 10)
    states = node.create_publisher(JointState, 'joint_states', 10)
    loop.spin_for(0.3)
    singular = [0.3, -1.3, 1.6, -1.9, 0.0, 0.4]   # wrist 2 at 0: the wrist singularity
    states.publish(JointState(name=list(arm.joint_names), position=singular))
    assert loop.spin_until(lambda: arrays, 2.0)
    tool, trail, lost = arrays[-1].markers
    position, rotation = arm.pose(singular)
    assert tool.header.frame_id == 'base_link'
    start, end = (np.array([p.x, p.y, p.z]) for p in tool.points)
    assert start == pytest.approx(position)
    assert end == pytest.approx(position + 0.1 * rotation[:, 2])
    assert lost.color.a == pytest.approx(1.0)   # opaque on the singular set
    direction = np.array([lost.points[1].x, lost.points[1].y, lost.points[1].z]) - position
    u, _, _ = np.linalg.svd(arm.task_jacobian(singular))
    expected = u[:3, -1] / np.linalg.norm(u[:3, -1])
    assert abs(float(direction @ expected)) / np.linalg.norm(direction) == pytest.approx(1.0)


def test_the_arm_plant_takes_its_description_from_the_topic_at_its_default_start(loop):
    # the plant's default initial_positions are the wrist's four: on the topic they were read
    # as four values for six joints, and every description was refused
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String
    arm = Arm(UR5E)
    plant = loop.add(PlantNode(context=loop.context, parameter_overrides=[
        Parameter('robot_description_topic', value='robot_description')]))
    node, states, _ = listen(loop)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_publisher(String, 'robot_description', latched).publish(String(data=UR5E))
    assert loop.spin_until(lambda: states, 3.0), 'the plant took no description'
    assert list(states[-1].name) == list(arm.joint_names)
    assert list(plant.model.joints) == [0.0] * 6
