"""
The controller as a teleop device or MoveIt Servo user drives it.

``TwistStamped`` in the hand or the base frame with stamps judged for
staleness, unitless commands with a scale, and the ``~/pause`` service.
"""

import math

from geometry_msgs.msg import Twist, TwistStamped
import numpy as np
import pytest
from rcl_interfaces.msg import Log
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool

from wrist_singularity.core.kinematics import (hand_rates_from_joint_rates, hand_rotation,
                                               JOINT_NAMES)
from wrist_singularity.core.monitor import LEVEL_OK
from wrist_singularity.core.policies import make_policy, PolicySettings
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.conversions import vector_to_msg
from wrist_singularity.nodes.parameters import ParameterError

JOINTS = np.array([0.4, 0.6, -0.3, 0.0])
BASE_RATES = np.array([0.1, -0.2, 0.25])


class Rig:
    """A controller, and a node that sends it joint states and commands."""

    def __init__(self, loop, message_type, *overrides):
        self.loop = loop
        self.controller = loop.add(ControllerNode(context=loop.context, parameter_overrides=[
            Parameter('command_timeout', value=1.0), *overrides]))
        self.node = loop.add(Node('teleop', context=loop.context))
        self.states = self.node.create_publisher(JointState, 'joint_states', 10)
        self.commands = self.node.create_publisher(message_type, 'hand_rates', 10)
        self.received = []
        self.node.create_subscription(JointState, 'joint_rate_cmd', self.received.append, 100)
        loop.spin_for(0.5)

    def now(self):
        """Return the teleop node's clock as a stamp message."""
        return self.node.get_clock().now().to_msg()

    def send(self, msg):
        """Send a command and let it arrive."""
        self.commands.publish(msg)
        self.loop.spin_for(0.1)

    def step(self, joints=JOINTS):
        """
        Send one joint state and return the rates it was answered with.

        :param joints: the package's joints (rad)
        :returns: numpy array of the four rates (rad/s)
        """
        self.loop.spin_for(1 / 30)
        count = len(self.received)
        msg = JointState(name=list(JOINT_NAMES), position=[float(j) for j in joints])
        msg.header.stamp = self.now()
        self.states.publish(msg)
        assert self.loop.spin_until(lambda: len(self.received) > count, 2.0)
        return np.array(self.received[-1].velocity)

    def pause(self, paused):
        """
        Call ``~/pause``.

        :param paused: True to pause, False to run
        :returns: the response
        """
        client = self.node.create_client(SetBool, '/controller/pause')
        assert client.wait_for_service(timeout_sec=5.0)
        return self.loop.wait_for(client.call_async(SetBool.Request(data=paused)))


def seconds(value):
    """Return an ``rclpy.duration.Duration`` of ``value`` seconds."""
    return Duration(nanoseconds=int(value * 1e9))


def stamped(rig, rates, frame, stamp=None):
    """Return a ``TwistStamped`` of angular rates in a frame, stamped now unless told."""
    msg = TwistStamped()
    msg.header.frame_id = frame
    msg.header.stamp = rig.now() if stamp is None else stamp
    msg.twist.angular = vector_to_msg(rates)
    return msg


def expected(hand_rates, joints=JOINTS):
    """Return what the default policy commands for hand rates."""
    return make_policy('scaled', PolicySettings()).step(joints, hand_rates, 1 / 30).joint_rates


STAMPED = Parameter('hand_rates_type', value='twist_stamped')


def test_a_base_frame_command_is_turned_into_the_hand_frame_with_the_measured_orientation(
        loop, reliability):
    rig = Rig(loop, TwistStamped, STAMPED)
    rig.send(stamped(rig, BASE_RATES, 'forearm'))
    rates = rig.step()
    hand = hand_rotation(JOINTS).T @ BASE_RATES
    assert not np.allclose(hand, BASE_RATES)  # the frames differ at this pose
    np.testing.assert_allclose(rates, expected(hand), rtol=1e-9, atol=1e-12)
    produced = hand_rotation(JOINTS) @ hand_rates_from_joint_rates(JOINTS, rates)
    np.testing.assert_allclose(produced, BASE_RATES, atol=1e-9)  # the hand turns as commanded
    moved = JOINTS + 0.2
    rates = rig.step(moved)
    np.testing.assert_allclose(rates, expected(hand_rotation(moved).T @ BASE_RATES, moved),
                               rtol=1e-9, atol=1e-12)
    reliability('TwistStamped in the base frame, two poses', 2,
                'turned into the hand frame with the measured orientation, equal to the '
                "core's rates to 1e-9", 'nothing')


