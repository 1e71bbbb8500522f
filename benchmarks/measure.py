"""
The loop's measurements, each one a function, on this package or on another tree of it.

They use only the nodes' classes, their parameters and the in-process loop,
which every version of the package has, so :mod:`benchmarks.side_by_side`
can run the same measurement on an older checkout and on this one in one run.

* :func:`latency`: joint state in, rate command out, ping-pong, against a
  bare rclpy relay in the same executor;
* :func:`loop_rate_one_process`: the three nodes in one process at a loop
  rate on the wall clock, and the missed commands;
* :func:`cycle_costs`: the same loop's thread time per step, split by node;
* :func:`fleet_one_process` and :func:`fleet_processes`: N namespaced wrists
  at 30 Hz in one process, or one ``wrist_loop`` process each.

A missed command is a plant step whose command was not computed from the
state the plant published just before (the plant counts them).  Times are
wall-clock; nothing here is a test.
"""

import os
import subprocess
import sys
import time

from benchmarks.common import (cpu_seconds, diagnostics_listener, plant_counters, resident_mib,
                               spin_for, stolen_seconds)
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.conversions import hand_rates_to_msg
from wrist_singularity.nodes.executors import make_executor
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.tools.in_process import InProcessLoop

PING_GAP = 1.05e-3
"""Seconds from one ping of the latency benchmark to the next; the targets take them in turn."""

CONTROL_RATE = 600.0
"""The controller's control rate in the latency benchmark (Hz): its states come every two
pings, 450 to 476 a second, so it steps on each."""

PING_HAND_RATES = (0.0, 0.5, 0.0)
"""The hand rates (rad/s) the latency benchmark commands."""

PING_COMMAND_TIMEOUT = 5.0
"""The controller's ``command_timeout`` (s) in the latency benchmark."""

WARM_UP = 3.0
"""Wall seconds every wrist of a fleet runs before the measurement starts."""

PACKAGE_WRIST = (PlantNode, ControllerNode, CommandNode)
"""The three node classes of one of the package's wrists, the plant first."""


class Relay(Node):
    """The floor: copy each joint state from ``relay_in`` to ``relay_out``, as rclpy's messages."""

    def __init__(self, **kwargs):
        super().__init__('relay', **kwargs)
        self._publisher = self.create_publisher(JointState, 'relay_out', 10)
        self.create_subscription(JointState, 'relay_in', self._publisher.publish, 10)


def latency(executor_name, samples):
    """
    Measure joint state in to rate command out for the controller and for a bare relay.

    The two sit in one executor with the probe; the probe pings them in
    turn, so both answer after the same idle wait.

    :param executor_name: executor name
    :param samples: round trips measured for each (after 100 for warm-up)
    :returns: ``{'controller': (p50, p99), 'relay': (p50, p99)}`` in us
    """
    context = Context()
    rclpy.init(context=context, args=[])
    executor = make_executor(executor_name, context)
    controller = ControllerNode(context=context, parameter_overrides=[
        Parameter('control_rate', value=CONTROL_RATE),
        Parameter('command_timeout', value=PING_COMMAND_TIMEOUT)])
    relay = Relay(context=context)
    probe = Node('probe', context=context)
    replies = []
    for topic in ('joint_rate_cmd', 'relay_out'):
        probe.create_subscription(JointState, topic,
                                  lambda msg: replies.append(time.perf_counter()), 10)
    targets = {'controller': probe.create_publisher(JointState, 'joint_states', 10),
               'relay': probe.create_publisher(JointState, 'relay_in', 10)}
    names = list(targets)
    twists = probe.create_publisher(type(hand_rates_to_msg((0, 0, 0))), 'hand_rates', 10)
    nodes = (controller, relay, probe)
    for node in nodes:
        executor.add_node(node)
    times = {name: [] for name in targets}
    try:
        spin_for(executor, 0.5)
        last_ping = 0.0
        for k in range(len(names) * (samples + 100)):
            name = names[k % len(names)]
            while time.perf_counter() - last_ping < PING_GAP:
                executor.spin_once(timeout_sec=0.0002)
            last_ping = time.perf_counter()
            msg = JointState(name=list(JOINT_NAMES), position=[1.5, 0.3, 0.2, 0.0])
            msg.header.stamp = probe.get_clock().now().to_msg()
            if k % 200 == 0:
                twists.publish(hand_rates_to_msg(PING_HAND_RATES))
            count = len(replies)
            sent = time.perf_counter()
            targets[name].publish(msg)
            deadline = sent + 1.0
            while len(replies) == count and time.perf_counter() < deadline:
                executor.spin_once(timeout_sec=0.001)
            if len(replies) > count and k >= 100 * len(names):
                times[name].append((replies[-1] - sent) * 1e6)
        return {name: (float(np.percentile(values, 50)), float(np.percentile(values, 99)))
                for name, values in times.items()}
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def rate_overrides(rate, command_rate=None):
    """
    Return parameter overrides that run the three nodes at one loop rate.

    :param rate: plant and controller rate (Hz)
    :param command_rate: the command node's rate (Hz), default the same
    :returns: dict of node name to Parameter list
    """
    return {'plant': [Parameter('integration_rate', value=float(rate))],
            'controller': [Parameter('control_rate', value=float(rate)),
                           Parameter('policy', value='redundant')],
            'command': [Parameter('publish_rate', value=float(command_rate or rate))]}


