"""
The controller on a whole arm: a URDF in, a 6-D twist in, every chain joint out.

The robot comes as the ``robot_description`` parameter or on a transient-local
``std_msgs/String`` topic, as ``robot_state_publisher`` sends it.
"""

from geometry_msgs.msg import Twist, TwistStamped
import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.robots import robot_description
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.conversions import vector_to_msg
from wrist_singularity.nodes.parameters import ParameterError

UR5E = robot_description('ur5e')
KR6 = robot_description('kr6')
TORCH = robot_description('ur5e_torch')
POSE = [0.3, -1.3, 1.6, -1.9, 0.5, 0.4]
TWIST = np.array([0.05, -0.02, 0.03, 0.0, 0.1, 0.0])
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


class ArmRig:
    """A controller on an arm, and a node that sends it joint states and twists."""

    def __init__(self, loop, *overrides, message_type=Twist):
        self.loop = loop
        self.node = loop.add(Node('arm_teleop', context=loop.context))
        self.description = self.node.create_publisher(String, 'robot_description', LATCHED)
        self.controller = loop.add(ControllerNode(context=loop.context, parameter_overrides=[
            Parameter('command_timeout', value=1.0), *overrides]))
        self.states = self.node.create_publisher(JointState, 'joint_states', 10)
        self.commands = self.node.create_publisher(message_type, 'hand_rates', 10)
        self.received, self.arrays = [], []
        self.node.create_subscription(JointState, 'joint_rate_cmd', self.received.append, 100)
        self.node.create_subscription(Float64MultiArray, '/velocity_controller/commands',
                                      self.arrays.append, 100)
        loop.spin_for(0.5)

    def send(self, twist, frame=None):
        """Send a twist (in a TwistStamped's frame when given) and let it arrive."""
        msg = Twist(linear=vector_to_msg(twist[:3]), angular=vector_to_msg(twist[3:]))
        if frame is not None:
            stamped = TwistStamped(twist=msg)
            stamped.header.frame_id = frame
            stamped.header.stamp = self.node.get_clock().now().to_msg()
            msg = stamped
        self.commands.publish(msg)
        self.loop.spin_for(0.1)

    def step(self, names, joints=POSE):
        """Send one joint state; return the answer, or None when none came."""
        self.loop.spin_for(1 / 30)
        count = len(self.received)
        msg = JointState(name=list(names), position=[float(j) for j in joints])
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.states.publish(msg)
        if not self.loop.spin_until(lambda: len(self.received) > count, 1.0):
            return None
        return self.received[-1]


def test_a_urdf_parameter_drives_every_chain_joint_with_the_twist_it_was_sent(loop):
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E))
    rig.send(TWIST)
    answer = rig.step(arm.joint_names)
    assert list(answer.name) == list(arm.joint_names)
    made = arm.twist(POSE, answer.velocity)
    assert made == pytest.approx(TWIST, abs=1e-9)


def test_a_twist_in_the_tip_frame_is_turned_into_the_base_frame(loop):
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E),
                 Parameter('hand_rates_type', value='twist_stamped'), message_type=TwistStamped)
    rig.send(TWIST, 'tool0')
    answer = rig.step(arm.joint_names)
    rotation = arm.pose(POSE)[1]
    expected = np.concatenate((rotation @ TWIST[:3], rotation @ TWIST[3:]))
    assert arm.twist(POSE, answer.velocity) == pytest.approx(expected, abs=1e-9)


def test_a_twist_in_a_frame_off_the_chain_is_ignored(loop):
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E),
                 Parameter('hand_rates_type', value='twist_stamped'), message_type=TwistStamped)
    rig.send(TWIST, 'camera')
    assert list(rig.step(arm.joint_names).velocity) == [0.0] * 6


def test_the_velocity_controller_array_follows_output_joints(loop):
    arm = Arm(UR5E)
    order = list(reversed(arm.joint_names)) + ['gripper']
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E),
                 Parameter('output_topic', value='/velocity_controller/commands'),
                 Parameter('output_joints', value=order))
    rig.send(TWIST)
    answer = rig.step(arm.joint_names)
    assert loop.spin_until(lambda: rig.arrays, 1.0)
    by_name = dict(zip(answer.name, answer.velocity))
    assert list(rig.arrays[-1].data) == pytest.approx([by_name.get(name, 0.0) for name in order])


