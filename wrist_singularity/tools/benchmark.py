"""
Benchmarks of the core and the loop, printed side by side as Markdown.

``python -m wrist_singularity.tools.benchmark [--output FILE] [--quick]``:

1. core policy steps per second (pure Python, no rclpy) against the same
   computation written naively with numpy matrix inversion;
2. controller latency, joint state in to rate command out, p50 / p99, against
   a bare rclpy relay node in the same executor, against one that copies
   the bytes (the floor of this machine) and against the controller with
   nothing but its policy (:class:`PolicyRelay`), and the controller's
   callback alone, warm and after an idle wait;
3. the highest loop rate the three nodes hold with no missed cycle, in one
   process and as three processes, with each executor;
4. the comparison run in simulated time: wall time against simulated time;
5. resident memory per node process.

A missed cycle is a plant step whose command was not computed from the state
the plant published just before (the plant counts them), or a step the
plant's timer did not make.  Times are wall-clock; nothing here is a test.
"""

import argparse
import contextlib
import math
import os
from pathlib import Path
import platform
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from wrist_singularity.core import paper
from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.policies import make_policy, POLICIES, PolicySettings
from wrist_singularity.nodes import wire
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.conversions import hand_rates_to_msg, JointReader, RateCommandWriter
from wrist_singularity.nodes.executors import BATCH, EXECUTORS, make_executor, spin_batches
from wrist_singularity.tools.compare import run_policy
from wrist_singularity.tools.in_process import InProcessLoop
from wrist_singularity.tools.machine_speed import work_time_us
from wrist_singularity.tools.naive import NAIVE, naive_step
from wrist_singularity.tools.processes import stop_process_group

LOOP_RATES = (250, 500, 750, 1000)
"""Loop rates tried (Hz), up to the nodes' highest (``parameters.MAX_LOOP_RATE``): they refuse
a faster one."""


class BenchmarkError(RuntimeError):
    """A measurement compared two things that are not the same; the text says which."""


def core_steps(count):
    """
    Measure policy steps per second, ours and naive, on random inputs.

    :param count: steps per measurement
    :returns: list of dicts
    """
    rng = np.random.default_rng(6)
    joints = [tuple(x) for x in rng.uniform(-1.3, 1.3, (count, 4))]
    hand_rates = [tuple(x) for x in rng.uniform(-1.0, 1.0, (count, 3))]
    settings = PolicySettings()
    rows = []
    # the check inputs keep the rates within the limits, where the guard on time stays off
    check = list(zip([tuple(x) for x in rng.uniform(-1.0, 1.0, (20, 4))],
                     [tuple(x) for x in rng.uniform(-0.2, 0.2, (20, 3))]))
    for name in POLICIES:
        policy = make_policy(name, settings)
        ours = best_rate(lambda: [policy.step(q, w, paper.PERIOD)
                                  for q, w in zip(joints, hand_rates)], count)
        if name not in NAIVE:
            rows.append({'policy': name, 'ours': ours, 'naive': None})
            continue
        memory = {}
        naive = best_rate(lambda: [naive_step(name, q, w, settings, memory)
                                   for q, w in zip(joints, hand_rates)], count)
        policy.reset()
        memory.clear()
        for q, w in check:
            ours_rates = policy.step(q, w, paper.PERIOD).joint_rates
            naive_rates = naive_step(name, q, w, settings, memory)
            if not np.allclose(ours_rates, naive_rates, rtol=1e-6, atol=1e-9):
                raise BenchmarkError(f'{name}: the core gave {ours_rates.tolist()} and the naive '
                                     f'version {naive_rates.tolist()} for joints {q}, hand '
                                     f'rates {w}: they do not compute the same thing')
        rows.append({'policy': name, 'ours': ours, 'naive': naive})
    return rows


def best_rate(work, count, repeats=3):
    """
    Return the best of several timings of ``work`` as items per second.

    :param work: callable doing ``count`` items
    :param count: items per call
    :param repeats: timings taken
    :returns: items per second
    """
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        best = min(best, time.perf_counter() - start)
    return count / best


PING_GAP = 1.05e-3
"""Seconds from one ping of the latency benchmark to the next; the targets take them in turn."""

CONTROL_RATE = 350.0
"""
The controller's control rate in the latency benchmarks (Hz).

Its states come every ``len(FLOORS) + 1`` pings or a little later, 200 to
238 a second: above that, so that it steps on each, and within the factor
of its watch on the input rate, which stays quiet as on a robot whose driver
runs at the control rate.
"""


