"""
Nothing moves without fresh inputs from one writer, under hostile stamps, clocks and values.

Each test drives one node as an attacker on the same domain would, and
asserts what the wrist receives.  Each also records a row of the
reliability table (``docs/reliability.md``).
"""

import math
import time

from geometry_msgs.msg import PoseStamped, Twist
import numpy as np
import pytest
from rcl_interfaces.msg import Log
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from wrist_singularity.core.kinematics import JOINT_NAMES, tip_position
from wrist_singularity.core.path import PathFollower
from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.conversions import hand_rates_to_msg, joint_state_msg, time_msg
from wrist_singularity.nodes.parameters import ParameterError
from wrist_singularity.nodes.plant_node import PlantNode

WARN, ERROR = 30, 40
NEAR_SINGULAR = (math.pi / 2, math.radians(85.0), 0.0, 0.0)


class Attacker:
    """
    A node that publishes a node's inputs and records its outputs and logs.

    :param loop: the test Loop
    :param name: the node's name
    """

    def __init__(self, loop, name='attacker'):
        self.loop = loop
        self.node = loop.add(Node(name, context=loop.context))
        self.twists = self.node.create_publisher(Twist, 'hand_rates', 10)
        self.states = self.node.create_publisher(JointState, 'joint_states', 10)
        self.clock = self.node.create_publisher(ClockMsg, '/clock', 10)
        self.commands = []
        self.arrays = []
        self.logs = []
        self.node.create_subscription(JointState, 'joint_rate_cmd', self.commands.append, 100)
        self.node.create_subscription(Float64MultiArray, '/wrist/commands', self.arrays.append,
                                      100)
        self.node.create_subscription(Log, '/rosout', self.logs.append, 100)

    def settle(self, timeout=5.0):
        """
        Spin until every other node's /rosout and outputs reach this one, then a little more.

        A warning sent before the subscriptions match would be lost to the test.

        :param timeout: wall seconds
        """
        others = len(self.loop.nodes) - 1
        self.loop.spin_until(lambda: self.node.count_publishers('/rosout') >= others + 1,
                             timeout)
        self.loop.spin_for(0.2)

    def state(self, positions=NEAR_SINGULAR, stamp=None):
        """
        Publish a joint state, stamped now unless a stamp is given.

        :param positions: joint angles
        :param stamp: a ``builtin_interfaces/Time``, or None for now
        """
        msg = JointState(name=list(JOINT_NAMES), position=[float(x) for x in positions])
        msg.header.stamp = stamp if stamp is not None else self.node.get_clock().now().to_msg()
        self.states.publish(msg)

    def steps(self, count, period=1 / 30, **kwargs):
        """
        Publish joint states ``period`` apart and spin in between.

        :param count: how many
        :param period: wall seconds between them
        :param kwargs: passed to :meth:`state`
        """
        for _ in range(count):
            self.state(**kwargs)
            self.loop.spin_for(period)

    def warnings(self, node_name, level=WARN):
        """
        Return what a node logged at a level on /rosout.

        :param node_name: the logger name
        :param level: the log level
        :returns: list of messages
        """
        return [log.msg for log in self.logs if log.name == node_name and log.level == level]

    def velocities(self):
        """
        Return the commanded rates received so far.

        :returns: array, one row per command
        """
        return np.array([list(c.velocity) for c in self.commands])


def controller(loop, *overrides):
    """
    Add a controller with parameter overrides given as ``(name, value)`` pairs.

    :param loop: the test Loop
    :param overrides: pairs
    :returns: the node
    """
    return loop.add(ControllerNode(context=loop.context, parameter_overrides=[
        Parameter(name, value=value) for name, value in overrides]))


def set_remote(loop, node_name, name, value):
    """
    Set one parameter through the parameter service.

    :param loop: the test Loop
    :param node_name: the remote node
    :param name: parameter name
    :param value: the value
    :returns: the ``SetParametersResult``
    """
    client = AsyncParameterClient(loop.add(Node(f'setter_{time.monotonic_ns()}',
                                                context=loop.context)), node_name)
    assert client.wait_for_services(timeout_sec=5.0)
    return loop.wait_for(client.set_parameters([Parameter(name, value=value)])).results[0]