def test_the_description_from_its_topic_and_nothing_before_it(loop):
    arm = Arm(KR6)
    rig = ArmRig(loop, Parameter('robot_description_topic', value='robot_description'))
    rig.send(TWIST)
    assert rig.step(arm.joint_names) is None, 'it answered with no robot description'
    rig.description.publish(String(data=KR6))
    loop.spin_for(0.3)
    rig.send(TWIST)
    answer = rig.step(arm.joint_names, [0.2, -1.2, 1.1, 0.3, 0.5, 0.2])
    assert list(answer.name) == list(arm.joint_names)
    assert arm.twist([0.2, -1.2, 1.1, 0.3, 0.5, 0.2], answer.velocity) == pytest.approx(
        TWIST, abs=1e-9)


def test_a_changed_description_stops_then_follows_the_new_robot(loop):
    rig = ArmRig(loop, Parameter('robot_description_topic', value='robot_description'))
    rig.description.publish(String(data=UR5E))
    loop.spin_for(0.3)
    rig.send(TWIST)
    assert any(rig.step(Arm(UR5E).joint_names).velocity)
    count = len(rig.received)
    rig.description.publish(String(data=KR6))
    assert loop.spin_until(lambda: len(rig.received) > count, 1.0)
    stop = rig.received[count]
    assert list(stop.name) == list(Arm(UR5E).joint_names) and not any(stop.velocity)
    rig.send(TWIST)
    answer = rig.step(Arm(KR6).joint_names, [0.2, -1.2, 1.1, 0.3, 0.5, 0.2])
    assert list(answer.name) == list(Arm(KR6).joint_names) and any(answer.velocity)


def test_a_bad_description_on_the_topic_stops_the_robot_with_the_reason(loop):
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description_topic', value='robot_description'))
    rig.description.publish(String(data=UR5E))
    loop.spin_for(0.3)
    rig.send(TWIST)
    assert any(rig.step(arm.joint_names).velocity)
    rig.description.publish(String(data=UR5E.replace('name="tool0"', 'name="flange"')))
    loop.spin_for(0.3)
    rig.send(TWIST)
    assert list(rig.step(arm.joint_names).velocity) == [0.0] * 6
    report = rig.controller.diagnostic_report()
    assert "tip link 'tool0' is not in the robot description" in report.message
    assert report.level == 2


def test_joint_states_that_lack_a_chain_joint_are_refused(loop):
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E))
    rig.send(TWIST)
    assert rig.step(Arm(UR5E).joint_names[:5], POSE[:5]) is None


@pytest.mark.parametrize('overrides, reason', [
    ([Parameter('robot_description', value='<robot><link')], 'not XML'),
    ([Parameter('robot_description', value=UR5E), Parameter('tip_link', value='flange')],
     "tip link 'flange' is not in the robot description"),
    ([Parameter('robot_description', value=UR5E), Parameter('policy', value='gradient')],
     'runs on a wrist only'),
    ([Parameter('robot_description', value=UR5E), Parameter('policy', value='nullspace')],
     'this arm has 6 joints for 6 task components: it needs exactly 7'),
    ([Parameter('robot_description', value=UR5E),
      Parameter('joint_rate_limits', value=[1.0, 1.0, 1.0])], '3 values for the 6 joints'),
    ([Parameter('robot_description', value=UR5E), Parameter('free_axes', value='rz, yaw')],
     r"free_axes names \['yaw'\]: each must be one of rx, ry, rz"),
    ([Parameter('policy', value='tolerance')], 'runs on an arm only'),
    # the arm's own rates, not the wrist's max_joint_rate (1.05 rad/s), which let 2 rad/s^2 on
    # a UR5e-class arm whose joints turn at 3.14 rad/s
    ([Parameter('robot_description', value=UR5E), Parameter('max_joint_accel', value=2.0)],
     'max_joint_accel 2 rad/s\\^2 cannot stop shoulder_pan_joint from its rate limit 3.14159 '
     'rad/s within 1 s: use 0 \\(none\\) or at least 3.14'),
])
def test_a_description_that_does_not_fit_refuses_the_start(loop, overrides, reason):
    with pytest.raises(ParameterError, match=reason):
        ControllerNode(context=loop.context, parameter_overrides=overrides)


def test_an_acceleration_limit_is_held_to_the_rate_limits_the_user_lowered(loop):
    # 2 rad/s^2 stops a joint from 1.5 rad/s within a second, as the policies then keep them
    controller = loop.add(ControllerNode(context=loop.context, parameter_overrides=[
        Parameter('robot_description', value=UR5E), Parameter('max_joint_accel', value=2.0),
        Parameter('joint_rate_limits', value=[1.5] * 6)]))
    assert controller.core.policy.settings.max_joint_accel == 2.0
    refused = controller.set_parameters([Parameter('max_joint_accel', value=1.0)])[0]
    assert not refused.successful and 'cannot stop shoulder_pan_joint' in refused.reason


