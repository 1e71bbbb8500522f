r"""
The fleet benchmark: N namespaced wrists at 30 Hz on the wall clock, in two layouts and a floor.

Each wrist is the three nodes (plant, controller, command) under its own
namespace ``/w<i>``, running the paper's path and then holding still, the
loop closing at 30 Hz either way.  Two layouts and a floor:

* ``processes``: one ``wrist_loop`` process per wrist (three nodes, one
  executor each), as ``ros2 run wrist_singularity wrist_loop --ros-args -r
  __ns:=/w<i>`` starts them;
* ``one``: all N wrists in this process, under one executor;
* ``relays``: the floor of ``one``: N wrists of relays in this process
  (:mod:`~wrist_singularity.tools.relays`), the same messages with none of the
  package's work, which is what rclpy, the executor and Fast DDS cost for them.

Per run it reports the plant steps and what share they are of those due at
30 Hz (a loop that runs late steps less often), missed commands (plant steps
whose command was not computed from the state just before, counted by the
plants), CPU (cores, from the processes' own times) and resident memory, in
total and per wrist, and the CPU the host took from this virtual machine
meanwhile (the steal time of ``/proc/stat``, in cores), which moves the
other figures from run to run, and how fast the host ran just before it:
the median time of a fixed piece of work
(:func:`~wrist_singularity.tools.machine_speed.work_time_us`).
The one-process layout also gives the memory each extra wrist adds.

To see where misses come from: ``--timeline`` prints each window's misses,
CPU and how slow the machine ran (:mod:`~wrist_singularity.tools.machine_speed`),
with ``--callbacks`` also the mean callback time and how the wrists'
callbacks interleave (``--window`` sets its length); ``--threads`` gives the
processes layout's CPU by kind of thread, and ``--misses`` each of its
plants' new misses every half second; ``--order`` times the controllers'
state callback called wrist by wrist and in turn.

Usage::

    python -m wrist_singularity.tools.fleet --wrists 10 20 30 40 --seconds 30 \
        --output docs/results/fleet.md
"""

import argparse
import collections
import functools
import os
from pathlib import Path
import platform
import statistics
import subprocess
import sys
import time

import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.executors import EXECUTORS, make_executor
from wrist_singularity.nodes.parameters import MAX_LOOP_RATE
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.tools.benchmark import (diagnostics_listener, plant_counters, resident_mib,
                                               spin_for)
from wrist_singularity.tools.machine_speed import slowdowns, SpeedProbe, work_time_us
from wrist_singularity.tools.relays import RELAY_WRIST

WARM_UP = 3.0
"""Wall seconds every wrist runs before the measurement starts."""

Second = collections.namedtuple('Second', 'end missed cores slowdown callback_us interleaving')
Second.__doc__ = """
One window of the one-process layout's timeline (a second unless told).

:param end: seconds since the start of the measurement
:param missed: missed commands in it
:param cores: CPU of this process in it
:param slowdown: how much slower a fixed piece of work ran in another process in it than
    over the whole measurement (:mod:`~wrist_singularity.tools.machine_speed`), or None
:param callback_us: the mean wall time of a timed callback in it (us), or None when
    the callbacks are not timed
:param interleaving: the median count of other wrists' callbacks between two of one wrist
    in it (:class:`CallbackTimes`), or None when the callbacks are not timed
"""

MISS_STEP = 0.5
"""Seconds between two readings of the plants' misses, in :func:`spin_noting_misses`."""

IN_A_ROW = 4
"""Calls of each controller in a row, in :func:`callback_order`."""

ORDER_GAP = 1.5e-3
"""Seconds before each call in :func:`callback_order`: about a loaded executor's wait."""

TICKS = os.sysconf('SC_CLK_TCK')
"""Clock ticks per second of ``/proc/<pid>/stat``."""


def stolen_seconds():
    """
    Return the CPU time the host has taken from this machine's cores since it started.

    :returns: seconds, over all the cores; 0 where ``/proc/stat`` has no steal time
    """
    fields = Path('/proc/stat').read_text().split('\n', 1)[0].split()
    return int(fields[8]) / TICKS if len(fields) > 8 else 0.0


def cpu_seconds(pid):
    """
    Return a process's user and system time.

    :param pid: process id
    :returns: seconds
    """
    return _stat_seconds(Path(f'/proc/{pid}/stat').read_text())