def arm_overrides(rate, robot='ur5e', policy='scaled'):
    """
    Return parameter overrides that run the three nodes on a shipped arm at a loop rate.

    The arm starts at its reference pose of ``compare``, clear of its singularities; the
    command node jogs the tip 0.1 m at 0.01 m/s, long enough for any measurement.

    :param rate: plant, controller and command rate (Hz)
    :param robot: a shipped robot's name
    :param policy: the controller's policy
    :returns: dict of node name to Parameter list
    """
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import REFERENCES
    description = Parameter('robot_description', value=robot_description(robot))
    return {'plant': [description, Parameter('integration_rate', value=float(rate)),
                      Parameter('initial_positions', value=list(REFERENCES[robot]))],
            'controller': [description, Parameter('control_rate', value=float(rate)),
                           Parameter('policy', value=policy)],
            'command': [Parameter('publish_rate', value=float(rate)),
                        Parameter('arm_motion', value='line'),
                        Parameter('line_offset', value=[0.0, 0.0, -0.1]),
                        Parameter('line_speed', value=0.01)]}


ARM_LOOPS = (('UR5e-class arm, scaled', 'ur5e', 'scaled'),
             ('iiwa-class arm, nullspace', 'iiwa14', 'nullspace'))
"""The arm loops measured: the 6-joint arm's default policy, the 7-joint arm's redundant one."""


def loop_rate_one_process(executor_name, rate, seconds, command_rate=None, overrides=None):
    """
    Run the three nodes in this process at a loop rate and count misses.

    :param executor_name: executor name
    :param rate: Hz
    :param seconds: measured wall seconds (after 0.5 s warm-up)
    :param command_rate: the command node's rate (Hz), default the loop rate
    :param overrides: the nodes' parameters instead of :func:`rate_overrides`' (an arm's)
    :returns: ``(achieved steps per second, missed commands, steps, CPU per step (s) of
        this thread)``
    """
    window = one_process_window(executor_name, overrides or rate_overrides(rate, command_rate),
                                seconds)
    return (window['steps'] / window['elapsed'], window['missed'], window['steps'],
            window['thread'] / window['steps'])


def one_process_window(executor_name, overrides, seconds, watch=None):
    """
    Run the three nodes in this process and measure a window of wall time after a warm-up.

    :param executor_name: executor name
    :param overrides: the nodes' parameters
    :param seconds: the window's wall seconds (after 0.5 s warm-up)
    :param watch: callable of the loop, returning a callable that reads what it watches;
        read at the window's start and end
    :returns: dict: ``steps`` (at least 1), ``missed``, ``elapsed`` (s), ``thread`` (this
        thread's CPU seconds), and ``watched``, the two readings (or None)
    """
    context = Context()
    rclpy.init(context=context, args=[])
    loop = InProcessLoop(context, overrides, executor=executor_name, record=False)
    try:
        read = watch(loop) if watch is not None else (lambda: None)
        loop.spin_until(lambda: loop.command.running, 5.0)
        spin_for(loop.executor, 0.5)
        first = read()
        steps, missed, start = loop.plant.steps, loop.plant.missed_commands, time.monotonic()
        thread = time.thread_time()
        spin_for(loop.executor, seconds)
        elapsed = time.monotonic() - start
        thread = time.thread_time() - thread
        return {'steps': max(1, loop.plant.steps - steps), 'elapsed': elapsed,
                'missed': loop.plant.missed_commands - missed, 'thread': thread,
                'watched': (first, read())}
    finally:
        loop.close()
        rclpy.try_shutdown(context=context)