def test_zero_stamps_are_stepped_on_with_a_warning_not_frozen(loop, reliability):
    controller(loop, ('command_timeout', 2.0))
    attacker = Attacker(loop)
    attacker.settle()
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    attacker.steps(20, stamp=time_msg(0))
    commands = len(attacker.commands)
    # before: one step, then nothing (the pacer waited for time to advance), silently
    assert commands >= 15
    assert attacker.velocities()[-1][1] == pytest.approx(0.3)
    warnings = [w for w in attacker.warnings('controller') if 'stamped 0' in w]
    assert len(warnings) == 1
    reliability('joint_states stamped 0 (as `ros2 topic pub` sends them), 20 states', 20,
                f'{commands} steps, on the arrival times; one warning', 'nothing')


@pytest.mark.parametrize('offset, words', [(-3.0, 'older than'), (+3.0, 'ahead of')])
def test_far_past_and_future_stamps_are_dropped_with_a_warning(loop, reliability, offset,
                                                               words):
    controller(loop)
    attacker = Attacker(loop)
    attacker.settle()
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    now = attacker.node.get_clock().now().nanoseconds
    attacker.steps(10, stamp=time_msg(int(now + offset * 1e9)))
    assert attacker.commands == []
    assert any(words in w for w in attacker.warnings('controller'))
    reliability(f'joint_states stamped {abs(offset)} s in the '
                f"{'past' if offset < 0 else 'future'}, 10 states", 10,
                f'dropped, no command computed; warned ("{words} ...")', 'nothing')


def test_a_state_older_than_the_last_one_is_dropped(loop):
    controller(loop)
    attacker = Attacker(loop)
    attacker.settle()
    now = attacker.node.get_clock().now().nanoseconds
    attacker.state(stamp=time_msg(now))
    attacker.loop.spin_until(lambda: attacker.commands, 1.0)
    attacker.state(stamp=time_msg(now - 20_000_000))
    attacker.loop.spin_for(0.1)
    assert len(attacker.commands) == 1
    assert any('before the last one taken' in w for w in attacker.warnings('controller'))


def test_states_that_waited_in_a_queue_are_not_stepped_on(loop, reliability):
    controller(loop, ('command_timeout', 2.0))
    attacker = Attacker(loop)
    attacker.settle()
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    attacker.loop.spin_for(0.1)
    now = attacker.node.get_clock().now().nanoseconds
    # a controller stalled for 0.1 s finds these three in its queue, each younger than the
    # 0.1 s a state may be old, 40 ms apart: more than a control period
    stamps = [time_msg(int(now - age * 1e9)) for age in (0.08, 0.04, 0.0)]
    for stamp in stamps:
        attacker.state(stamp=stamp)
    attacker.loop.spin_for(0.3)
    # before: a command from each of the three, the first two from where the wrist was
    assert [command.header.stamp for command in attacker.commands] == stamps[-1:]
    # a state that waited elsewhere arrives alone, too old: dropped
    old = time_msg(attacker.node.get_clock().now().nanoseconds - 150_000_000)
    attacker.state(stamp=old)
    attacker.loop.spin_for(0.3)
    assert all(command.header.stamp != old for command in attacker.commands)
    assert any('older than 0.1 s' in w for w in attacker.warnings('controller'))
    reliability('controller stalled, 3 queued joint_states 80, 40 and 0 ms old', 3,
                'the two older ones replaced in the queue by the newest (depth 1); one step, '
                'from the newest', 'nothing')
    reliability('a joint_state 0.15 s old arrives alone', 1,
                'dropped (older than 3 control periods, 0.1 s), warned', 'nothing')


def test_a_second_joint_state_writer_stops_the_wrist(loop, reliability):
    controller(loop)
    attacker = Attacker(loop)
    spoof = Attacker(loop, 'spoof')
    attacker.loop.spin_for(0.5)
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    for _ in range(30):
        attacker.state()
        attacker.loop.spin_for(0.02)
        spoof.state(positions=(math.pi / 2, 0.0, 0.0, 0.0))
        attacker.loop.spin_for(0.013)
    rates = attacker.velocities()
    # before: every command came from whichever state arrived; now none moves the wrist
    assert len(rates) > 20 and np.all(rates[-20:] == 0.0)
    errors = attacker.warnings('controller', ERROR)
    assert any('2 publishers on /joint_states' in e and '/spoof' in e for e in errors)
    report = loop.nodes[0].diagnostic_report()
    assert report.level == 2 and '2 publishers on /joint_states' in report.message
    spoof.node.destroy_node()
    loop.nodes.remove(spoof.node)
    attacker.loop.spin_for(0.5)
    # one writer again from this state on: hand rates sent before it are forgotten
    attacker.steps(1)
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    attacker.steps(5)
    assert attacker.velocities()[-1][1] != 0.0
    reliability('a second publisher on joint_states, stamped 20 ms after each real state', 60,
                'zero rates from the moment the middleware matched the spoof; ERROR naming '
                'both on /diagnostics; control resumed when the spoof left',
                'nothing: no step was computed from either writer meanwhile')


