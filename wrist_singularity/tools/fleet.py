r"""
The fleet benchmark: N namespaced wrists at 30 Hz on the wall clock, in two layouts.

Each wrist is the three nodes (plant, controller, command) under its own
namespace ``/w<i>``, running the paper's path and then holding still, the
loop closing at 30 Hz either way.  Two layouts:

* ``processes``: one ``wrist_loop`` process per wrist (three nodes, one
  executor each), as ``ros2 run wrist_singularity wrist_loop --ros-args -r
  __ns:=/w<i>`` starts them;
* ``one``: all N wrists in this process, under one executor.

Per run it reports missed commands (plant steps whose command was not
computed from the state just before, counted by the plants), CPU (cores,
from the processes' own times) and resident memory, in total and per wrist,
and the CPU the host took from this virtual machine meanwhile (the steal
time of ``/proc/stat``, in cores), which moves the other figures from run
to run.
The one-process layout also gives the memory each extra wrist adds.

Usage::

    python -m wrist_singularity.tools.fleet --wrists 10 20 40 --seconds 30 \
        --output docs/results/fleet.md
"""

import argparse
import functools
import os
from pathlib import Path
import platform
import subprocess
import sys
import time

import rclpy
from rclpy.context import Context

from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.executors import EXECUTORS, make_executor
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.tools.benchmark import (diagnostics_listener, plant_counters, resident_mib,
                                               spin_for)

WARM_UP = 3.0
"""Wall seconds every wrist runs before the measurement starts."""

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
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


class CallbackTimes:
    """
    The wall time the nodes spend in each kind of callback, over every wrist.

    Each subscription's and timer's callback is wrapped in a timer of its
    own (the executors look the callback up on every call).  A kind is the
    node's name and the topic or the timer's period; wall time includes any
    time the thread was kept off the CPU.
    """

    def __init__(self):
        self.totals = {}
        self._since = time.monotonic()
        self._until = None

    def watch(self, node):
        """
        Time every subscription and timer callback of a node.

        :param node: the ``rclpy.node.Node``
        """
        for subscription in node.subscriptions:
            kind = f"{node.get_name()} <- {subscription.topic_name.rsplit('/', 1)[-1]}"
            subscription.callback = self._timed(kind, subscription.callback)
        for timer in node.timers:
            kind = f'{node.get_name()} timer, {timer.timer_period_ns * 1e-9:g} s'
            timer.callback = self._timed(kind, timer.callback)

    def restart(self):
        """Forget what was timed so far."""
        for total in self.totals.values():
            total[:] = [0, 0]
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

    def _timed(self, kind, callback):
        total = self.totals.setdefault(kind, [0, 0])
        clock = time.perf_counter_ns

        # wraps gives the wrapper the callback's signature, which the executors read to decide
        # whether a timer's callback takes a TimerInfo
        @functools.wraps(callback)
        def timed(*args):
            start = clock()
            callback(*args)
            total[0] += clock() - start
            total[1] += 1

        return timed


def one_process(wrists, seconds, executor_name='events', timeline=None, warm_up=WARM_UP,
                callbacks=None):
    """
    Run every wrist in this process under one executor and measure.

    :param wrists: how many wrists
    :param seconds: measured wall seconds
    :param executor_name: executor name
    :param timeline: a list to append ``(seconds since the start of the
        measurement, missed commands, CPU in cores)`` to for each second, or None
    :param warm_up: wall seconds before the measurement
    :param callbacks: a :class:`CallbackTimes` to time the callbacks with, or None
    :returns: dict of the figures
    """
    context = Context()
    rclpy.init(context=context, args=[])
    executor = make_executor(executor_name, context)
    nodes, plants, memory = [], [], []
    base = resident_mib(os.getpid())
    try:
        for index in range(wrists):
            namespace = f'/w{index}'
            plant = PlantNode(context=context, namespace=namespace)
            built = [plant, ControllerNode(context=context, namespace=namespace),
                     CommandNode(context=context, namespace=namespace)]
            for node in built:
                executor.add_node(node)
                if callbacks is not None:
                    callbacks.watch(node)
            nodes += built
            plants.append(plant)
            memory.append(resident_mib(os.getpid()))
        spin_for(executor, warm_up)
        steps = sum(plant.steps for plant in plants)
        missed = sum(plant.missed_commands for plant in plants)
        if callbacks is not None:
            callbacks.restart()
        cpu, stolen, start = time.process_time(), stolen_seconds(), time.monotonic()
        if timeline is None:
            spin_for(executor, seconds)
        else:
            spin_timeline(executor, plants, seconds, timeline)
        elapsed = time.monotonic() - start
        used = time.process_time() - cpu
        if callbacks is not None:
            callbacks.finish()
        return {
            'steps': sum(plant.steps for plant in plants) - steps,
            'missed': sum(plant.missed_commands for plant in plants) - missed,
            'cpu': used / elapsed,
            'stolen': (stolen_seconds() - stolen) / elapsed,
            'memory': resident_mib(os.getpid()),
            'per_extra_wrist': ((memory[-1] - memory[0]) / (wrists - 1) if wrists > 1
                                else memory[0] - base),
            'seconds': elapsed,
        }
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def spin_timeline(executor, plants, seconds, timeline):
    """
    Spin for a number of seconds, noting missed commands and CPU each second.

    :param executor: the executor
    :param plants: the plant nodes
    :param seconds: how long
    :param timeline: list to append ``(seconds since the start, missed, cores)`` to
    """
    start = time.monotonic()
    missed = sum(plant.missed_commands for plant in plants)
    cpu, since = time.process_time(), start
    while since - start < seconds - 1e-6:
        spin_for(executor, min(1.0, seconds - (since - start)))
        now, now_cpu = time.monotonic(), time.process_time()
        now_missed = sum(plant.missed_commands for plant in plants)
        timeline.append((now - start, now_missed - missed, (now_cpu - cpu) / (now - since)))
        missed, cpu, since = now_missed, now_cpu, now