def _stat_seconds(stat):
    """Return the user and system time in a process's or thread's ``stat`` text."""
    fields = stat.rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def thread_seconds(pids):
    """
    Return the user and system time of the processes' threads, by thread name.

    Each process's main thread counts as ``main``; the others go by the names
    they gave themselves (Fast DDS's ``dds.*``, or the program's name).

    :param pids: process ids
    :returns: dict of name to seconds, summed over the processes
    """
    totals = collections.Counter()
    for pid in pids:
        try:
            tasks = list(Path(f'/proc/{pid}/task').iterdir())
        except FileNotFoundError:
            continue  # the process ended
        for task in tasks:
            try:
                text = (task / 'stat').read_text()
            except FileNotFoundError:
                continue  # the thread ended
            name = 'main' if task.name == str(pid) else text[text.index('(') + 1:text.rindex(')')]
            # the per-port receive threads of Fast DDS, one kind
            name = name.rsplit('.', 1)[0] if name.startswith('dds.') else name
            totals[name] += _stat_seconds(text)
    return totals


class CallbackTimes:
    """
    The wall time the nodes spend in each kind of callback, over every wrist.

    Each subscription's and timer's callback is wrapped in a timer of its
    own (the executors look the callback up on every call).  A kind is the
    node's name and the topic or the timer's period; wall time includes any
    time the thread was kept off the CPU.

    It also notes how the wrists interleave: for each callback, how many
    callbacks of other wrists (namespaces) ran since the last one of its own,
    appended to ``interleaving``.
    """

    def __init__(self):
        self.totals = {}
        self.interleaving = []
        self._calls = 0
        self._last_call = {}
        self._since = time.monotonic()
        self._until = None

    def watch(self, node):
        """
        Time every subscription and timer callback of a node.

        :param node: the ``rclpy.node.Node``
        """
        for subscription in node.subscriptions:
            kind = f"{node.get_name()} <- {subscription.topic_name.rsplit('/', 1)[-1]}"
            subscription.callback = self._timed(kind, node.get_namespace(),
                                                subscription.callback)
        for timer in node.timers:
            kind = f'{node.get_name()} timer, {timer.timer_period_ns * 1e-9:g} s'
            timer.callback = self._timed(kind, node.get_namespace(), timer.callback)

    def restart(self):
        """Forget what was timed so far."""
        for total in self.totals.values():
            total[:] = [0, 0]
        self.interleaving.clear()
        self._since, self._until = time.monotonic(), None

    def finish(self):
        """End the period the table covers: what runs later is timed but not counted in it."""
        self._until = time.monotonic()

    def table(self):
        """
        Return the timed callbacks since the restart, busiest first, as Markdown lines.

        :returns: list of str
        """
        seconds = (self._until or time.monotonic()) - self._since
        lines = ['| callback | calls/s | mean (us) | cores |', '|---|---|---|---|']
        for kind, (ns, calls) in sorted(self.totals.items(), key=lambda item: -item[1][0]):
            if calls:
                lines.append(f'| {kind} | {calls / seconds:.0f} | {ns / calls * 1e-3:.1f} | '
                             f'{ns * 1e-9 / seconds:.3f} |')
        return lines

    def _timed(self, kind, wrist, callback):
        total = self.totals.setdefault(kind, [0, 0])
        clock = time.perf_counter_ns
        interleaving, last_call = self.interleaving, self._last_call

        # wraps gives the wrapper the callback's signature, which the executors read to decide
        # whether a timer's callback takes a TimerInfo
        @functools.wraps(callback)
        def timed(*args):
            start = clock()
            callback(*args)
            total[0] += clock() - start
            total[1] += 1
            self._calls += 1
            if wrist in last_call:
                interleaving.append(self._calls - last_call[wrist] - 1)
            last_call[wrist] = self._calls

        return timed


LAYOUTS = ('one', 'processes', 'relays')
"""The layouts, in the order they run: ``one`` first, so that no other has grown the process."""

PACKAGE_WRIST = (PlantNode, ControllerNode, CommandNode)
"""The three node classes of a wrist, the plant first."""