def test_not_one_state_of_a_second_writer_is_stepped_on(each_loop, reliability):
    # each executor takes the matched event before the first message of the writer it tells of
    loop = each_loop
    controller(loop, ('command_timeout', 5.0))
    attacker = Attacker(loop)
    attacker.settle()
    stepped_on, spoofs = [], 3
    for index in range(spoofs):
        # one writer again from the first state on: hand rates sent before it are forgotten
        attacker.steps(1)
        attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
        attacker.steps(5)
        assert attacker.velocities()[-1][1] != 0.0
        spoof = loop.add(Node(f'spoof{index}', context=loop.context))
        states = spoof.create_publisher(JointState, 'joint_states', 10)
        # its first state goes out the moment its writer is matched
        loop.spin_until(lambda: states.get_subscription_count() > 0, 5.0)
        stamp = spoof.get_clock().now().to_msg()
        states.publish(joint_state_msg(stamp, positions=(math.pi / 2, 0.0, 0.0, 0.0)))
        loop.spin_for(0.1)
        stepped_on += [c for c in attacker.commands
                       if c.header.stamp == stamp and any(c.velocity)]
        loop.remove(spoof)
        loop.spin_for(0.1)
    # before: the writers were counted 20 times a second, and a state in between was stepped on;
    # with the EventsExecutor, rclpy's matched event alone is acted on after that state
    assert stepped_on == []
    assert sum('2 publishers on /joint_states' in e
               for e in attacker.warnings('controller', ERROR)) == spoofs
    reliability('a second publisher on joint_states sends its first state the moment it is '
                'matched (either executor)', spoofs,
                'each first state held still (zero rates), ERROR naming the writers', 'nothing')


def test_a_second_hand_rate_writer_stops_the_wrist(loop):
    controller(loop)
    attacker = Attacker(loop)
    rogue = Attacker(loop, 'rogue')
    attacker.loop.spin_for(0.5)
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    rogue.twists.publish(hand_rates_to_msg((0.0, -0.3, 0.0)))
    attacker.steps(10)
    assert np.all(attacker.velocities()[-5:] == 0.0)
    assert any('2 publishers on /hand_rates' in e for e in attacker.warnings('controller', ERROR))


def test_the_hand_rates_of_a_writer_that_left_do_not_move_the_wrist(loop):
    controller(loop, ('command_timeout', 5.0))
    attacker = Attacker(loop)
    rogue = loop.add(Node('rogue', context=loop.context))
    twists = rogue.create_publisher(Twist, 'hand_rates', 10)
    attacker.settle()
    attacker.steps(3)
    twists.publish(hand_rates_to_msg((0.0, -0.3, 0.0)))
    attacker.steps(3)
    assert np.all(attacker.velocities()[-3:] == 0.0)
    loop.nodes.remove(rogue)
    rogue.destroy_node()
    loop.spin_for(0.1)
    # before: its -0.3 rad/s, still fresh, was followed once one writer was left
    attacker.steps(5)
    assert np.all(attacker.velocities()[-5:] == 0.0)


def test_a_second_rate_command_writer_stands_the_plant_still(each_loop, reliability):
    loop = each_loop
    plant = loop.add(PlantNode(context=loop.context))
    writers = [loop.add(Node(name, context=loop.context)) for name in ('good', 'rogue')]
    publishers = [w.create_publisher(JointState, 'joint_rate_cmd', 10) for w in writers]
    loop.spin_for(0.5)
    start = plant.model.joints.copy()
    for _ in range(30):
        for publisher, rate in zip(publishers, (0.5, -0.5)):
            publisher.publish(joint_state_msg(time_msg(0), velocities=[rate, 0.0, 0.0, 0.0]))
        loop.spin_for(1 / 30)
    # before: the rogue's rate was applied on the steps it happened to win
    np.testing.assert_array_equal(plant.model.joints, start)
    report = plant.diagnostic_report()
    assert report.level == 2 and '2 publishers on /joint_rate_cmd' in report.message
    # the rogue leaves with its command the last one taken; before, it was applied once the
    # plant counted one writer again
    loop.remove(writers[1])
    loop.spin_for(0.3)
    np.testing.assert_array_equal(plant.model.joints, start)
    publishers[0].publish(joint_state_msg(time_msg(0), velocities=[0.5, 0.0, 0.0, 0.0]))
    loop.spin_until(lambda: plant.model.joints[0] > start[0], 2.0)
    assert plant.model.joints[0] > start[0]
    reliability('a second publisher on joint_rate_cmd, 30 pairs of opposite commands (either '
                'executor)', 60,
                'the plant stood still; ERROR naming both writers', 'nothing: joints unchanged')


