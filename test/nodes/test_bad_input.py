"""Bad messages are dropped, with a warning or rmw's reason; nothing crashes or goes NaN."""

import math

from geometry_msgs.msg import PoseStamped, Twist
import numpy as np
import pytest
from rcl_interfaces.msg import Log
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.conversions import hand_rates_to_msg, joint_state_msg, time_msg
from wrist_singularity.nodes.parameters import ParameterError
from wrist_singularity.nodes.plant_node import PlantNode

WARN = 30


class Driver:
    """
    A node that feeds one node's inputs and records its outputs and logs.

    :param loop: the test Loop
    """

    def __init__(self, loop):
        self.loop = loop
        self.node = loop.add(Node('driver', context=loop.context))
        self.twists = self.node.create_publisher(Twist, 'hand_rates', 10)
        self.states = self.node.create_publisher(JointState, 'joint_states', 10)
        self.commands_out = self.node.create_publisher(JointState, 'joint_rate_cmd', 10)
        self.poses = self.node.create_publisher(PoseStamped, 'tip_pose', 10)
        self.received = {'joint_rate_cmd': [], 'hand_rates': [], 'joint_states': []}
        self.logs = []
        self.node.create_subscription(JointState, 'joint_rate_cmd',
                                      self.received['joint_rate_cmd'].append, 10)
        self.node.create_subscription(Twist, 'hand_rates', self.received['hand_rates'].append, 10)
        self.node.create_subscription(JointState, 'joint_states',
                                      self.received['joint_states'].append, 10)
        self.node.create_subscription(Log, '/rosout', self.logs.append, 100)

    def settle(self, seconds=0.3):
        """
        Spin a while so messages are delivered.

        :param seconds: wall seconds
        """
        self.loop.spin_for(seconds)

    def state(self, positions, names=JOINT_NAMES):
        """
        Publish a joint state stamped now.

        :param positions: joint angles
        :param names: joint names
        """
        msg = JointState(name=list(names), position=[float(x) for x in positions])
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.states.publish(msg)

    def warnings_from(self, node_name):
        """
        Return the warnings a node logged on /rosout.

        :param node_name: the logger name
        :returns: list of messages
        """
        return [log.msg for log in self.logs if log.name == node_name and log.level == WARN]


def test_controller_ignores_bad_twists_and_keeps_the_good_one(loop, reliability):
    loop.add(ControllerNode(context=loop.context,
                            parameter_overrides=[Parameter('command_timeout', value=5.0)]))
    driver = Driver(loop)
    driver.settle()
    driver.twists.publish(hand_rates_to_msg((0.0, 0.5, 0.0)))
    driver.settle()
    for bad in ((math.nan, 0, 0), (0, math.inf, 0), (0, 0, -math.inf), (1e6, 0, 0)):
        msg = Twist()
        msg.angular.x, msg.angular.y, msg.angular.z = (float(c) for c in bad)
        driver.twists.publish(msg)
    driver.settle()
    driver.state((math.pi / 2, 0.2, 0.0, 0.0))
    driver.settle()
    command = driver.received['joint_rate_cmd'][-1]
    assert list(command.name) == list(JOINT_NAMES)
    assert command.velocity[1] == 0.5
    warnings = driver.warnings_from('controller')
    assert len(warnings) == 1 and 'ignoring hand_rates' in warnings[0]
    reliability('Twist with NaN, +inf, -inf, 1e6 rad/s', 4,
                'dropped; one warning for all four; the last good hand rate kept', 'nothing')


def test_stale_hand_rates_count_as_zero(loop):
    loop.add(ControllerNode(context=loop.context,
                            parameter_overrides=[Parameter('command_timeout', value=0.2)]))
    driver = Driver(loop)
    driver.settle()
    driver.twists.publish(hand_rates_to_msg((0.0, 0.5, 0.0)))
    driver.settle(0.05)
    driver.state((math.pi / 2, 0.2, 0.0, 0.0))
    driver.settle(0.05)
    assert driver.received['joint_rate_cmd'][-1].velocity[1] == 0.5
    driver.settle(0.4)
    driver.state((math.pi / 2, 0.2, 0.0, 0.0))
    driver.settle(0.1)
    assert list(driver.received['joint_rate_cmd'][-1].velocity) == [0.0] * 4
    assert any('no hand_rates for 0.2 s' in w for w in driver.warnings_from('controller'))