def test_a_free_tool_axis_lets_pinv_drive_six_joints_and_ignores_a_spin_about_it(loop):
    torch = Arm(TORCH, tip_link='torch_tip')
    rig = ArmRig(loop, Parameter('robot_description', value=TORCH),
                 Parameter('tip_link', value='torch_tip'), Parameter('free_axes', value='rz'),
                 Parameter('policy', value='pinv'))
    rotation = torch.pose(POSE)[1]
    rig.send(np.concatenate((TWIST[:3], 0.2 * rotation[:, 2])))
    made = torch.twist(POSE, rig.step(torch.joint_names).velocity)
    # the tip's velocity as sent, the torch's axis held; the turn about that axis left free
    assert made[:3] == pytest.approx(TWIST[:3], abs=1e-9)
    assert (rotation.T @ made[3:])[:2] == pytest.approx([0.0, 0.0], abs=1e-9)
    rig.send(np.concatenate((np.zeros(3), 0.2 * rotation[:, 2])))
    assert rig.step(torch.joint_names).velocity == pytest.approx([0.0] * 6, abs=1e-12)


def test_a_switch_the_arm_cannot_run_is_refused_and_tolerance_with_a_free_axis_taken(loop):
    torch = Arm(TORCH, tip_link='torch_tip')
    rig = ArmRig(loop, Parameter('robot_description', value=TORCH),
                 Parameter('tip_link', value='torch_tip'), Parameter('free_axes', value='rz'),
                 Parameter('policy', value='pinv'))
    result = rig.controller.set_parameters([Parameter('policy', value='gradient')])[0]
    assert not result.successful
    assert 'runs on a wrist only' in result.reason
    assert rig.controller.core.policy.name == 'pinv'
    # before the tolerance bounded the constrained rotations alone, it was refused with a
    # free axis ("use one or the other")
    assert rig.controller.set_parameters([Parameter('policy', value='tolerance'),
                                          Parameter('orientation_tolerance', value=0.05)])
    assert rig.controller.core.policy.name == 'tolerance'
    rotation = torch.pose(POSE)[1]
    rig.send(TWIST)
    made = torch.twist(POSE, rig.step(torch.joint_names).velocity)
    assert made[:3] == pytest.approx(TWIST[:3], abs=1e-9)
    assert (rotation.T @ made[3:])[:2] == pytest.approx((rotation.T @ TWIST[3:])[:2], abs=1e-9)


def test_freeing_the_last_joints_axis_is_warned_with_the_reason(loop, capfd):
    ControllerNode(context=loop.context, parameter_overrides=[
        Parameter('robot_description', value=UR5E), Parameter('free_axes', value='rz')])
    assert 'is the axis of the last joint wrist_3_joint' in capfd.readouterr().err


def test_a_bad_description_set_while_running_is_refused_and_the_robot_kept(loop):
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E))
    stopped = UR5E.replace('velocity="3.141592653589793"', 'velocity="0"')
    result = rig.controller.set_parameters([Parameter('robot_description', value=stopped)])[0]
    assert not result.successful
    assert 'needs a velocity limit above 0' in result.reason
    rig.send(TWIST)
    assert any(rig.step(Arm(UR5E).joint_names).velocity)


@pytest.mark.parametrize('robot', ['ur5e', 'kr6', 'iiwa14'])
def test_a_shipped_description_set_from_the_command_line_arrives_whole(loop, robot):
    # ros2 param set, and ros2 param load, read a value's text as YAML first (rclpy's
    # get_parameter_value); before, each shipped URDF's comment ("A UR5e-class arm: kinematics
    # only") was a YAML mapping there, and the command line stopped with a ScannerError
    from rclpy.parameter import get_parameter_value

    description = robot_description(robot)
    value = get_parameter_value(description)
    assert value.type == Parameter.Type.STRING.value
    assert value.string_value.split() == description.split()  # lines folded, nothing lost
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E))
    sent = Parameter('robot_description', value=value.string_value)
    assert rig.controller.set_parameters([sent])[0].successful
    rig.send(TWIST)
    names = Arm(description).joint_names
    assert any(rig.step(names, [0.3, -0.4, 0.5, 0.6, 0.7, 0.8, 0.9][:len(names)]).velocity)
    # and at start, as --ros-args -p robot_description:="$(cat file)" gives it (rcl reads it)
    started = loop.add(ControllerNode(context=loop.context, cli_args=[
        '--ros-args', '-r', '__node:=from_the_command_line', '-p',
        f'robot_description:={description}']))
    assert started.get_parameter('robot_description').value.split() == description.split()