@pytest.mark.parametrize('node_class, name, value, words', [
    (ControllerNode, 'command_timeout', 3600.0, 'out of range'),
    (ControllerNode, 'state_timeout', 1e-9, 'out of range'),
    (ControllerNode, 'control_rate', 1e-9, 'out of range'),
    (ControllerNode, 'max_joint_accel', 0.01, 'cannot stop the wrist'),
    (ControllerNode, 'max_joint_accel', 1e-9, 'cannot stop the wrist'),
    (ControllerNode, 'max_joint_rate', 100.0, 'out of range'),
    (ControllerNode, 'use_sim_time', True, 'fixed after start'),
    (ControllerNode, 'output_joints', ['phi', 'theta', 'psi', 'alpha'], 'read-only'),
    (PlantNode, 'command_timeout', 3600.0, 'out of range'),
    (PlantNode, 'use_sim_time', True, 'fixed after start'),
    (CommandNode, 'use_sim_time', True, 'fixed after start'),
    (CommandNode, 'publish_rate', 1e-9, 'out of range'),
    (CommandNode, 'waypoints', [0.0, 0.0, 0.0], 'has no direction'),
])
def test_settings_that_would_switch_the_stopping_off_are_refused(loop, reliability, node_class,
                                                                 name, value, words):
    node = loop.add(node_class(context=loop.context))
    before = node.get_parameter(name).value
    result = set_remote(loop, node.get_name(), name, value)
    assert not result.successful
    assert words in result.reason
    assert node.get_parameter(name).value == before
    reliability(f'set `{name}` to {value!r} on the {node.get_name()} at run time', 1,
                f'refused: "{result.reason}"', 'nothing: old value kept')


def test_raw_is_refused_while_a_hardware_output_is_on(loop, context, reliability):
    node = controller(loop, ('output_topic', '/wrist/commands'))
    result = set_remote(loop, 'controller', 'policy', 'raw')
    assert not result.successful and 'allow_raw_output' in result.reason
    assert node.policy.name == 'scaled'
    with pytest.raises(ParameterError, match='refused while output_topic is set'):
        ControllerNode(context=context, parameter_overrides=[
            Parameter('output_topic', value='/wrist/commands'), Parameter('policy', value='raw')])
    allowed = ControllerNode(context=context, parameter_overrides=[
        Parameter('output_topic', value='/wrist/other'), Parameter('policy', value='raw'),
        Parameter('allow_raw_output', value=True)])
    assert allowed.policy.name == 'raw'
    allowed.destroy_node()
    reliability('set `policy` to raw with output_topic on', 1, f'refused: "{result.reason}"',
                'nothing: policy stays scaled')


def test_an_output_topic_of_another_type_is_a_clear_start_error(loop, context):
    other = loop.add(Node('other', context=context))
    other.create_publisher(Twist, '/wrist_cmd', 10)
    with pytest.raises(ParameterError, match='cannot carry std_msgs/Float64MultiArray'):
        ControllerNode(context=context,
                       parameter_overrides=[Parameter('output_topic', value='/wrist_cmd')])


def test_waypoints_without_a_direction_stop_the_command_node_at_start(context):
    with pytest.raises(ParameterError, match='has no direction'):
        CommandNode(context=context,
                    parameter_overrides=[Parameter('waypoints', value=[0.0, 0.0, 0.0])])


def test_a_hand_held_still_does_not_move_the_wrist_under_any_policy(loop, reliability):
    node = controller(loop, ('policy', 'redundant'))
    attacker = Attacker(loop)
    attacker.settle()
    peaks = {}
    for policy in ('redundant', 'gradient', 'scaled', 'dls'):
        assert set_remote(loop, 'controller', 'policy', policy).successful
        attacker.twists.publish(hand_rates_to_msg((1e-9, 0.0, 0.0)))
        attacker.commands.clear()
        attacker.steps(10)
        peaks[policy] = float(np.max(np.abs(attacker.velocities())))
    # before: redundant turned psi and phi at 60 deg/s for a hand rate of 1e-9 rad/s
    assert peaks == dict.fromkeys(peaks, 0.0)
    assert node.get_parameter('hand_rate_deadband').value > 1e-9
    reliability('hand rate of 1e-9 rad/s near theta = 85 deg, each 4-axis and 3-axis policy',
                40, 'every joint rate 0 (below hand_rate_deadband)', 'nothing')