class CallbackClock:
    """
    The thread time spent in the callbacks and publications of some nodes, by node.

    It wraps the nodes' subscription and timer callbacks and their publishers' ``publish``
    in place; a wrapped call costs about a microsecond more.
    """

    def __init__(self, nodes):
        self.callbacks = {node.get_name(): 0.0 for node in nodes}
        self.publishing = 0.0
        self.publications = 0
        for node in nodes:
            for entity in (*node.subscriptions, *node.timers):
                entity.callback = self._timed_callback(node.get_name(), entity.callback)
            for publisher in node.publishers:
                publisher.publish = self._timed_publish(publisher.publish)

    def _timed_callback(self, name, callback):
        def timed(*message):
            start = time.thread_time()
            try:
                return callback(*message)
            finally:
                self.callbacks[name] += time.thread_time() - start
        return timed

    def _timed_publish(self, publish):
        def timed(message):
            start = time.thread_time()
            try:
                return publish(message)
            finally:
                self.publishing += time.thread_time() - start
                self.publications += 1
        return timed

    def snapshot(self):
        """
        Return what has been counted so far.

        :returns: ``(callback seconds by node, seconds publishing, publications)``
        """
        return dict(self.callbacks), self.publishing, self.publications


def cycle_costs(rate, seconds, overrides=None):
    """
    Run the three nodes in this process at a loop rate and say where the thread's time goes.

    The plant, the controller and the command node share one thread.  Its CPU time per plant
    step is split into each node's callbacks (their publications among them) and the rest:
    the executor's own work (taking each message and making its Python object, timers,
    dispatch).

    :param rate: Hz
    :param seconds: measured wall seconds (after 0.5 s warm-up)
    :param overrides: the nodes' parameters instead of :func:`rate_overrides`' (an arm's)
    :returns: dict of figures per plant step (us): ``thread``, ``plant``, ``controller``,
        ``command``, ``publishing``, ``executor``; and ``publications`` (per step),
        ``achieved`` (steps/s), ``missed``
    """
    window = one_process_window(
        'events', overrides or rate_overrides(rate), seconds,
        lambda loop: CallbackClock([loop.plant, loop.controller, loop.command]).snapshot)
    taken = window['steps']
    (callbacks, publishing, publications), (callbacks_at_end, publishing_at_end,
                                            publications_at_end) = window['watched']
    per_step = {name: 1e6 * (callbacks_at_end[name] - callbacks[name]) / taken
                for name in callbacks}
    thread = 1e6 * window['thread'] / taken
    return {'thread': thread, **per_step,
            'publishing': 1e6 * (publishing_at_end - publishing) / taken,
            'executor': thread - sum(per_step.values()),
            'publications': (publications_at_end - publications) / taken,
            'achieved': taken / window['elapsed'], 'missed': window['missed']}


