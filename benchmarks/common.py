"""
What the benchmarks share: spinning, processes, memory and CPU readings, the machine's line.

Times are wall-clock seconds; nothing here is a test.
"""

import os
from pathlib import Path
import platform
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node

from wrist_singularity.nodes.executors import spin_batches

TICKS = os.sysconf('SC_CLK_TCK')
"""Clock ticks per second of ``/proc/<pid>/stat``."""


def spin_for(executor, seconds):
    """
    Spin an executor for a number of wall seconds.

    :param executor: the executor
    :param seconds: how long
    """
    end = time.monotonic() + seconds
    spin_batches(executor, lambda: time.monotonic() < end, batch=min(0.05, seconds))


def start_process(module, executor_name, *ros_args, tree=None):
    """
    Start one of the package's executables as a process of its own.

    :param module: module name, e.g. ``plant_node``
    :param executor_name: executor name
    :param ros_args: arguments after ``--ros-args``
    :param tree: the folder to import the package from, or None for this one's
    :returns: the Popen, in a session of its own
    """
    command = [sys.executable, '-m', f'wrist_singularity.nodes.{module}', '--executor',
               executor_name]
    if ros_args:
        command += ['--ros-args', *ros_args]
    environment = dict(os.environ)
    if tree is not None:
        environment['PYTHONPATH'] = str(tree)
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, env=environment,
                            cwd=str(tree) if tree is not None else None)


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


def cpu_seconds(pid):
    """
    Return a process's user and system time.

    :param pid: process id
    :returns: seconds
    """
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def stolen_seconds():
    """
    Return the CPU time the host has taken from this machine's cores since it started.

    :returns: seconds, over all the cores; 0 where ``/proc/stat`` has no steal time
    """
    fields = Path('/proc/stat').read_text().split('\n', 1)[0].split()
    return int(fields[8]) / TICKS if len(fields) > 8 else 0.0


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


def machine_line(work_us):
    """
    Return the line that says which machine a table was measured on.

    :param work_us: the fixed work's median time just before (``machine_speed.work_time_us``)
    :returns: text
    """
    return (f'Machine: {platform.machine()}, {os.cpu_count()} cores, Python '
            f'{platform.python_version()}, {platform.system()} {platform.release()}; the fixed '
            f'work of benchmarks/machine_speed.py took {work_us:.0f} us')