def test_a_hostile_joint_state_is_quoted_in_a_few_words(loop, reliability):
    controller(loop)
    attacker = Attacker(loop)
    attacker.settle()
    names = [f'j{k}' for k in range(100_000)]
    attacker.states.publish(JointState(name=names, position=[0.0] * len(names)))
    attacker.loop.spin_for(1.0)
    warnings = attacker.warnings('controller')
    assert warnings and max(len(w) for w in warnings) < 300
    assert '99996 more' in warnings[0]
    reliability('JointState with 100,000 joint names', 1,
                f'dropped; one warning of {len(warnings[0])} characters', 'nothing')


def test_a_simulated_clock_that_jumps_back_forgets_the_dead_commander(loop, reliability):
    controller(loop, ('use_sim_time', True))
    attacker = Attacker(loop)
    attacker.settle()
    seconds = 110.0

    def tick(count):
        nonlocal seconds
        for _ in range(count):
            stamp = time_msg(int(seconds * 1e9))
            attacker.clock.publish(ClockMsg(clock=stamp))
            attacker.loop.spin_for(0.005)
            attacker.state(stamp=stamp)
            attacker.loop.spin_for(0.02)
            seconds += 1 / 30

    tick(3)
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    tick(5)
    assert attacker.velocities()[-1][1] == pytest.approx(0.3)
    seconds = 0.0
    attacker.commands.clear()
    tick(10)
    # before: the last hand rate, 110 s "in the future", was followed for 110 s
    assert len(attacker.commands) >= 5 and np.all(attacker.velocities()[:, 1] == 0.0)
    assert any('clock jumped' in w for w in attacker.warnings('controller'))
    reliability('simulated clock restarted (110 s -> 0) with the commander gone', 10,
                'the jump forgot every input: zero rates until fresh hand rates', 'nothing')


@pytest.mark.parametrize('node_class', [ControllerNode, PlantNode])
def test_two_clock_sources_20_s_apart_give_one_warning_not_thirty_a_second(loop, reliability,
                                                                           node_class):
    loop.add(node_class(context=loop.context,
                        parameter_overrides=[Parameter('use_sim_time', value=True)]))
    attacker = Attacker(loop)
    attacker.settle()
    name = loop.nodes[0].get_name()
    start = time.monotonic()
    ticks = 0
    while time.monotonic() - start < 2.0:
        for offset in (0.0, 20.0):
            attacker.clock.publish(ClockMsg(clock=time_msg(int((100.0 + offset + ticks / 30)
                                                               * 1e9))))
            attacker.loop.spin_for(1 / 60)
        ticks += 1
    attacker.loop.spin_for(0.3)
    jumps = [w for w in attacker.warnings(name) if 'clock jumped' in w]
    # before: the plant warned of every jump, about 30 a second
    assert len(jumps) == 1, jumps
    reliability(f'{name} under two /clock sources 20 s apart, {2 * ticks} messages in 2 s',
                2 * ticks, 'one clock-jump warning (each kind at most once in 5 s)', 'nothing')


def test_a_frozen_clock_still_stops_the_wrist(loop, reliability):
    controller(loop, ('use_sim_time', True), ('state_timeout', 0.3))
    attacker = Attacker(loop)
    attacker.settle()
    stamp = time_msg(5_000_000_000)
    attacker.clock.publish(ClockMsg(clock=stamp))
    attacker.loop.spin_for(0.05)
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    attacker.loop.spin_for(0.05)
    attacker.state(stamp=stamp)
    attacker.loop.spin_for(0.05)
    assert attacker.velocities()[-1][1] == pytest.approx(0.3)
    started = time.monotonic()
    attacker.loop.spin_until(lambda: attacker.velocities()[-1][1] == 0.0, 10.0)
    waited = time.monotonic() - started
    # before: the watchdogs ran on the frozen clock and never fired; expected: the timeout and
    # one watchdog period (0.35 s), bounded at five times that
    assert attacker.velocities()[-1][1] == 0.0
    assert waited < 5 * (0.3 + 0.05)
    reliability('simulated clock frozen (its source died) with the last command non-zero', 1,
                f'zero rates {waited:.2f} s later (state_timeout 0.3 s, monotonic watchdog)',
                'nothing')