class Relay(Node):
    """
    The floor: copy each joint state from ``<name>_in`` to ``<name>_out``.

    :param raw: copy the serialized bytes, with no message built in Python
        (``raw_relay``), instead of rclpy's messages (``relay``)
    :param kwargs: passed to ``rclpy.node.Node``
    """

    def __init__(self, raw=False, **kwargs):
        name = 'raw_relay' if raw else 'relay'
        super().__init__(name, **kwargs)
        self._publisher = self.create_publisher(JointState, f'{name}_out', 10)
        self.create_subscription(JointState, f'{name}_in', self._publisher.publish, 10, raw=raw)


RELAYS = ('relay', 'raw_relay')
"""The latency benchmark's floors: rclpy's messages, and bytes as the nodes' hot inputs."""

PING_HAND_RATES = (0.0, 0.5, 0.0)
"""The hand rates (rad/s) the latency benchmark commands."""

PING_COMMAND_TIMEOUT = 5.0
"""The controller's ``command_timeout`` (s) in the latency benchmarks."""


class PolicyRelay(Node):
    """
    The controller with nothing but its policy: state bytes in, the policy's rates out.

    Each joint state on ``policy_relay_in`` is read by the controller's
    reader, stepped on by a policy with fixed hand rates and a fixed step,
    and answered on ``policy_relay_out`` by the controller's writer.  None of
    the controller's checks runs (stamps, freshness, pacing, writers, the
    hand command's age, the monitor): its hop less this one's is what they cost.

    :param policy: the policy to step, a :class:`~wrist_singularity.core.policies.Policy`
    :param kwargs: passed to ``rclpy.node.Node``
    """

    def __init__(self, policy, **kwargs):
        super().__init__('policy_relay', **kwargs)
        self._policy = policy
        self._reader = JointReader()
        self._writer = RateCommandWriter(JointMap())
        self._publish = wire.publish_bytes(self.create_publisher(JointState, 'policy_relay_out',
                                                                 10))
        wire.subscribe(self, JointState, 'policy_relay_in', self._on_state, self._refuse,
                       reader=self._reader.read_bytes)

    def _refuse(self, error):
        raise BenchmarkError(f'the policy relay was sent a state it cannot read: {error}')

    def _on_state(self, state):
        sec, nanosec, joints = state
        step = self._policy.step(joints, PING_HAND_RATES, 1.0 / CONTROL_RATE)
        self._publish(self._writer.joint_state(sec, nanosec, step.joint_rates))


FLOORS = (*RELAYS, 'policy_relay')
"""Every node the controller is pinged beside."""

PING_ORDER = ('controller', 'relay', 'policy_relay', 'raw_relay')
"""
The order the ping-pong takes its targets in, round after round.

Each target's caches hold what the one pinged before it ran.  The
controller and the policy relay each follow a bare relay, which runs none
of the package's Python, as a controller on a robot follows other work.
When the controller followed the policy relay, which runs its reader,
policy and writer, its hop was 0.04 to 0.13 of the relay's shorter (five
pairs of runs on the 2026-12-21 host).
"""


def latency(executor_name, samples):
    """
    Measure joint state in to message out for the controller, two bare relays and the policy.

    The nodes sit in one executor with the probe; the probe pings them in
    turn (ping-pong, in :data:`PING_ORDER`), so all see the same conditions.

    :param executor_name: executor name
    :param samples: round trips measured for each (after 100 for warm-up)
    :returns: dict ``{'controller': (p50, p99), 'relay': ..., 'raw_relay': ...,
        'policy_relay': ...}`` in us
    """
    context = Context()
    rclpy.init(context=context)
    executor = make_executor(executor_name, context)
    controller = ControllerNode(context=context, parameter_overrides=[
        Parameter('control_rate', value=CONTROL_RATE),
        Parameter('command_timeout', value=PING_COMMAND_TIMEOUT)])
    floors = [Relay(raw=name == 'raw_relay', context=context) for name in RELAYS]
    floors.append(PolicyRelay(make_policy(controller.policy.name, controller.policy.settings),
                              context=context))
    probe = Node('probe', context=context)
    replies = []
    for topic in ('joint_rate_cmd', *(f'{name}_out' for name in FLOORS)):
        probe.create_subscription(JointState, topic,
                                  lambda msg: replies.append(time.perf_counter()), 10)
    targets = {name: probe.create_publisher(
        JointState, 'joint_states' if name == 'controller' else f'{name}_in', 10)
        for name in PING_ORDER}
    names = list(PING_ORDER)
    twists = probe.create_publisher(type(hand_rates_to_msg((0, 0, 0))), 'hand_rates', 10)
    nodes = (controller, *floors, probe)
    for node in nodes:
        executor.add_node(node)
    times = {name: [] for name in targets}
    try:
        spin_for(executor, 0.5)
        twists.publish(hand_rates_to_msg(PING_HAND_RATES))
        spin_for(executor, 0.1)
        last_ping = 0.0
        for k in range(len(names) * (samples + 100)):
            name = names[k % len(names)]
            # both targets wait as long between their pings, because a callback that follows
            # an idle wait on this VM runs about 2.5 times slower than one that follows work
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