def test_controller_drops_bad_joint_states(loop, reliability):
    loop.add(ControllerNode(context=loop.context))
    driver = Driver(loop)
    driver.settle()
    driver.state((0.0, 0.1, 0.2, 0.0), names=('a', 'b', 'c', 'd'))
    driver.state((0.0, 0.1, 0.2), names=JOINT_NAMES)
    driver.state((0.0, math.nan, 0.2, 0.0))
    driver.state((0.0, 0.1, 0.2, 0.0), names=('psi', 'psi', 'phi', 'alpha'))
    driver.states.publish(JointState())
    driver.settle()
    assert driver.received['joint_rate_cmd'] == []
    assert len(driver.warnings_from('controller')) == 1
    reliability('JointState with unknown names, 3 positions for 4 names, NaN, repeated '
                'names, empty', 5, 'dropped, no command computed; one warning', 'nothing')


def test_raw_exactly_at_the_singularity_publishes_finite_rates(loop, reliability):
    loop.add(ControllerNode(context=loop.context,
                            parameter_overrides=[Parameter('policy', value='raw')]))
    driver = Driver(loop)
    driver.settle()
    driver.twists.publish(hand_rates_to_msg((0.0, 0.0, -math.radians(30))))
    driver.settle()
    driver.state((math.pi / 2, math.pi / 2, 0.0, 0.0))
    driver.settle()
    velocity = np.array(driver.received['joint_rate_cmd'][-1].velocity)
    assert np.all(np.isfinite(velocity))
    # the command is wholly lost there: the wrist turns off the set at its rate limit
    assert np.max(np.abs(velocity)) == pytest.approx(paper.MAX_JOINT_RATE)
    reliability('raw policy exactly at theta = 90 deg with r = -30 deg/s', 1,
                f'finite command, peak {np.max(np.abs(velocity)):.2g} rad/s', 'nothing')


def test_plant_ignores_bad_commands(loop, reliability):
    plant = loop.add(PlantNode(context=loop.context))
    driver = Driver(loop)
    driver.settle()
    stamp = time_msg(0)
    for bad in (joint_state_msg(stamp, velocities=[math.nan, 0, 0, 0]),
                joint_state_msg(stamp, velocities=[1.0, 0, 0], names=JOINT_NAMES),
                joint_state_msg(stamp, velocities=[1.0], names=('elbow',)),
                JointState()):
        driver.commands_out.publish(bad)
    driver.settle(0.5)
    np.testing.assert_allclose(plant.model.joints, plant.model.initial_joints)
    states = driver.received['joint_states']
    assert states and all(np.all(np.isfinite(s.position)) for s in states)
    assert len(driver.warnings_from('plant')) == 1
    reliability('rate command with NaN, 3 rates for 4 names, unknown joint, empty', 4,
                'dropped by the plant; one warning; joints unchanged', 'nothing')


def test_plant_saturates_huge_commands(loop, reliability):
    plant = loop.add(PlantNode(context=loop.context))
    driver = Driver(loop)
    driver.settle()
    driver.commands_out.publish(joint_state_msg(time_msg(0), velocities=[1e12, 0, 0, 0]))
    loop.spin_until(lambda: plant.model.rates[0] != 0.0, 2.0)
    assert plant.model.rates[0] == math.radians(60)
    reliability('rate command of 1e12 rad/s', 1, "the plant's drive saturates at 60 deg/s",
                'nothing')


def test_command_ignores_bad_poses(loop, reliability):
    command = loop.add(CommandNode(context=loop.context))
    driver = Driver(loop)
    loop.add(ControllerNode(context=loop.context))
    driver.settle()
    bad_pose = PoseStamped()
    bad_pose.pose.position.x = math.nan
    driver.poses.publish(bad_pose)
    zero_quaternion = PoseStamped()
    zero_quaternion.pose.position.y = 6.0
    zero_quaternion.pose.orientation.w = 0.0
    driver.poses.publish(zero_quaternion)
    driver.settle()
    assert not command.running
    assert driver.received['hand_rates'] == []
    assert len(driver.warnings_from('command')) == 1
    reliability('tip pose with NaN, zero quaternion', 2,
                'dropped by the command node; one warning; no hand rate sent', 'nothing')