def test_the_step_length_is_the_measured_time_between_states(loop, reliability):
    controller(loop, ('max_joint_accel', 2.0), ('command_timeout', 2.0))
    attacker = Attacker(loop)
    attacker.settle()
    now = attacker.node.get_clock().now().nanoseconds
    at_rest = (1.0, 0.0, 0.0, 0.0)
    attacker.state(positions=at_rest, stamp=time_msg(now))
    attacker.loop.spin_for(0.1)
    attacker.twists.publish(hand_rates_to_msg((0.0, 0.3, 0.0)))
    attacker.loop.spin_for(0.05)
    for k in (1, 2):
        attacker.state(positions=at_rest, stamp=time_msg(now + k * 100_000_000))
        attacker.loop.spin_for(0.1)
    theta_rates = attacker.velocities()[:, 1]
    # from rest, 0.1 s steps at 2 rad/s^2: 0.2 rad/s, then the commanded 0.3
    # (before: 2 rad/s^2 over the configured 1/30 s, 0.067 rad/s a step)
    assert theta_rates[0] == 0.0
    assert theta_rates[1] == pytest.approx(0.2)
    assert theta_rates[2] == pytest.approx(0.3)
    assert any('configured for 30 Hz' in w for w in attacker.warnings('controller'))
    reliability('joint_states at 10 Hz into a controller configured for 30 Hz', 3,
                'each step as long as the measured 0.1 s (the acceleration limit held per '
                'second, not per message); the rate warned of', 'nothing')


def test_a_fast_command_rate_does_not_make_fast_corrections():
    follower = PathFollower()
    off_path = tip_position((math.pi / 2 + 0.04, 0.3, 0.0, 0.0), 6.0)
    follower.resume(off_path)
    assert follower.target == 1
    command = follower.command(off_path, np.eye(3), 0.001)
    # before: half the 0.04 rad error per 1 ms step, about 19 rad/s
    assert np.linalg.norm(command.hand_rates) <= 2 * follower.hand_rate + 1e-12


def test_a_start_with_no_controller_moves_nothing_later(loop, reliability):
    command = loop.add(CommandNode(context=loop.context, parameter_overrides=[
        Parameter('autostart', value=False)]))
    poses = loop.add(Node('poses', context=loop.context)).create_publisher(
        PoseStamped, 'tip_pose', 10)
    client = loop.add(Node('caller', context=loop.context)).create_client(Trigger, 'command/start')
    loop.spin_for(0.3)
    pose = PoseStamped()
    pose.pose.position.y = 6.0
    pose.pose.orientation.w = 1.0
    poses.publish(pose)
    loop.spin_for(0.2)
    assert client.wait_for_service(timeout_sec=5.0)
    response = loop.wait_for(client.call_async(Trigger.Request()))
    assert not response.success and 'nothing listens on hand_rates' in response.message
    listener = Attacker(loop, 'late_controller')
    twists = []
    listener.node.create_subscription(Twist, 'hand_rates', twists.append, 10)
    for _ in range(10):
        poses.publish(pose)
        loop.spin_for(0.05)
    # before: the start was accepted and the late controller got the path's hand rates
    assert not command.running and twists == []
    reliability('`command/start` while no controller runs, a controller appearing later', 1,
                f'refused: "{response.message}"; no hand rate sent later', 'nothing')


def test_the_path_waits_for_a_controller_and_stops_when_it_leaves(each_loop):
    loop = each_loop
    command = loop.add(CommandNode(context=loop.context))
    tip = loop.add(Node('tip', context=loop.context))
    poses = tip.create_publisher(PoseStamped, 'tip_pose', 10)

    def pose_sent():
        pose = PoseStamped()
        pose.header.stamp = tip.get_clock().now().to_msg()
        pose.pose.position.y, pose.pose.orientation.w = 6.0, 1.0
        poses.publish(pose)
        loop.spin_for(1 / 30)
        return True

    for _ in range(10):
        pose_sent()
    assert not command.running
    listener = loop.add(Node('late_controller', context=loop.context))
    twists = []
    listener.create_subscription(Twist, 'hand_rates', twists.append, 10)
    # the listener is counted when the middleware matches it, not asked for on every pose
    assert loop.spin_until(lambda: pose_sent() and command.running and twists, 5.0)
    loop.remove(listener)
    assert loop.spin_until(lambda: pose_sent() and not command.running, 5.0)