def one_process(wrists, seconds, executor_name='events', timeline=None, warm_up=WARM_UP,
                callbacks=None, window=1.0, wrist=PACKAGE_WRIST):
    """
    Run every wrist in this process under one executor and measure.

    :param wrists: how many wrists
    :param seconds: measured wall seconds
    :param executor_name: executor name
    :param timeline: a list to append a :class:`Second` to for each window, or None
    :param warm_up: wall seconds before the measurement
    :param callbacks: a :class:`CallbackTimes` to time the callbacks with, or None
    :param window: seconds of one window of the timeline
    :param wrist: the node classes of a wrist, the plant first: :data:`PACKAGE_WRIST` or
        :data:`~wrist_singularity.tools.relays.RELAY_WRIST`
    :returns: dict of the figures
    """
    context = Context()
    rclpy.init(context=context, args=[])
    executor = make_executor(executor_name, context)
    nodes, plants, memory, probe = [], [], [], None
    base = resident_mib(os.getpid())
    try:
        for index in range(wrists):
            namespace = f'/w{index}'
            built = [node_class(context=context, namespace=namespace) for node_class in wrist]
            for node in built:
                executor.add_node(node)
                if callbacks is not None:
                    callbacks.watch(node)
            nodes += built
            plants.append(built[0])
            memory.append(resident_mib(os.getpid()))
        spin_for(executor, warm_up)
        steps = sum(plant.steps for plant in plants)
        missed = sum(plant.missed_commands for plant in plants)
        if callbacks is not None:
            callbacks.restart()
        probe = None if timeline is None else SpeedProbe(seconds + 0.5)
        cpu, stolen, start = time.process_time(), stolen_seconds(), time.monotonic()
        if probe is None:
            spin_for(executor, seconds)
        else:
            windows = spin_timeline(executor, plants, seconds, callbacks, window)
        elapsed = time.monotonic() - start
        used = time.process_time() - cpu
        if callbacks is not None:
            callbacks.finish()
        if probe is not None:
            ratios = slowdowns(probe.samples(), [bounds[:2] for bounds in windows])
            first = windows[0][0]
            timeline.extend(Second((end - first) * 1e-9, missed, cores, ratio, *means)
                            for (_, end, missed, cores, *means), ratio in zip(windows, ratios))
        return {
            'steps': sum(plant.steps for plant in plants) - steps,
            'due': wrists * elapsed / paper.PERIOD,
            'missed': sum(plant.missed_commands for plant in plants) - missed,
            'cpu': used / elapsed,
            'stolen': (stolen_seconds() - stolen) / elapsed,
            'memory': resident_mib(os.getpid()),
            'per_extra_wrist': ((memory[-1] - memory[0]) / (wrists - 1) if wrists > 1
                                else memory[0] - base),
            'seconds': elapsed,
        }
    finally:
        if probe is not None:
            probe.close()
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def spin_timeline(executor, plants, seconds, callbacks=None, window=1.0):
    """
    Spin for a number of seconds, noting missed commands and CPU in each window.

    :param executor: the executor
    :param plants: the plant nodes
    :param seconds: how long
    :param callbacks: the :class:`CallbackTimes` timing the nodes, or None
    :param window: seconds of one window
    :returns: list of ``(start ns, end ns, missed, cores, mean callback us, median
        interleaving)`` on the monotonic clock, one per window; the last two None without
        ``callbacks``
    """
    def timed():
        if callbacks is None:
            return 0, 0, 0
        ns, calls = tuple(map(sum, zip(*callbacks.totals.values()))) or (0, 0)
        return ns, calls, len(callbacks.interleaving)

    windows = []
    start = since = time.monotonic_ns()
    missed = sum(plant.missed_commands for plant in plants)
    cpu, counts = time.process_time(), timed()
    while (since - start) * 1e-9 < seconds - 1e-6:
        spin_for(executor, min(window, seconds - (since - start) * 1e-9))
        now, now_cpu, now_counts = time.monotonic_ns(), time.process_time(), timed()
        now_missed = sum(plant.missed_commands for plant in plants)
        ns, calls = now_counts[0] - counts[0], now_counts[1] - counts[1]
        gaps = callbacks.interleaving[counts[2]:] if callbacks is not None else ()
        windows.append((since, now, now_missed - missed,
                        (now_cpu - cpu) / ((now - since) * 1e-9),
                        ns / calls * 1e-3 if calls else None,
                        statistics.median(gaps) if gaps else None))
        since, missed, cpu, counts = now, now_missed, now_cpu, now_counts
    return windows