def fleet_one_process(wrists, seconds, executor_name='events', wrist=PACKAGE_WRIST):
    """
    Run ``wrists`` namespaced wrists in this process under one executor, at 30 Hz.

    :param wrists: how many wrists
    :param seconds: measured wall seconds
    :param executor_name: executor name
    :param wrist: the node classes of a wrist, the plant first
    :returns: dict of the figures: steps, due, missed, cpu (cores), stolen (cores),
        memory (MiB), per_extra_wrist (MiB)
    """
    context = Context()
    rclpy.init(context=context, args=[])
    executor = make_executor(executor_name, context)
    nodes, plants, memory = [], [], []
    try:
        for index in range(wrists):
            built = [node_class(context=context, namespace=f'/w{index}')
                     for node_class in wrist]
            for node in built:
                executor.add_node(node)
            nodes += built
            plants.append(built[0])
            memory.append(resident_mib(os.getpid()))
        spin_for(executor, WARM_UP)
        steps = sum(plant.steps for plant in plants)
        missed = sum(plant.missed_commands for plant in plants)
        cpu, stolen, start = time.process_time(), stolen_seconds(), time.monotonic()
        spin_for(executor, seconds)
        elapsed = time.monotonic() - start
        return {
            'steps': sum(plant.steps for plant in plants) - steps,
            'due': wrists * elapsed / paper.PERIOD,
            'missed': sum(plant.missed_commands for plant in plants) - missed,
            'cpu': (time.process_time() - cpu) / elapsed,
            'stolen': (stolen_seconds() - stolen) / elapsed,
            'memory': resident_mib(os.getpid()),
            'per_extra_wrist': (memory[-1] - memory[0]) / (wrists - 1) if wrists > 1 else None,
        }
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def last_counters(statuses):
    """
    Return each plant's last ``(steps, missed, time)`` from its diagnostics.

    :param statuses: DiagnosticStatus messages from ``/diagnostics``
    :returns: dict of namespace to ``(steps, missed, time)``, the time on the plant's clock (s)
    """
    return {namespace: (steps, missed, stamp)
            for namespace, stamp, steps, missed in plant_counters(statuses)}


def fleet_processes(wrists, seconds, executor_name='events', tree=None):
    """
    Run one ``wrist_loop`` process per wrist, at 30 Hz, and measure from their diagnostics.

    :param wrists: how many wrists
    :param seconds: measured wall seconds (the plants report once a second)
    :param executor_name: each process's executor
    :param tree: the folder to import the package from in the processes, or None
    :returns: dict of the figures, as :func:`fleet_one_process`'s
    """
    environment = dict(os.environ)
    if tree is not None:
        environment['PYTHONPATH'] = str(tree)
    started = [subprocess.Popen(
        [sys.executable, '-m', 'wrist_singularity.nodes.wrist_loop', '--executor',
         executor_name, '--ros-args', '-r', f'__ns:=/w{index}'],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        env=environment, cwd=None if tree is None else str(tree))
        for index in range(wrists)]
    context = Context()
    rclpy.init(context=context, args=[])
    listener, statuses = diagnostics_listener(context, 'fleet_listener', depth=100)
    executor = make_executor('events', context)
    executor.add_node(listener)
    try:
        deadline = time.monotonic() + 60.0 + wrists
        while len(last_counters(statuses)) < wrists and time.monotonic() < deadline:
            spin_for(executor, 0.5)
        spin_for(executor, WARM_UP)
        before = last_counters(statuses)
        cpu = sum(cpu_seconds(process.pid) for process in started)
        stolen, start = stolen_seconds(), time.monotonic()
        spin_for(executor, seconds)
        elapsed = time.monotonic() - start
        used = sum(cpu_seconds(process.pid) for process in started) - cpu
        after = last_counters(statuses)
        reporting = [ns for ns in after if ns in before]
        return {
            'steps': sum(after[ns][0] - before[ns][0] for ns in reporting),
            # each plant's steps lie between two of its reports, a second apart or more
            'due': sum(after[ns][2] - before[ns][2] for ns in reporting) / paper.PERIOD,
            'missed': sum(after[ns][1] - before[ns][1] for ns in reporting),
            'cpu': used / elapsed,
            'stolen': (stolen_seconds() - stolen) / elapsed,
            'memory': sum(resident_mib(process.pid) or 0.0 for process in started),
            'per_extra_wrist': None,
            'reporting': len(reporting),
        }
    finally:
        # the listener goes first: Fast DDS 2.14 can deadlock destroying a publisher while many
        # peers leave at once (eProsima/Fast-DDS#6502)
        executor.shutdown()
        listener.destroy_node()
        rclpy.try_shutdown(context=context)
        for process in started:
            process.terminate()
        for process in started:
            try:
                process.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                process.kill()