def hop_cells(hop):
    """Return a hop's ``p50 / p99`` table cell (us)."""
    return f'{hop[0]:.0f} / {hop[1]:.0f}'


def ratio_cells(hop, floor):
    """Return the ``p50 / p99`` table cell of a hop's ratio to a floor's."""
    return f'{hop[0] / floor[0]:.2f} / {hop[1] / floor[1]:.2f}'


def callback_cost(samples):
    """
    Time the controller's joint-state callback alone, a bare publish of a state, and a log line.

    Each is called directly, with no executor, as far apart as the
    controller's states in the ping-pong, so that each state is a control
    step on a fresh hand command: once busy-waiting the gap out (warm), once
    sleeping it (after an idle wait, as in the ping-pong and in a loop).  On
    this VM code that follows an idle wait runs markedly slower.  The log
    lines, by rclpy's logger and by the nodes' own
    (:class:`~wrist_singularity.nodes.entry.CheapLogger`), go to the console
    with standard error closed for the time.

    :param samples: calls timed for each (a tenth of them for the log lines)
    :returns: dict ``{name: (warm p50, after idle p50)}`` in us
    """
    context = Context()
    rclpy.init(context=context)
    controller = ControllerNode(context=context, parameter_overrides=[
        Parameter('control_rate', value=CONTROL_RATE),
        Parameter('command_timeout', value=PING_COMMAND_TIMEOUT)])
    publisher = controller.create_publisher(JointState, 'bare_state', 10)
    clock = controller.get_clock()
    # as far apart as the controller's states in the ping-pong: each one is a step
    period = len(PING_ORDER) * PING_GAP
    text = 'singularity status: approaching (cos(theta) = 0.242)'
    command = hand_rates_to_msg(PING_HAND_RATES)
    try:
        controller._on_hand_rates(command)

        def timed(call, idle, count=samples, serialized=False):
            times = []
            for _ in range(count):
                msg = JointState(name=list(JOINT_NAMES), position=[1.5, 0.3, 0.2, 0.0])
                msg.header.stamp = clock.now().to_msg()
                if serialized:
                    msg = serialize_message(msg)
                start = time.perf_counter()
                call(msg)
                times.append(time.perf_counter() - start)
                # the command again, untimed and before the wait: every step follows it, where
                # one sent once went stale within the run and the steps stood still
                controller._on_hand_rates(command)
                if idle:
                    time.sleep(period)
                else:
                    while time.perf_counter() - start < period:
                        pass
            return float(np.percentile(times, 50)) * 1e6

        # the callback is the node's own; no executor is involved
        # the subscription's own callback: the state's bytes read, then the controller's step
        state_callback = controller._inputs[0].callback
        costs = {'controller callback': tuple(timed(state_callback, idle, serialized=True)
                                              for idle in (False, True)),
                 'bare publish of the state': (timed(publisher.publish, False),
                                               timed(publisher.publish, True))}
        with closed_stderr():
            for name, logger in (("a log line, rclpy's logger", get_logger('bench')),
                                 ("a log line, the nodes' logger", controller.get_logger())):
                costs[name] = tuple(timed(lambda msg: logger.warning(text), idle,
                                          max(1, samples // 10)) for idle in (False, True))
        return costs
    finally:
        controller.destroy_node()
        rclpy.try_shutdown(context=context)


@contextlib.contextmanager
def closed_stderr():
    """Send file descriptor 2 to the null device for the ``with`` block."""
    sys.stderr.flush()
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 2)
    os.close(null)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def spin_for(executor, seconds):
    """
    Spin an executor for a number of wall seconds, in batches as the executables do.

    A busy EventsExecutor may run past the end by its batch: measure elapsed time.

    :param executor: the executor
    :param seconds: how long
    """
    end = time.monotonic() + seconds
    spin_batches(executor, lambda: time.monotonic() < end, batch=min(BATCH, seconds))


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


def loop_rate_one_process(executor_name, rate, seconds, command_rate=None):
    """
    Run the three nodes in this process at a loop rate and count misses.

    :param executor_name: executor name
    :param rate: Hz
    :param seconds: measured wall seconds (after 0.5 s warm-up)
    :param command_rate: the command node's rate (Hz), default the loop rate
    :returns: ``(achieved steps per second, missed commands, CPU per step (s) of this
        thread, CPU per step (s) of the process)``
    """
    context = Context()
    rclpy.init(context=context)
    loop = InProcessLoop(context, rate_overrides(rate, command_rate), executor=executor_name,
                         record=False)
    try:
        loop.spin_until(lambda: loop.command.running, 5.0)
        spin_for(loop.executor, 0.5)
        steps, missed, start = loop.plant.steps, loop.plant.missed_commands, time.monotonic()
        thread, process = time.thread_time(), time.process_time()
        spin_for(loop.executor, seconds)
        elapsed = time.monotonic() - start
        thread, process = time.thread_time() - thread, time.process_time() - process
        taken = max(1, loop.plant.steps - steps)
        return (taken / elapsed, loop.plant.missed_commands - missed, thread / taken,
                process / taken)
    finally:
        loop.close()
        rclpy.try_shutdown(context=context)


def start_process(module, executor_name, *ros_args):
    """
    Start one of the package's executables as a process of its own.

    :param module: module name, e.g. ``plant_node``
    :param executor_name: executor name
    :param ros_args: arguments after ``--ros-args``
    :returns: the Popen
    """
    command = [sys.executable, '-m', f'wrist_singularity.nodes.{module}', '--executor',
               executor_name]
    if ros_args:
        command += ['--ros-args', *ros_args]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def resident_mib(pid):
    """
    Return a process's resident memory.

    :param pid: process id
    :returns: MiB, or None when it cannot be read
    """
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def diagnostics_listener(context, name, depth=10):
    """
    Return a node that keeps every ``/diagnostics`` status it receives.

    :param context: the rclpy context
    :param name: the node's name
    :param depth: the subscription's queue depth
    :returns: ``(node, list the statuses are appended to)``
    """
    listener = Node(name, context=context)
    statuses = []
    listener.create_subscription(DiagnosticArray, '/diagnostics',
                                 lambda msg: statuses.extend(msg.status), depth)
    return listener, statuses


def plant_counters(statuses):
    """
    Return each plant report's namespace, time, steps and missed commands, in order.

    :param statuses: list of DiagnosticStatus from ``/diagnostics``
    :returns: list of ``(namespace, time, steps, missed)``, one per plant status; the
        namespace is ``''`` for a plant at the root, the time on the plant's clock
    """
    result = []
    for status in statuses:
        name = status.name.split(':', 1)[0]
        if name.endswith('/plant'):
            values = {pair.key: pair.value for pair in status.values}
            result.append((name[:-len('/plant')], float(values['time']), int(values['steps']),
                           int(values['missed_commands'])))
    return result


def loop_rate_three_processes(executor_name, rate, seconds):
    """
    Run the three executables as processes at a loop rate and count misses.

    :param executor_name: executor name
    :param rate: Hz
    :param seconds: measured wall seconds (at least 2; the plant reports at 1 Hz)
    :returns: ``(achieved steps per second, missed commands, {node: RSS MiB})``
    """
    overrides = rate_overrides(rate)
    processes = {name: start_process(f'{name}_node', executor_name,
                                     *[arg for p in overrides[name]
                                       for arg in ('-p', f'{p.name}:={p.value}')])
                 for name in ('plant', 'controller', 'command')}
    context = Context()
    rclpy.init(context=context)
    listener, statuses = diagnostics_listener(context, 'benchmark_listener')
    executor = make_executor('single', context)
    executor.add_node(listener)
    try:
        spin_for(executor, 3.0)
        first = len(plant_counters(statuses))
        spin_for(executor, seconds + 1.0)
        counters = [counter[1:] for counter in plant_counters(statuses)[first:]]
        memory = {name: resident_mib(p.pid) for name, p in processes.items()}
        if len(counters) < 2:
            return 0.0, None, memory
        (t0, steps0, missed0), (t1, steps1, missed1) = counters[0], counters[-1]
        return (steps1 - steps0) / (t1 - t0), missed1 - missed0, memory
    finally:
        executor.shutdown()
        listener.destroy_node()
        rclpy.try_shutdown(context=context)
        for process in processes.values():
            stop_process_group(process)


def one_process_memory(executor_name):
    """
    Return the resident memory of the single-process layout (``wrist_loop``).

    :param executor_name: executor name
    :returns: MiB
    """
    process = start_process('wrist_loop', executor_name)
    try:
        time.sleep(4.0)
        return resident_mib(process.pid)
    finally:
        stop_process_group(process)


def real_time_factor(executor_name):
    """
    Run the comparison (all policies) in simulated time and time it.

    :param executor_name: executor name
    :returns: ``(simulated seconds, wall seconds)``
    """
    context = Context()
    rclpy.init(context=context)
    loop = InProcessLoop(context, autostart=False, simulated_time=True, executor=executor_name)
    try:
        start = time.monotonic()
        covered = 0.0
        for policy in POLICIES:
            messages = run_policy(loop, policy, 60.0, lambda line: None)
            covered += (messages[-1].time_ns - messages[0].time_ns) * 1e-9
        return covered, time.monotonic() - start
    finally:
        loop.close()
        rclpy.try_shutdown(context=context)


def highest_rate(measure, rates):
    """
    Try rising loop rates until two fail; return the rows and the highest held.

    :param measure: callable(rate) returning ``(achieved, missed, ...)``
    :param rates: rates to try, rising
    :returns: ``(rows, highest rate held or None)``
    """
    rows, held, failures = [], None, 0
    for rate in rates:
        result = measure(rate)
        achieved, missed = result[0], result[1]
        ok = missed == 0 and achieved >= 0.98 * rate
        rows.append((rate, achieved, missed, ok) + tuple(result[2:]))
        if ok:
            held, failures = rate, 0
        else:
            failures += 1
            if failures == 2:
                break
    return rows, held


def held_text(held):
    """
    Return the highest rate held, in words.

    :param held: the rate (Hz), or None when no rate tried was held
    :returns: text
    """
    return 'none of the rates tried' if held is None else f'{held} Hz'


def main(args=None):
    """
    Run the benchmarks and print (and optionally write) the report.

    :param args: command-line arguments (see ``--help``), or None
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--output', type=Path, help='also write the report to this file')
    parser.add_argument('--quick', action='store_true',
                        help='fewer samples and shorter loop runs (about a minute)')
    parser.add_argument('--one-wrist', action='store_true',
                        help='only one wrist in one process at 500 Hz and 1 kHz for 10 s each')
    options = parser.parse_args(args)
    if options.one_wrist:
        table = ['| rate (Hz) | steps/s | missed commands | CPU per step, Python thread / '
                 'process (ms) | fixed work before it (us) |', '|---|---|---|---|---|']
        print('\n'.join(table), flush=True)
        for rate in (500, 1000):
            work_us = work_time_us()
            achieved, missed, thread, process = loop_rate_one_process('events', rate, 10.0)
            table.append(f'| {rate} | {achieved:.0f} | {missed} of {achieved * 10:,.0f} '
                         f'({100 * missed / (achieved * 10):.2f} %) | {thread * 1e3:.2f} / '
                         f'{process * 1e3:.2f} | {work_us:.0f} |')
            print(table[-1], flush=True)
        if options.output:
            options.output.write_text('\n'.join(table) + '\n')
        return 0
    seconds = 2.0 if options.quick else 3.0
    lines = [f'Machine: {platform.machine()}, {os.cpu_count()} cores, Python '
             f'{platform.python_version()}, {platform.system()} {platform.release()}; '
             f'the fixed work of tools/machine_speed.py took {work_time_us():.0f} us', '']

    def emit(line=''):
        print(line, flush=True)
        lines.append(line)

    emit('### 1. Core policy steps (pure Python, no rclpy)')
    emit()
    emit('| policy | ours (steps/s) | naive numpy inv (steps/s) | ratio |')
    emit('|---|---|---|---|')
    for row in core_steps(5000 if options.quick else 20000):
        if row['naive'] is None:
            emit(f"| {row['policy']} | {row['ours']:,.0f} | no naive version | |")
        else:
            emit(f"| {row['policy']} | {row['ours']:,.0f} | {row['naive']:,.0f} | "
                 f"{row['ours'] / row['naive']:.1f}x |")
    emit()
    emit('### 2. Controller latency, joint state in to rate command out (ping-pong)')
    emit()
    emit('| executor | controller p50 / p99 (us) | bare relay p50 / p99 (us) | ratio p50 / p99 | '
         'raw relay p50 / p99 (us) | ratio to it p50 / p99 | policy relay p50 / p99 (us) | '
         'its ratio to the bare relay p50 / p99 |')
    emit('|---|---|---|---|---|---|---|---|')
    samples = 500 if options.quick else 2000
    for executor_name in EXECUTORS:
        measured = latency(executor_name, samples)
        controller, relay, raw, policy = (measured[name] for name in ('controller', *FLOORS))
        emit(f'| {executor_name} | {hop_cells(controller)} | {hop_cells(relay)} | '
             f'{ratio_cells(controller, relay)} | {hop_cells(raw)} | '
             f'{ratio_cells(controller, raw)} | {hop_cells(policy)} | '
             f'{ratio_cells(policy, relay)} |')
    emit()
    emit("Each alone, called directly, as far apart as the controller's states above (p50, us):")
    emit()
    emit('| call | warm | after an idle wait |')
    emit('|---|---|---|')
    for name, (warm, idle) in callback_cost(samples).items():
        emit(f'| {name} | {warm:.0f} | {idle:.0f} |')
    emit()
    emit('### 3. Loop rate held with no missed cycle (three nodes, wall clock)')
    emit()
    emit('| layout | executor | rate tried (Hz) | steps/s achieved | missed commands | held |')
    emit('|---|---|---|---|---|---|')
    memory = {}
    summary = []
    for executor_name in EXECUTORS:
        for layout, command_rate in (('one process', None),
                                     ('one process, command at 100 Hz', 100.0)):
            rows, held = highest_rate(
                lambda rate: loop_rate_one_process(executor_name, rate, seconds, command_rate),
                LOOP_RATES)
            for rate, achieved, missed, ok, *_ in rows:
                emit(f'| {layout} | {executor_name} | {rate} | {achieved:.0f} | {missed} | '
                     f"{'yes' if ok else 'no'} |")
            summary.append(f'{layout}, {executor_name}: {held_text(held)}')
    for executor_name in EXECUTORS:
        rows, held = highest_rate(
            lambda rate: loop_rate_three_processes(executor_name, rate, seconds), LOOP_RATES)
        for rate, achieved, missed, ok, rss in rows:
            emit(f'| three processes | {executor_name} | {rate} | {achieved:.0f} | {missed} | '
                 f"{'yes' if ok else 'no'} |")
            memory[executor_name] = rss
        summary.append(f'three processes, {executor_name}: {held_text(held)}')
    emit()
    emit('Highest rate held: ' + '; '.join(summary) + '.')
    emit()
    emit('### 4. Comparison run (all policies) in simulated time')
    emit()
    emit('| executor | simulated (s) | wall (s) | real-time factor |')
    emit('|---|---|---|---|')
    for executor_name in EXECUTORS:
        covered, wall = real_time_factor(executor_name)
        emit(f'| {executor_name} | {covered:.1f} | {wall:.2f} | {covered / wall:.1f} |')
    emit()
    emit('### 5. Resident memory')
    emit()
    emit('| process | single (MiB) | events (MiB) |')
    emit('|---|---|---|')
    for name in ('plant', 'controller', 'command'):
        values = [memory.get(e, {}).get(name) for e in EXECUTORS]
        emit(f'| {name}_node | ' + ' | '.join('n/a' if v is None else f'{v:.0f}'
                                              for v in values) + ' |')
    emit('| wrist_loop (all three) | ' + ' | '.join(
        f'{one_process_memory(e):.0f}' for e in EXECUTORS) + ' |')
    emit()
    emit(f'Limit used by the policies: {math.degrees(paper.MAX_JOINT_RATE):.0f} deg/s.')
    if options.output:
        options.output.write_text('\n'.join(lines) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