def last_counters(statuses):
    """
    Return each plant's last ``(steps, missed, time)`` from its diagnostics.

    :param statuses: DiagnosticStatus messages from ``/diagnostics``
    :returns: dict of namespace to ``(steps, missed, time)``, the time on the plant's clock (s)
    """
    return {namespace: (steps, missed, stamp)
            for namespace, stamp, steps, missed in plant_counters(statuses)}


def spin_noting_misses(executor, statuses, seconds, misses, since):
    """
    Spin for a number of seconds, noting each plant's new misses every :data:`MISS_STEP`.

    :param executor: the executor the diagnostics listener is in
    :param statuses: the listener's statuses
    :param seconds: how long
    :param misses: a list to append ``(seconds since ``since``, namespace, new misses)`` to
    :param since: a ``time.monotonic()`` reading
    """
    last = last_counters(statuses)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        spin_for(executor, min(MISS_STEP, end - time.monotonic()))
        now = last_counters(statuses)
        for namespace, (_, missed, _) in now.items():
            before = last[namespace][1] if namespace in last else missed
            if missed > before:
                misses.append((time.monotonic() - since, namespace, missed - before))
        last = now


def processes(wrists, seconds, executor_name='events', misses=None):
    """
    Run one ``wrist_loop`` process per wrist and measure.

    :param wrists: how many wrists
    :param seconds: measured wall seconds (the plants report once a second)
    :param executor_name: each process's executor
    :param misses: a list to append each plant's new misses to, from the time every plant has
        reported (the warm-up included), as :func:`spin_noting_misses` does; or None
    :returns: dict of the figures
    """
    started = [subprocess.Popen(
        [sys.executable, '-m', 'wrist_singularity.nodes.wrist_loop', '--executor',
         executor_name, '--ros-args', '-r', f'__ns:=/w{index}'],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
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
        every_plant_up = time.monotonic()

        def spin(wall_seconds):
            if misses is None:
                spin_for(executor, wall_seconds)
            else:
                spin_noting_misses(executor, statuses, wall_seconds, misses, every_plant_up)

        spin(WARM_UP)
        before = last_counters(statuses)
        cpu = sum(cpu_seconds(process.pid) for process in started)
        threads_before = thread_seconds(process.pid for process in started)
        stolen, start = stolen_seconds(), time.monotonic()
        spin(seconds)
        elapsed = time.monotonic() - start
        used = sum(cpu_seconds(process.pid) for process in started) - cpu
        threads = {name: (total - threads_before.get(name, 0.0)) / elapsed for name, total
                   in thread_seconds(process.pid for process in started).items()}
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
            'seconds': elapsed,
            'reporting': len(reporting),
            'threads': threads,
        }
    finally:
        # the listener goes first: Fast DDS 2.14 can deadlock destroying a publisher while many
        # peers leave at once (eProsima/Fast-DDS#6502), and this process hung there once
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


def callback_order(wrists=40, repeats=IN_A_ROW, rounds=5, gap=ORDER_GAP, busy=False):
    """
    Time the controllers' state callback called wrist by wrist, and in turn.

    The same calls in two orders: each controller ``repeats`` times in a row before the
    next (as when each wrist's chain runs to its end before the next starts), and one
    call per controller in turn (as when a busy executor's queue interleaves the
    wrists).  Each call follows ``gap`` seconds of sleep, as in a loaded executor, or
    with ``busy`` of a loop reading the clock, which keeps the core from idling.

    :param wrists: how many controllers
    :param repeats: calls of each controller per round
    :param rounds: rounds of both orders, alternating
    :param gap: seconds slept, or spun with ``busy``, before each call
    :param busy: spin the gap instead of sleeping it
    :returns: ``(in a row, in turn)``: the median wall time of a call in each order (us)
    """
    context = Context()
    rclpy.init(context=context, args=[])
    controllers = []
    try:
        for index in range(wrists):
            # at the highest control rate, every call is a step: none is paced out
            controllers.append(ControllerNode(
                context=context, namespace=f'/w{index}',
                parameter_overrides=[Parameter('control_rate', value=MAX_LOOP_RATE)]))
        callbacks = [next(subscription.callback for subscription in controller.subscriptions
                          if subscription.topic_name.endswith('/joint_states'))
                     for controller in controllers]
        clock = controllers[0].get_clock()
        orders = {'in a row': [i for i in range(wrists) for _ in range(repeats)],
                  'in turn': list(range(wrists)) * repeats}
        times = {order: [] for order in orders}
        wait = spin_wait if busy else time.sleep
        for _ in range(rounds):
            for order, indices in orders.items():
                for index in indices:
                    state = serialize_message(JointState(
                        header=Header(stamp=clock.now().to_msg()), name=list(JOINT_NAMES),
                        position=list(paper.START)))
                    wait(gap)
                    start = time.perf_counter_ns()
                    callbacks[index](state)
                    times[order].append(time.perf_counter_ns() - start)
        return tuple(statistics.median(times[order]) * 1e-3 for order in orders)
    finally:
        for controller in controllers:
            controller.destroy_node()
        rclpy.try_shutdown(context=context)


def spin_wait(seconds):
    """Wait a number of seconds without letting the core idle: a loop on the clock."""
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        pass


def slowdown_summary(timeline):
    """
    Return a sentence on the windows with misses and those without, on average.

    :param timeline: :class:`Second` s
    :returns: text
    """
    def mean(windows, field, digits):
        values = [getattr(window, field) for window in windows]
        values = [value for value in values if value is not None]
        return f'{sum(values) / len(values):.{digits}f}' if values else 'n/a'

    def describe(windows):
        text = f'the machine {mean(windows, "slowdown", 2)} times slower'
        if any(window.callback_us is not None for window in windows):
            text += (f', a callback {mean(windows, "callback_us", 0)} us, '
                     f'{mean(windows, "interleaving", 1)} callbacks of other wrists between '
                     'two of one wrist (the median of a window)')
        return text

    missing = [window for window in timeline if window.missed]
    clean = [window for window in timeline if not window.missed]
    groups = ((f'{len(missing)} windows with misses', missing),
              (f'{len(clean)} windows without', clean))
    return 'on average, ' + '; '.join(f'in the {label}: {describe(windows)}'
                                      for label, windows in groups if windows)


def row(layout, wrists, figures):
    """
    Return one Markdown row of the table.

    :param layout: ``one``, ``processes`` or ``relays``
    :param wrists: how many wrists
    :param figures: a dict from :func:`one_process` or :func:`processes`, and ``work_us``
        (:func:`~wrist_singularity.tools.machine_speed.work_time_us`); ``memory`` None
        leaves the memory cells empty
    :returns: text
    """
    extra, memory = figures['per_extra_wrist'], figures['memory']
    reporting = figures.get('reporting', wrists)
    memory_cells = ' | ' if memory is None else f'{memory:.0f} | {memory / wrists:.1f}'
    due = figures['due']
    on_time = f"{100.0 * figures['steps'] / due:.1f}" if due else ''
    return (f"| {layout} | {wrists} | {figures['steps']:,} | {on_time} | {figures['missed']} | "
            f"{figures['cpu']:.2f} | {figures['cpu'] / wrists:.3f} | {memory_cells} | "
            f"{'' if extra is None else f'{extra:.1f}'} | {figures['stolen']:.2f} | "
            f"{figures['work_us']:.0f} |"
            + ('' if reporting == wrists else f' ({reporting} of {wrists} reported)'))


def main(args=None):
    """
    Run the fleet benchmark and print (and optionally write) the table.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--wrists', type=int, nargs='+', default=[10, 20, 40])
    parser.add_argument('--seconds', type=float, default=30.0)
    parser.add_argument('--layouts', nargs='+', choices=LAYOUTS, default=list(LAYOUTS),
                        help='relays: the floor, the same messages in one process with none of '
                             "the package's work")
    parser.add_argument('--executor', choices=EXECUTORS, default='events')
    parser.add_argument('--output', type=Path, help='also write the table to this file')
    parser.add_argument('--warm-up', type=float, default=WARM_UP,
                        help='wall seconds before the measurement, in the one-process layout '
                             '(the wrists run the path for about the first 8)')
    parser.add_argument('--callbacks', action='store_true',
                        help='time each kind of callback in the one-process layout')
    parser.add_argument('--timeline', action='store_true',
                        help='print missed commands, CPU and how slow the machine ran '
                             '(tools/machine_speed.py) for each window (--window) of the '
                             'one-process layout')
    parser.add_argument('--threads', action='store_true',
                        help='print the CPU of the busiest kinds of thread in the processes '
                             'layout')
    parser.add_argument('--misses', action='store_true',
                        help=f"print each plant's new misses every {MISS_STEP:g} s in the "
                             'processes layout, from the time every plant has reported (warm-up '
                             f'included: the measurement starts {WARM_UP:g} s later)')
    parser.add_argument('--window', type=float, default=1.0,
                        help='seconds of one line of --timeline')
    parser.add_argument('--order', action='store_true',
                        help="only time the controllers' state callback called wrist by wrist "
                             'and in turn, for the largest --wrists, each call after a sleep '
                             'and after a busy wait')
    options = parser.parse_args(args)
    if min(options.wrists) < 1 or options.seconds < 2.0 or options.warm_up < 0.0:
        parser.error('--wrists must be at least 1, --seconds at least 2 and --warm-up '
                     'not negative')
    if options.order:
        for busy in (False, True):
            in_a_row, in_turn = callback_order(max(options.wrists), busy=busy)
            print(f'{max(options.wrists)} controllers, median of a state callback after '
                  f"{'a busy wait' if busy else 'a sleep'} of {ORDER_GAP * 1e3:g} ms: "
                  f'{in_a_row:.1f} us called {IN_A_ROW} times in a row each, {in_turn:.1f} us '
                  f'called in turn ({in_turn / in_a_row:.2f} times)', flush=True)
        return 0
    if not 0.05 <= options.window <= options.seconds:
        parser.error('--window must be from 0.05 s to --seconds')
    lines = [f'Machine: {platform.machine()}, {os.cpu_count()} cores, Python '
             f'{platform.python_version()}; {options.seconds:g} s at 30 Hz per run, '
             f'executor {options.executor}', '',
             '| layout | wrists | plant steps | of 30 Hz (%) | missed commands | CPU (cores) '
             '| CPU per wrist | resident memory (MiB) | per wrist (MiB) | per extra wrist (MiB) '
             '| taken by the host (cores) | fixed work before it (us) |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|']
    print('\n'.join(lines), flush=True)
    for layout in sorted(set(options.layouts), key=LAYOUTS.index):
        for wrists in options.wrists:
            in_one = layout in ('one', 'relays')
            timeline = [] if options.timeline and in_one else None
            misses = [] if options.misses and layout == 'processes' else None
            callbacks = CallbackTimes() if options.callbacks and in_one else None
            work_us = work_time_us()
            if in_one:
                figures = one_process(wrists, options.seconds, options.executor, timeline,
                                      options.warm_up, callbacks, options.window,
                                      RELAY_WRIST if layout == 'relays' else PACKAGE_WRIST)
                if layout == 'relays':
                    # the process holds the pages the package's wrists left behind
                    figures.update(memory=None, per_extra_wrist=None)
            else:
                figures = processes(wrists, options.seconds, options.executor, misses)
            lines.append(row(layout, wrists, dict(figures, work_us=work_us)))
            print(lines[-1], flush=True)
            if options.threads and layout == 'processes':
                busiest = sorted(figures['threads'].items(), key=lambda item: -item[1])[:5]
                shares = ', '.join(f'{name} {cores:.2f}' for name, cores in busiest)
                print(f'    cores by thread: {shares}', flush=True)
            for since, namespace, missed in misses or ():
                print(f'    {wrists} wrists, {since:4.1f} s after every plant reported: '
                      f'{namespace} missed {missed}', flush=True)
            for second in timeline or ():
                speed = ('' if second.slowdown is None
                         else f', the machine {second.slowdown:.2f} times slower')
                mean = ('' if second.callback_us is None
                        else f', a callback {second.callback_us:.0f} us, '
                             f'{second.interleaving:g} of other wrists between two of one')
                print(f'    {wrists} wrists, at {second.end:4.1f} s of the measurement: '
                      f'{second.missed} missed, {second.cores:.2f} cores{speed}{mean}',
                      flush=True)
            if timeline:
                print(f'    {slowdown_summary(timeline)}', flush=True)
            if callbacks is not None:
                table = '\n'.join(callbacks.table())
                print(f'\nCallbacks of {wrists} wrists:\n\n{table}\n', flush=True)
    if options.output:
        # the table alone, so that a doc can quote it as generated; the machine is above
        options.output.write_text('\n'.join(lines[2:]) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
