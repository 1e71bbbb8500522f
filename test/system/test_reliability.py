"""
Faults and load: restarts, lost states, message loss, floods, bad files.

Each test asserts that nothing was lost (no crash, no non-finite value on
any topic, no joint rate beyond its limit) and records its figures for the
README's reliability table (see ``reliability`` in conftest).
"""

import math
from pathlib import Path
import random
import resource
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Twist, TwistStamped
import numpy as np
import pytest

from rcl_interfaces.msg import Log
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.conversions import hand_rates_to_msg, joint_state_msg
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.tools.processes import stop_process_group
from wrist_singularity.tools.recorder import RecorderNode

LIMIT = math.radians(60)
END = np.array([6.0, 0.0, 0.0])
ROOT = Path(__file__).resolve().parents[2]


def all_finite(recorder):
    """
    Check every recorded message's numbers, and the joint rates' limit.

    :param recorder: a RecorderNode
    :returns: ``(number of messages checked, largest joint rate seen)``
    """
    peak = 0.0
    for record in recorder.messages:
        msg = record.message()
        if record.topic == 'hand_rates':
            values = [msg.angular.x, msg.angular.y, msg.angular.z]
        elif record.topic in ('joint_states', 'joint_rate_cmd'):
            values = list(msg.position) + list(msg.velocity)
            peak = max([peak] + [abs(v) for v in msg.velocity])
        elif record.topic == 'tip_pose':
            p, q = msg.pose.position, msg.pose.orientation
            values = [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
        else:
            continue
        assert all(math.isfinite(v) for v in values), (record.topic, values)
    return len(recorder.messages), peak


def tip(recorder):
    """
    Return the last recorded tip position.

    :param recorder: a RecorderNode
    :returns: 3-vector, or None
    """
    poses = [m for m in recorder.messages if m.topic == 'tip_pose']
    if not poses:
        return None
    position = poses[-1].message().pose.position
    return np.array([position.x, position.y, position.z])


def node_process(name, *ros_args):
    """
    Start one node executable as a process (``python -m``), as ros2 run would.

    :param name: ``plant``, ``controller`` or ``command``
    :param ros_args: arguments after ``--ros-args``
    :returns: the Popen
    """
    command = [sys.executable, '-m', f'wrist_singularity.nodes.{name}_node']
    if ros_args:
        command += ['--ros-args', *ros_args]
    return subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def commands_heard(watch):
    """
    Return how many joint rate commands that move a joint the watch's watchers have heard.

    :param watch: the test's :class:`Watch`
    """
    return sum(1 for recorder in watch.recorders
               for _, message in recorder.of_topic('joint_rate_cmd')
               if any(abs(rate) > 0.0 for rate in message.velocity))


def start_path(watch):
    """
    Ask the command node to start the path again, from a new watcher if one cannot reach it.

    :param watch: the test's :class:`Watch`
    """
    for attempt in range(3):
        try:
            start_path_when_stopped(watch.watcher, watch.recorder)
            return
        except AssertionError:
            if attempt == 2:
                raise
            watch.renew()  # this watcher may be the deaf one


def start_path_when_stopped(loop, node):
    """
    Call the command node's ``~/start`` once a controller listens, if the path stopped.

    A request is sent again after 5 s without an answer: a client made just now
    can see the service before the service sees it, and the answer is lost.

    :param loop: the test Loop
    :param node: a node of the test to call from
    """
    client = node.create_client(Trigger, '/command/start')
    assert client.wait_for_service(timeout_sec=10.0)
    assert loop.spin_until(lambda: node.count_subscribers('hand_rates') > 0, 30)
    for _ in range(3):
        future = client.call_async(Trigger.Request())
        if loop.spin_until(future.done, 5.0):
            return future.result()
        client.remove_pending_request(future)
    raise AssertionError('command/start did not answer three requests')


QUIET = 5.0
"""Seconds without a tip pose after which a watcher counts as deaf (the plant sends 30 a
second)."""


class Watch:
    """
    Watch the tip after a kill from participants made after it, a new one whenever one is deaf.

    Killing one subscriber with SIGKILL can leave another participant of the host
    hearing nothing more over Fast DDS's shared memory (eProsima/Fast-DDS#5469,
    open): in CI the test's recorder once heard no tip pose after the
    controller's restart while the command node, on the same topic, finished the
    path (docs/reliability.md).  The nodes' recovery is what the restart tests
    measure, so each watcher that hears no tip pose for :data:`QUIET` seconds is
    followed by one on a new participant.

    :param new_loop: the ``new_loop`` fixture's function
    """

    def __init__(self, new_loop):
        self.new_loop = new_loop
        self.recorders = []
        self.watcher = None
        self.renew()

    def renew(self):
        """Watch from a new participant from now on."""
        self.watcher = self.new_loop()
        self.recorders.append(self.watcher.add(RecorderNode(
            node_name=f'recorder_after_kill_{len(self.recorders)}',
            context=self.watcher.context)))
        self._heard, self._since = 0, time.monotonic()

    @property
    def recorder(self):
        """Return the newest watcher's recorder."""
        return self.recorders[-1]

    def spin_until(self, condition, timeout):
        """
        Spin the newest watcher until ``condition(recorder)`` holds, renewing a deaf one.

        :param condition: callable of a RecorderNode, returning a bool
        :param timeout: wall seconds
        :returns: the last value of ``condition``
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.watcher.spin_until(lambda: condition(self.recorder), 0.5):
                return True
            heard = len(self.recorder.of_topic('tip_pose'))
            if heard > self._heard:
                self._heard, self._since = heard, time.monotonic()
            elif time.monotonic() - self._since > QUIET:
                self.renew()
        return condition(self.recorder)


ARGS = {'plant': (), 'controller': ('-p', 'policy:=redundant'), 'command': ()}

SUPERVISOR_RESTARTS = (('controller',), ('controller',), ('plant', 'controller', 'command'))
"""
What the test restarts, as a supervisor would, each time the path stands still for 30 s.

A SIGKILL can leave the host's other Fast DDS participants hearing nothing more over shared
memory (eProsima/Fast-DDS#5469, open), even from a restarted node (Watch above). In CI a
restarted controller took two joint states 0.3 s late and then was silent for 60 s; one that
lived through the command node's kill heard no joint state after it and commanded zero; and
once three controllers in a row heard nothing from the plant or the command node that had
lived through the kill, each printing only its start line. So the controller is restarted
twice, then every node: the survivors are restarted too, and the path must finish with them.
"""


@pytest.mark.parametrize('victim', ['controller', 'plant', 'command'])
def test_restart_of_one_node_mid_path(loop, new_loop, reliability, victim):
    processes = {name: node_process(name, *ARGS[name]) for name in ARGS}
    recorder = loop.add(RecorderNode(context=loop.context))
    silent = []
    try:
        assert loop.spin_until(lambda: tip(recorder) is not None and tip(recorder)[2] < -3.0,
                               30), 'the path did not get under way'
        stop_process_group(processes[victim], signal.SIGKILL)
        watch = Watch(new_loop)
        watch.spin_until(lambda recorder: False, 0.5)
        processes[victim] = node_process(victim, *ARGS[victim])
        restarted = time.monotonic()

        def done(recorder):
            return tip(recorder) is not None and np.linalg.norm(tip(recorder) - END) < 0.02

        for attempt in range(len(SUPERVISOR_RESTARTS) + 1):
            if victim == 'controller' or attempt > 0:
                # the killed controller leaves the graph within its 1 s lease; if the new one
                # is not up by then the command node stops the path, as it says, until ~/start
                start_path(watch)
            before = commands_heard(watch)
            finished = watch.spin_until(done, 30)
            if not finished and commands_heard(watch) > before:
                finished = watch.spin_until(done, 30)  # it commands: its own 60 s
            if finished or attempt == len(SUPERVISOR_RESTARTS):
                break
            for name in SUPERVISOR_RESTARTS[attempt]:
                status = stop_process_group(processes[name])
                silent.append((name, status[1][-1500:]))
                processes[name] = node_process(name, *ARGS[name])
            restarted = time.monotonic()
        finished_after = time.monotonic() - restarted
        counts = [all_finite(each) for each in [recorder] + watch.recorders]
    finally:
        statuses = {name: stop_process_group(process) for name, process in processes.items()}
    logs = '\n'.join(f'--- {name}:\n{stderr[-3000:]}' for name, (_, stderr) in statuses.items())
    heard = [len(each.of_topic('tip_pose')) for each in watch.recorders]
    earlier = ''.join(f'--- an earlier {name}, stopped by the test:\n{stderr}\n'
                      for name, stderr in silent)
    assert finished, (f'the path did not finish after restarting the {victim}: tip '
                      f'{tip(watch.recorder)}; tip poses heard by each watcher {heard}\n'
                      f'{earlier}{logs}')
    checked, peak = sum(count for count, _ in counts), max(peak for _, peak in counts)
    assert peak <= LIMIT + 1e-9
    for name, (status, stderr) in statuses.items():
        assert status == 0, (name, stderr)
    restarts = f' and {len(silent)} more by the test' if silent else ''
    reliability(f'{victim} killed (SIGKILL) mid-path and restarted, separate processes', 1,
                f'path finished {finished_after:.1f} s after the restart{restarts}',
                f'nothing: {checked} messages finite, peak joint rate '
                f'{math.degrees(peak):.1f} deg/s <= 60')


def killed_controller_restarted(loop):
    """
    Kill a controller driving an in-process plant, start another, then a second live one.

    :param loop: the test Loop, a participant made for this attempt
    :returns: ``(spoke, followed, followed_after, refused, still, statuses)``; ``spoke``
        False: the test's participant heard no command of the new controller
    """
    loop.add(PlantNode(context=loop.context))
    driver = loop.add(Node('driver', context=loop.context))
    twists = driver.create_publisher(Twist, 'hand_rates', 10)
    states, commands = [], []
    driver.create_subscription(JointState, 'joint_states', states.append, 100)
    driver.create_subscription(JointState, 'joint_rate_cmd', commands.append, 100)
    driver.create_timer(1 / 30, lambda: twists.publish(hand_rates_to_msg((0.0, 0.05, 0.0))))

    def moving():
        return bool(states) and any(states[-1].velocity)

    processes = [node_process('controller')]
    followed = followed_after = refused = still = None
    try:
        assert loop.spin_until(moving, 30), 'the first controller never moved the plant'
        stop_process_group(processes[0], signal.SIGKILL)
        assert loop.spin_until(lambda: not moving(), 5), 'the plant went on without commands'
        commands.clear()
        processes.append(node_process('controller'))
        spoke = loop.spin_until(lambda: bool(commands), 30)
        if spoke:
            answered = time.monotonic()
            followed = loop.spin_until(moving, 5)
            followed_after = time.monotonic() - answered
            processes.append(node_process('controller'))  # a live second writer
            refused = loop.spin_until(lambda: driver.count_publishers('joint_rate_cmd') == 2
                                      and not moving(), 30)
            loop.spin_for(1.0)
            still = not moving()
    finally:
        statuses = [stop_process_group(process) for process in processes]
        for node in list(loop.nodes):
            loop.remove(node)  # a second attempt's controller must find one plant, one driver
    return spoke, followed, followed_after, refused, still, statuses


def test_a_killed_controller_restarted_is_followed_within_a_second(new_loop, reliability):
    # the plant is the test's own node: a SIGKILL that leaves the test's participant deaf over
    # shared memory (eProsima/Fast-DDS#5469, Watch above) leaves it hearing no command, while
    # the new controller says it follows the twists it hears from the test. The test is then
    # run again, from a new participant, at most twice
    for attempt in range(3):
        spoke, followed, followed_after, refused, still, statuses = (
            killed_controller_restarted(new_loop()))
        following = 'hand_rates received: following them' in statuses[1][1]
        if spoke or not following:
            break
    assert spoke, (f'the new controller never spoke (attempt {attempt + 1})',
                   statuses[1][1][-2000:])
    # before: the plant refused the new controller for 17-18 s ("2 publishers on
    # /joint_rate_cmd"), until the dead writer's 20 s DDS lease ran out
    assert followed and followed_after < 1.0, (followed_after, statuses[1][1][-2000:])
    assert refused and still, 'two live controllers, and the plant moved'
    reliability('controller killed (SIGKILL) and started again; then a second live one', 1,
                f'the plant followed the new one {followed_after:.2f} s after its first '
                'command; with two live ones it stood still', 'nothing')


class LossyRelay(Node):
    """
    Forward ``hand_rates`` and ``joint_states`` to ``*_lossy``, dropping a share.

    :param share: fraction of messages dropped (seeded, reproducible)
    :param kwargs: passed to Node
    """

    def __init__(self, share, **kwargs):
        super().__init__('lossy_relay', **kwargs)
        self.random = random.Random(5)
        self.share = share
        self.counts = {'forwarded': 0, 'dropped': 0}
        for topic, msg_type in (('hand_rates', Twist), ('joint_states', JointState)):
            publisher = self.create_publisher(msg_type, f'{topic}_lossy', 10)
            self.create_subscription(msg_type, topic,
                                     lambda msg, p=publisher: self._forward(p, msg), 10)

    def _forward(self, publisher, msg):
        if self.random.random() < self.share:
            self.counts['dropped'] += 1
            return
        self.counts['forwarded'] += 1
        publisher.publish(msg)


def test_twenty_percent_message_loss(loop, reliability):
    lossy = ['--ros-args', '-r', 'hand_rates:=hand_rates_lossy',
             '-r', 'joint_states:=joint_states_lossy']
    plant = loop.add(PlantNode(context=loop.context))
    loop.add(ControllerNode(context=loop.context, cli_args=lossy,
                            parameter_overrides=[Parameter('policy', value='redundant')]))
    command = loop.add(CommandNode(context=loop.context))
    relay = loop.add(LossyRelay(0.2, context=loop.context))
    recorder = loop.add(RecorderNode(context=loop.context))
    assert loop.spin_until(lambda: command.running, 10)
    started = plant.steps
    assert loop.spin_until(lambda: not command.running, 60), 'the path did not finish'
    # the path's length in plant steps of 1/30 s: a loaded machine takes longer in wall time,
    # not in steps
    duration = (plant.steps - started) * paper.PERIOD
    error = float(np.linalg.norm(plant.model.tip() - END))
    checked, peak = all_finite(recorder)
    dropped = relay.counts['dropped'] / (relay.counts['dropped'] + relay.counts['forwarded'])
    assert 0.15 < dropped < 0.25
    assert error < 0.02
    assert duration < 6.0 + 1.0
    assert peak <= LIMIT + 1e-9
    reliability('20 % of hand_rates and joint_states dropped (seeded relay), redundant',
                relay.counts['dropped'] + relay.counts['forwarded'],
                f'{100 * dropped:.0f} % dropped; path finished in {duration:.2f} s '
                f'(nominal 6 s), final tip error {error:.4f}',
                f'nothing: {checked} messages finite, joint rates <= 60 deg/s')


def test_command_flood_does_not_raise_the_output_rate(loop, reliability):
    loop.add(PlantNode(context=loop.context))
    loop.add(ControllerNode(context=loop.context))
    flooder = loop.add(Node('flooder', context=loop.context))
    publisher = flooder.create_publisher(Twist, 'hand_rates', 10)
    twist = hand_rates_to_msg((0.0, 0.01, 0.0))
    sent = [0]

    def flood():
        for _ in range(20):
            publisher.publish(twist)
            sent[0] += 1
    flooder.create_timer(0.01, flood)
    commands, states = [], []
    flooder.create_subscription(JointState, 'joint_rate_cmd', commands.append, 10)
    flooder.create_subscription(JointState, 'joint_states', states.append, 10)
    loop.spin_for(1.0)
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    commands.clear()
    states.clear()
    sent[0] = 0
    seconds = 4.0
    loop.spin_for(seconds)
    rss_after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    flood_rate, output_rate = sent[0] / seconds, len(commands) / seconds
    state_rate = len(states) / seconds
    assert flood_rate > 1000
    assert 27 <= output_rate <= 33
    assert 27 <= state_rate <= 33
    assert rss_after - rss_before < 10 * 1024
    reliability('hand_rates flood into the controller, same executor', int(sent[0]),
                f'{flood_rate:.0f} Twists/s in; rate commands stayed at {output_rate:.1f}/s, '
                f'plant at {state_rate:.1f} steps/s; peak RSS +{(rss_after - rss_before)} KiB',
                'nothing: the 1-deep queues keep the newest and drop the rest')


def test_lost_joint_states_command_zero_once_said(loop, reliability):
    loop.add(ControllerNode(context=loop.context, parameter_overrides=[
        Parameter('state_timeout', value=0.3), Parameter('command_timeout', value=5.0)]))
    driver = loop.add(Node('driver', context=loop.context))
    states = driver.create_publisher(JointState, 'joint_states', 10)
    twists = driver.create_publisher(Twist, 'hand_rates', 10)
    commands, logs = [], []
    driver.create_subscription(JointState, 'joint_rate_cmd', commands.append, 10)
    driver.create_subscription(Log, '/rosout', logs.append, 100)
    loop.spin_for(0.3)
    twists.publish(hand_rates_to_msg((0.0, 0.5, 0.0)))
    for k in range(10):
        msg = JointState(name=list(JOINT_NAMES), position=[1.5, 0.2, 0.0, 0.0])
        msg.header.stamp = driver.get_clock().now().to_msg()
        states.publish(msg)
        loop.spin_for(1 / 30)
    assert loop.spin_until(lambda: commands and commands[-1].velocity[1] == 0.5, 5.0)
    count = len(commands)
    loop.spin_for(1.5)
    zeros = commands[count:]
    assert len(zeros) >= 10
    assert all(list(c.velocity) == [0.0] * 4 for c in zeros[1:])
    warnings = [log.msg for log in logs
                if log.name == 'controller' and 'no joint_states' in log.msg]
    assert len(warnings) == 1
    msg = JointState(name=list(JOINT_NAMES), position=[1.5, 0.2, 0.0, 0.0])
    msg.header.stamp = driver.get_clock().now().to_msg()
    states.publish(msg)
    assert loop.spin_until(lambda: commands[-1].velocity[1] == 0.5 and any(
        'joint_states received again' in log.msg for log in logs), 5.0)
    reliability('joint_states stop for 1.5 s (state_timeout 0.3 s), then return', 1,
                f'{len(zeros)} zero rate commands, one warning; control resumed on the '
                'next state', 'nothing: no extrapolation from the last state')


@pytest.mark.parametrize('content, words', [
    ('controller:\n  ros__parameters:\n    policy: fast\n', "'policy' refused"),
    ('controller:\n  ros__parameters:\n    max_joint_rate: "60"\n', 'wrong type'),
    ('controller:\n  ros__parameters:\n    control_rate: -30.0\n', 'out of range'),
    ('controller:\n  ros__parameters:\n    max_joint_rate: .inf\n', 'out of range'),
])
def test_bad_params_file_stops_the_node_with_the_reason(tmp_path, reliability, content, words):
    params = tmp_path / 'bad.yaml'
    params.write_text(content)
    process = node_process('controller', '--params-file', str(params))
    process.wait(timeout=30)
    status, stderr = stop_process_group(process)
    assert status == 2
    assert words in stderr
    assert 'Traceback' not in stderr
    reliability(f'params file: `{content.splitlines()[-1].strip()}`', 1,
                'controller refused to start, exit status 2, reason on the log',
                'nothing: no command was published')


def controller_statuses(driver):
    """
    Record the controller's statuses on /diagnostics.

    :param driver: the node that listens
    :returns: the list the statuses are appended to
    """
    statuses = []
    driver.create_subscription(DiagnosticArray, '/diagnostics', lambda msg: statuses.extend(
        status for status in msg.status if status.name.endswith('controller: wrist singularity')),
        10)
    return statuses


def test_wrong_message_type_on_a_topic_is_ignored_and_named(loop, reliability):
    loop.add(ControllerNode(context=loop.context))
    driver = loop.add(Node('driver', context=loop.context))
    good = driver.create_publisher(JointState, 'joint_states', 10)
    commands = []
    driver.create_subscription(JointState, 'joint_rate_cmd', commands.append, 10)
    statuses = controller_statuses(driver)
    other = Context()
    rclpy.init(context=other)
    try:
        intruder = Node('intruder', context=other)
        wrong = intruder.create_publisher(Twist, 'joint_states', 10)
        loop.spin_for(0.5)
        for _ in range(50):
            wrong.publish(hand_rates_to_msg((1.0, 2.0, 3.0)))
        loop.spin_for(0.5)
        assert commands == []
        good.publish(joint_state_msg(driver.get_clock().now().to_msg(), [1.5, 0.2, 0.0, 0.0]))
        assert loop.spin_until(lambda: commands, 2.0)
        # before: nothing said why the intruder's messages did nothing
        named = ('/joint_states: /intruder sends geometry_msgs/msg/Twist, where this node takes '
                 'sensor_msgs/msg/JointState')
        assert loop.spin_until(lambda: any(named in status.message for status in statuses), 3.0)
        assert statuses[-1].level >= DiagnosticStatus.WARN
        intruder.destroy_node()
    finally:
        rclpy.try_shutdown(context=other)
    count = len(statuses)
    assert loop.spin_until(lambda: len(statuses) > count + 1 and named not in statuses[-1].message,
                           5.0)
    reliability('geometry_msgs/Twist published on joint_states from another participant', 50,
                'the middleware did not deliver them (type mismatch); the controller '
                'answered the next good JointState, and named the publisher and its type on '
                '/diagnostics (WARN) until it left', 'nothing')


def test_a_stamped_twist_where_the_controller_takes_a_twist_is_named_with_the_parameter(loop):
    loop.add(ControllerNode(context=loop.context))
    driver = loop.add(Node('driver', context=loop.context))
    statuses = controller_statuses(driver)
    other = Context()
    rclpy.init(context=other)
    try:
        teleop = Node('teleop', context=other)
        teleop.create_publisher(TwistStamped, 'hand_rates', 10)
        # a teleop sending TwistStamped, as MoveIt Servo takes it, to a controller at its default
        named = ('/hand_rates: /teleop sends geometry_msgs/msg/TwistStamped, where this node '
                 'takes geometry_msgs/msg/Twist (hand_rates_type chooses it, at start)')
        assert loop.spin_until(lambda: any(named in status.message for status in statuses), 3.0)
        teleop.destroy_node()
    finally:
        rclpy.try_shutdown(context=other)