def test_float64_multi_array_output_in_the_configured_order(loop):
    loop.add(ControllerNode(context=loop.context, parameter_overrides=[
        Parameter('output_topic', value='/wrist_velocity_controller/commands'),
        Parameter('output_joints', value=['alpha', 'phi', 'theta', 'psi'])]))
    driver = Driver(loop)
    arrays = []
    driver.node.create_subscription(Float64MultiArray, '/wrist_velocity_controller/commands',
                                    arrays.append, 10)
    driver.settle()
    driver.twists.publish(hand_rates_to_msg((0.0, 0.5, 0.0)))
    driver.settle(0.05)
    driver.state((math.pi / 2, 0.2, 0.0, 0.0))
    driver.settle(0.2)
    command = driver.received['joint_rate_cmd'][-1]
    assert list(arrays[-1].data) == list(reversed(command.velocity))


@pytest.mark.parametrize('name, value, reason', [
    ('output_joints', ['psi', 'psi'], 'distinct, non-empty names'),
    ('joint_names', ['a', 'b'], '3 names'),
    ('joint_directions', [1, 1, 0, 1], r'\+1 or -1'),
    ('output_joints', [], 'wrong type'),
    ('output_topic', 'bad topic', 'not a valid topic name'),
])
def test_bad_output_parameters_stop_the_node(context, name, value, reason):
    with pytest.raises(ParameterError, match=reason):
        ControllerNode(context=context, parameter_overrides=[Parameter(name, value=value)])


def test_controller_warns_of_joint_states_far_slower_than_its_control_rate(loop):
    loop.add(ControllerNode(context=loop.context))
    driver = Driver(loop)
    driver.settle()
    for _ in range(8):  # 10 Hz against the default control_rate of 30 Hz
        driver.state((0.0, 0.1, 0.2, 0.0))
        driver.settle(0.1)
    driver.settle(0.2)  # the rate is judged when the steps are flushed to the monitor
    warnings = [w for w in driver.warnings_from('controller') if 'inputs arrive at' in w]
    assert len(warnings) == 1
    measured = float(warnings[0].split('arrive at ')[1].split(' Hz')[0])
    assert 7.0 < measured < 11.0 and 'configured for 30 Hz' in warnings[0]


def malformed(message):
    """Return bytes that no reader can take as the message: its CDR cut after the stamp."""
    return serialize_message(message)[:16]


def test_malformed_bytes_on_every_input_are_dropped_and_the_next_good_message_is_used(
        loop, reliability):
    plant = loop.add(PlantNode(context=loop.context, namespace='/plant'))
    controller = loop.add(ControllerNode(context=loop.context, namespace='/controller'))
    command = loop.add(CommandNode(context=loop.context, namespace='/command'))
    raw = loop.add(Node('raw', context=loop.context))
    inputs = (('/controller/joint_states', JointState(name=list(JOINT_NAMES))),
              ('/controller/hand_rates', Twist()),
              ('/plant/joint_rate_cmd', JointState(name=list(JOINT_NAMES), velocity=[1.0] * 4)),
              ('/command/tip_pose', PoseStamped()))
    publishers = [raw.create_publisher(type(message), topic, 10) for topic, message in inputs]
    answers = []
    raw.create_subscription(JointState, '/controller/joint_rate_cmd', answers.append, 10)
    loop.spin_until(lambda: all(p.get_subscription_count() for p in publishers), 5.0)
    for publisher, (_, message) in zip(publishers, inputs):
        publisher.publish(malformed(message))
        publisher.publish(b'\x00\x01\x00\x00' + b'\xff' * 40)
    # rmw drops bytes that do not deserialize, saying why on the console; the nodes run on
    good = joint_state_msg(controller.get_clock().now().to_msg(), (1.5, 0.2, 0.1, 0.0))
    publishers[0].publish(good)
    assert loop.spin_until(lambda: answers, 5.0), 'the good state after the bad was not answered'
    assert list(answers[-1].velocity) == [0.0] * 4
    steps = plant.steps
    assert loop.spin_until(lambda: plant.steps > steps, 5.0)
    assert all(math.isfinite(angle) for angle in plant.model.joints)
    assert not command.running
    reliability('CDR bytes cut short or garbled, on joint_states, hand_rates, joint_rate_cmd, '
                'tip_pose', 8, 'dropped by rmw, which says why on the console ("Fast CDR '
                'exception deserializing message"); the next good message is used', 'nothing')