def test_a_hand_frame_command_is_taken_as_it_is(loop):
    rig = Rig(loop, TwistStamped, STAMPED)
    rig.send(stamped(rig, BASE_RATES, 'hand'))
    np.testing.assert_allclose(rig.step(), expected(BASE_RATES), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize('case', ['unknown frame', 'empty frame', 'stale stamp',
                                  'stamp ahead'])
def test_a_command_in_an_unknown_frame_or_with_a_bad_stamp_does_not_move_the_wrist(
        loop, reliability, case):
    rig = Rig(loop, TwistStamped, STAMPED)
    now = rig.node.get_clock().now()
    stamp = {'stale stamp': (now - seconds(1.5)).to_msg(),
             'stamp ahead': (now + seconds(2.0)).to_msg()}.get(case)
    frame = {'unknown frame': 'tool0', 'empty frame': ''}.get(case, 'forearm')
    rig.send(stamped(rig, BASE_RATES, frame, stamp))
    assert np.all(rig.step() == 0.0)
    rig.send(stamped(rig, BASE_RATES, 'forearm'))
    assert np.any(rig.step() != 0.0)  # a good command afterwards is followed
    reliability(f'TwistStamped with {case}', 1, 'ignored with a warning: zero rates',
                'nothing: the next good command is followed')


def test_a_stamped_command_expires_by_its_stamp_not_its_arrival(loop):
    rig = Rig(loop, TwistStamped, STAMPED)
    old = (rig.node.get_clock().now() - seconds(0.8)).to_msg()
    rig.send(stamped(rig, BASE_RATES, 'forearm', old))
    assert np.any(rig.step() != 0.0)  # 0.9 s old: still within the 1 s timeout
    loop.spin_for(0.3)
    # before: a command counted from its arrival would still be followed here
    assert np.all(rig.step() == 0.0)


def test_a_command_stamped_slightly_ahead_is_followed_while_it_streams_and_not_after(
        loop, reliability):
    # a teleop computer 0.3 s ahead of the controller's clock, no NTP
    rig = Rig(loop, TwistStamped, STAMPED, Parameter('command_timeout', value=0.5))
    logs = []
    rig.node.create_subscription(Log, '/rosout', logs.append, 100)
    rig.loop.spin_for(0.5)
    followed = []
    for _ in range(30):
        rig.commands.publish(stamped(rig, BASE_RATES, 'forearm',
                                     (rig.node.get_clock().now() + seconds(0.3)).to_msg()))
        followed.append(bool(np.any(rig.step() != 0.0)))
    last = rig.node.get_clock().now()
    after = []
    while (rig.node.get_clock().now() - last).nanoseconds < 1.2e9:
        after.append(((rig.node.get_clock().now() - last).nanoseconds * 1e-9,
                      bool(np.any(rig.step() != 0.0))))
    moving_late = [age for age, moving in after if moving and age > 0.5 + 0.1]
    # before: 0 of 60 followed while they came, then motion from 0.3 to 0.74 s after the last
    assert sum(followed) >= 27, followed
    assert moving_late == [], moving_late
    assert any(not moving for _, moving in after)
    assert any('ahead of' in log.msg and log.name == 'controller' for log in logs)
    reliability('TwistStamped stamped 0.3 s ahead of the controller, 30 at 30 Hz', 30,
                f'{sum(followed)} followed while they came; none moved the wrist later than '
                'command_timeout after the last arrival; a warning of the lead', 'nothing')


def test_unitless_commands_are_scaled_and_beyond_one_refused(loop, reliability):
    scale = math.radians(20)
    rig = Rig(loop, Twist, Parameter('command_in_type', value='unitless'),
              Parameter('unitless_scale', value=scale))
    rig.send(Twist(angular=vector_to_msg((0.5, -1.0, 0.25))))
    np.testing.assert_allclose(rig.step(), expected(np.array([0.5, -1.0, 0.25]) * scale),
                               rtol=1e-9, atol=1e-12)
    rig.send(Twist(angular=vector_to_msg((0.0, 1.5, 0.0))))
    # the refused one leaves the command in force alone
    np.testing.assert_allclose(rig.step(), expected(np.array([0.5, -1.0, 0.25]) * scale),
                               rtol=1e-9, atol=1e-12)
    reliability('unitless hand rate of 1.5', 1, 'ignored with a warning', 'nothing')


def test_the_same_frame_for_hand_and_base_is_refused(context):
    with pytest.raises(ParameterError, match='name two frames'):
        ControllerNode(context=context, parameter_overrides=[
            Parameter('hand_frame', value='forearm')])


def test_pause_stops_at_once_and_running_again_waits_for_a_new_command(loop, reliability):
    rig = Rig(loop, Twist, Parameter('max_joint_accel', value=2.0))
    command = Twist(angular=vector_to_msg((0.0, 0.0, -math.radians(30))))
    rig.send(command)
    for _ in range(20):
        rig.commands.publish(command)  # as a device does, so a slow host stays in the timeout
        moving = rig.step()
    assert np.max(np.abs(moving)) > 0.4
    count = len(rig.received)
    response = rig.pause(True)
    assert response.success and response.message == 'paused: commanding zero'
    assert len(rig.received) > count and not np.any(rig.received[count].velocity)
    rig.send(command)
    # before: no way to stop commanding but to kill the node; and braking from the old rates
    assert np.all(rig.step() == 0.0) and np.all(rig.step() == 0.0)
    assert rig.pause(True).message == 'already paused'
    assert rig.pause(False).success
    assert np.all(rig.step() == 0.0)  # the command sent while paused is not followed
    rig.send(command)
    first = rig.step()
    # ramps up from rest: 2 rad/s^2 over one gap between states (under 0.2 s here)
    assert 0.0 < np.max(np.abs(first)) <= 2.0 * 0.2 < np.max(np.abs(moving))
    reliability('~/pause true mid-motion, commands kept coming', 3,
                'zero rates at once and on every joint state', 'resumes from rest on the '
                'first command sent after ~/pause false')


def test_start_paused_holds_still_until_told_to_run(loop):
    rig = Rig(loop, Twist, Parameter('start_paused', value=True))
    rig.send(Twist(angular=vector_to_msg((0.0, 0.0, -math.radians(30)))))
    assert np.all(rig.step() == 0.0)
    report = rig.controller.diagnostic_report()
    assert report.level == LEVEL_OK and report.message.startswith('paused: commanding zero')
    assert report.values['paused'] is True
    rig.pause(False)
    rig.send(Twist(angular=vector_to_msg((0.0, 0.0, -math.radians(30)))))
    assert np.any(rig.step() != 0.0)