def test_joint_rate_limits_lower_the_urdf_ones_only(loop):
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E),
                 Parameter('joint_rate_limits', value=[0.01, 10.0, 10.0, 10.0, 10.0, 10.0]))
    assert rig.controller.policy.limits.caps == pytest.approx([0.01] + [np.pi] * 5)
    rig.send(TWIST * 10)
    answer = rig.step(arm.joint_names)
    assert max(abs(np.array(answer.velocity)) / rig.controller.policy.limits.caps) <= 1 + 1e-9


def test_a_stale_twist_and_the_way_out_command_zero_on_every_chain_joint(loop):
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E),
                 Parameter('command_timeout', value=0.2))
    rig.send(TWIST)
    assert any(rig.step(arm.joint_names).velocity)
    loop.spin_for(0.3)
    assert list(rig.step(arm.joint_names).velocity) == [0.0] * 6
    rig.send(TWIST)
    assert any(rig.step(arm.joint_names).velocity)
    count = len(rig.received)
    rig.controller.stop_motion()
    assert loop.spin_until(lambda: len(rig.received) > count, 1.0)
    assert list(rig.received[-1].name) == list(arm.joint_names)
    assert list(rig.received[-1].velocity) == [0.0] * 6


def test_diagnostics_say_what_the_policy_costs_on_the_arm(loop):
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E),
                 Parameter('policy', value='dls'))
    near = [0.3, -1.3, 1.6, -1.9, 0.004, 0.4]   # wrist 2 at 0.2 deg: inside the damping
    rig.send(np.array([0.0, 0.0, 0.0, 0.3, 0.0, 0.3]))
    for _ in range(3):
        answer = rig.step(arm.joint_names, near)
    report = rig.controller.diagnostic_report()
    values = report.values
    assert values['base_link'] == 'base_link' and values['tip_link'] == 'tool0'
    assert values['chain_joints'] == 6
    assert values['singularity_margin'] == pytest.approx(arm.margin(near), rel=1e-6)
    assert values['singularity_status'] == 'at singularity'
    # dls drops a part of the twist near the singularity, and says how much (rad/s, m/s)
    made = arm.twist(near, answer.velocity)
    twist = np.array([0, 0, 0, 0.3, 0, 0.3])
    assert np.linalg.norm(twist - made) > 0.01
    # at least what the last step dropped (the turn away from the set moves the tip too)
    # |s w - made| >= |w - made| - (1 - s) |w|, with s no less than the period's least scale
    slack = (1.0 - values['scale_factor']) * np.linalg.norm(twist)
    assert values['hand_rate_error'] >= np.linalg.norm(twist - made) - slack - 1e-9


def test_the_tolerance_policy_reports_the_tools_deviation_and_forgets_it_on_a_pause(loop):
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E),
                 Parameter('policy', value='tolerance'),
                 Parameter('orientation_tolerance', value=0.05))
    rig.send(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5]))
    # the plant does not move (the same state each step): the tool falls behind the command,
    # further each step, and the report says how far
    for _ in range(4):
        rig.step(arm.joint_names)
    values = rig.controller.diagnostic_report().values
    assert values['orientation_deviation'] > 0.03
    assert values['orientation_deviation'] == pytest.approx(
        rig.controller.core.policy.deviation, rel=1e-9)
    rig.controller.core.pause(True)
    rig.controller.core.pause(False)
    assert rig.controller.core.policy.deviation == 0.0
    result = rig.controller.set_parameters([Parameter('orientation_tolerance', value=-0.1)])[0]
    assert not result.successful


def test_a_second_twist_writer_and_a_pause_command_zero_on_the_arm(loop):
    from std_srvs.srv import SetBool
    arm = Arm(UR5E)
    rig = ArmRig(loop, Parameter('robot_description', value=UR5E))
    rig.send(TWIST)
    assert any(rig.step(arm.joint_names).velocity)
    intruder = loop.add(Node('intruder', context=loop.context))
    intruder.create_publisher(Twist, 'hand_rates', 10)
    assert loop.spin_until(lambda: rig.controller.core.blocked, 3.0)
    rig.send(TWIST)
    assert list(rig.step(arm.joint_names).velocity) == [0.0] * 6
    assert rig.controller.diagnostic_report().level == 2
    loop.remove(intruder)
    assert loop.spin_until(lambda: not rig.controller.core.blocked, 5.0)
    rig.send(TWIST)
    assert any(rig.step(arm.joint_names).velocity)
    client = rig.node.create_client(SetBool, '/controller/pause')
    assert client.wait_for_service(timeout_sec=5.0)
    assert loop.wait_for(client.call_async(SetBool.Request(data=True))).success
    rig.send(TWIST)
    assert list(rig.step(arm.joint_names).velocity) == [0.0] * 6