def last_counters(statuses):
    """
    Return each plant's last ``(steps, missed)`` from its diagnostics.

    :param statuses: DiagnosticStatus messages from ``/diagnostics``
    :returns: dict of namespace to ``(steps, missed)``
    """
    return {namespace: (steps, missed)
            for namespace, _, steps, missed in plant_counters(statuses)}


def processes(wrists, seconds, executor_name='events'):
    """
    Run one ``wrist_loop`` process per wrist and measure.

    :param wrists: how many wrists
    :param seconds: measured wall seconds (the plants report once a second)
    :param executor_name: each process's executor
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
            'missed': sum(after[ns][1] - before[ns][1] for ns in reporting),
            'cpu': used / elapsed,
            'stolen': (stolen_seconds() - stolen) / elapsed,
            'memory': sum(resident_mib(process.pid) or 0.0 for process in started),
            'per_extra_wrist': None,
            'seconds': elapsed,
            'reporting': len(reporting),
        }
    finally:
        for process in started:
            process.terminate()
        for process in started:
            try:
                process.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                process.kill()
        executor.shutdown()
        listener.destroy_node()
        rclpy.try_shutdown(context=context)


def row(layout, wrists, figures):
    """
    Return one Markdown row of the table.

    :param layout: ``one`` or ``processes``
    :param wrists: how many wrists
    :param figures: a dict from :func:`one_process` or :func:`processes`
    :returns: text
    """
    extra = figures['per_extra_wrist']
    reporting = figures.get('reporting', wrists)
    return (f"| {layout} | {wrists} | {figures['steps']:,} | {figures['missed']} | "
            f"{figures['cpu']:.2f} | {figures['cpu'] / wrists:.3f} | "
            f"{figures['memory']:.0f} | {figures['memory'] / wrists:.1f} | "
            f"{'' if extra is None else f'{extra:.1f}'} | {figures['stolen']:.2f} |"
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
    parser.add_argument('--layouts', nargs='+', choices=('one', 'processes'),
                        default=['one', 'processes'])
    parser.add_argument('--executor', choices=EXECUTORS, default='events')
    parser.add_argument('--output', type=Path, help='also write the table to this file')
    parser.add_argument('--warm-up', type=float, default=WARM_UP,
                        help='wall seconds before the measurement, in the one-process layout '
                             '(the wrists run the path for about the first 8)')
    parser.add_argument('--callbacks', action='store_true',
                        help='time each kind of callback in the one-process layout')
    parser.add_argument('--timeline', action='store_true',
                        help='print missed commands and CPU for each second of the one-process '
                             'layout')
    options = parser.parse_args(args)
    if min(options.wrists) < 1 or options.seconds < 2.0 or options.warm_up < 0.0:
        parser.error('--wrists must be at least 1, --seconds at least 2 and --warm-up '
                     'not negative')
    lines = [f'Machine: {platform.machine()}, {os.cpu_count()} cores, Python '
             f'{platform.python_version()}; {options.seconds:g} s at 30 Hz per run, '
             f'executor {options.executor}', '',
             '| layout | wrists | plant steps | missed commands | CPU (cores) | CPU per wrist '
             '| resident memory (MiB) | per wrist (MiB) | per extra wrist (MiB) '
             '| taken by the host (cores) |',
             '|---|---|---|---|---|---|---|---|---|---|']
    print('\n'.join(lines), flush=True)
    for layout in options.layouts:
        for wrists in options.wrists:
            timeline = [] if options.timeline and layout == 'one' else None
            callbacks = CallbackTimes() if options.callbacks and layout == 'one' else None
            if layout == 'one':
                figures = one_process(wrists, options.seconds, options.executor, timeline,
                                      options.warm_up, callbacks)
            else:
                figures = processes(wrists, options.seconds, options.executor)
            lines.append(row(layout, wrists, figures))
            print(lines[-1], flush=True)
            for second, missed, cores in timeline or ():
                print(f'    {wrists} wrists, second {second:4.1f} of the measurement: '
                      f'{missed} missed, {cores:.2f} cores', flush=True)
            if callbacks is not None:
                table = '\n'.join(callbacks.table())
                print(f'\nCallbacks of {wrists} wrists:\n\n{table}\n', flush=True)
    if options.output:
        # the table alone, so that a doc can quote it as generated; the machine is above
        options.output.write_text('\n'.join(lines[2:]) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
