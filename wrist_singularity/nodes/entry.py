"""
The ``main`` shared by the executables: init, spin, and a stop on every way out.

Each executable takes ``--executor events`` (rclpy's experimental
EventsExecutor, the default: about ten times cheaper per message) or
``--executor single`` (the SingleThreadedExecutor) before ``--ros-args``.
Either runs in batches (:func:`~wrist_singularity.nodes.executors.spin_batches`).

Ways out, and what each does before the process ends:

* a terminating signal (:data:`STOP_SIGNALS`: SIGINT, SIGTERM, a closed
  terminal's SIGHUP, the quit key's SIGQUIT, SIGUSR1, SIGUSR2, SIGABRT, SIGALRM,
  SIGXCPU): the handlers note it and end the running batch after its
  callback; an idle executor notices within :data:`SPIN_STEP`; one log line
  names the signal;
* an exception in a callback: logged as one line with its reason;
* an external shutdown of the context.

In every case each node's ``stop_motion()`` runs while the context is still
up (the controller publishes zero rates on every output and waits, at most
:data:`~wrist_singularity.nodes.publishers.STOP_ACK_TIMEOUT`, for them to be
acknowledged, and warns when they are not), then the nodes are destroyed.  SIGKILL cannot be
caught: a drive needs its own command watchdog for that.

The teardown after the stop gets :data:`TEARDOWN_TIMEOUT`.  Fast DDS 2.14 can
deadlock while it destroys a publisher when many peers leave at once
(eProsima/Fast-DDS#6502): the process would then never end.  A watchdog that
needs no Python (``faulthandler``) then prints every thread's stack and ends
the process with status 1.

Exit status: 0 after a signal or shutdown, 1 after a fault in a callback or
a teardown that hung, 2 when the process cannot start (ROS arguments rcl
refuses, a params file missing or not YAML, a parameter of the wrong type, a
node refusing its start parameters): the reason in one line, no traceback.
"""

import argparse
import faulthandler
import os
from pathlib import Path
import re
import signal
import sys
import time

import rclpy
from rclpy.clock import ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

from wrist_singularity.nodes.executors import (BatchStop, DEFAULT_EXECUTOR, EXECUTORS,
                                               make_executor, spin_batches)
from wrist_singularity.nodes.parameters import ParameterError

WARNING_PERIOD = 5.0
"""Seconds between two warnings of one kind about bad inputs."""

SPIN_STEP = 0.05
"""Longest idle wait of one batch of callbacks (s): how late an idle process notices a signal."""

TEARDOWN_TIMEOUT = 8.0
"""Seconds the nodes' teardown may take once the wrist is stopped, before the process ends.

A wrist alone tears down in well under a second; 40 ``wrist_loop`` processes ended together on
2 cores took up to 4.1 s.  ``ros2 launch`` sends SIGKILL 10 s after its SIGINT."""


STOP_SIGNALS = tuple(getattr(signal, name) for name in (
    'SIGINT', 'SIGTERM', 'SIGHUP', 'SIGQUIT', 'SIGUSR1', 'SIGUSR2', 'SIGABRT', 'SIGALRM',
    'SIGXCPU') if hasattr(signal, name))
"""The signals whose default action ends the process and that a handler can catch: each one
stops the wrist first.  SIGKILL and SIGSTOP cannot be caught; SIGPIPE Python ignores."""

PACKAGE_PROFILES = Path(__file__).with_name('fastdds_profiles.xml')
"""Fast DDS's defaults with a lease of one second and a heartbeat every 0.1 s (see
:func:`use_package_profiles`)."""

PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')
"""The variables that name a Fast DDS profiles file (Fast DDS 2 reads the first, 3 the second)."""


def use_package_profiles(environment=os.environ):
    """
    Give this process's DDS entities the package's Fast DDS profiles, unless a profile is set.

    A process that is killed cannot say it left; its publishers count on the
    others' inputs until its participant's lease runs out, 20 s by Fast DDS's
    default, and a restarted controller would be refused for that long
    (:mod:`~wrist_singularity.nodes.publishers`): the package's lease is one
    second.  A reader in another process acknowledges a sample only after
    the writer's heartbeat, every 3 s by default, so the stop's zero rates
    would never be acknowledged within its wait: the package's writers send
    one every 0.1 s while a sample is unacknowledged.  A user's own Fast DDS
    profile is left alone.  Call before ``rclpy.init``.

    :param environment: the process's environment
    :returns: True when the package's profile was set
    """
    if any(environment.get(name) for name in PROFILE_VARIABLES):
        return False
    for name in PROFILE_VARIABLES:
        environment[name] = str(PACKAGE_PROFILES)
    return True


def parse_options(args, description):
    """
    Return this package's own options from a command line.

    :param args: the full argument list, ROS arguments included, or None
    :param description: text for ``--help``
    :returns: the parsed ``argparse.Namespace``
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument('--executor', choices=EXECUTORS, default=DEFAULT_EXECUTOR,
                        help=f'rclpy executor (default: {DEFAULT_EXECUTOR})')
    return parser.parse_args(remove_ros_args(args)[1:])


class StopRequest:
    """
    The signals that ask the process to stop, noted instead of raised.

    A signal also completes :attr:`stopped`, which ends a batch of callbacks.
    """

    def __init__(self):
        self.signal = None
        self.stopped = BatchStop()
        self._previous = {}

    def install(self):
        """Handle every one of :data:`STOP_SIGNALS` by noting it."""
        for sig in STOP_SIGNALS:
            self._previous[sig] = signal.signal(sig, self._note)

    def restore(self):
        """Put the previous handlers back."""
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)

    def _note(self, signum, frame):
        self.signal = signum
        self.stopped.set_result(signum)


def stop_motion(nodes, logger):
    """
    Ask every node that can move the wrist to stop it, whatever happens to the others.

    :param nodes: the running nodes
    :param logger: where a failure to stop is reported
    """
    for node in nodes:
        stop = getattr(node, 'stop_motion', None)
        if stop is None:
            continue
        try:
            stop()
        except Exception as error:  # the others must still be stopped
            logger.error(f'{node.get_name()}: could not command a stop: {error}')


def reason_of(error):
    """
    Return an exception's type and message without rcl's source locations.

    :param error: the exception
    :returns: one line, e.g. ``RCLInvalidROSArgsError: Failed to parse ROS arguments: ...``
    """
    text = re.sub(r',? at /\S+\.c:\d+', '', str(error))
    return f'{type(error).__name__}: ' + ' '.join(text.split())


def run(node_classes, args=None, description=''):
    """
    Create nodes of ``node_classes`` and spin them in one executor until told to stop.

    :param node_classes: ``rclpy.node.Node`` subclasses taking ``**kwargs``,
        or one such class
    :param args: command-line arguments, or None for ``sys.argv``
    :param description: text for ``--help``
    :returns: the process exit status
    """
    if not isinstance(node_classes, (list, tuple)):
        node_classes = [node_classes]
    full_args = list(sys.argv if args is None else args)
    try:  # rcl parses the ROS arguments here: a params file missing or not YAML is refused
        options = parse_options(full_args, description)
        use_package_profiles()
        rclpy.init(args=full_args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as error:
        print(f'{Path(full_args[0]).name if full_args else "wrist_singularity"}: cannot start: '
              f'{reason_of(error)}', file=sys.stderr)
        return 2
    request = StopRequest()
    request.install()
    logger = rclpy.logging.get_logger(node_classes[0].__name__)
    nodes, executor, status = [], None, 0
    try:
        for node_class in node_classes:
            logger = rclpy.logging.get_logger(node_class.__name__)
            try:
                nodes.append(node_class())
            except ParameterError:
                raise
            except Exception as error:  # rclpy refuses a value of the wrong type, a bad name
                raise ParameterError(f'cannot start: {reason_of(error)}') from None
        # once they exist, the process speaks under its node's name (as remapped), so the stop
        # is logged where that node's other lines are
        logger = nodes[0].get_logger() if len(nodes) == 1 else rclpy.logging.get_logger(
            Path(full_args[0]).stem if full_args else 'wrist_singularity')
        executor = make_executor(options.executor, None)
        for node in nodes:
            executor.add_node(node)
        spin_batches(executor, lambda: request.signal is None and rclpy.ok(),
                     request.stopped, SPIN_STEP)
        if request.signal is not None:
            logger.info(f'stopping the robot on {signal.Signals(request.signal).name}')
    except ParameterError as error:
        logger.fatal(str(error))
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as error:
        logger.error(f'stopping after a fault: {type(error).__name__}: {error}')
        status = 1
    finally:
        if rclpy.ok():
            stop_motion(nodes, logger)
        # the wrist is stopped; a middleware that hangs in the teardown may hold the GIL, so the
        # watchdog is faulthandler's thread, which runs without it
        faulthandler.dump_traceback_later(TEARDOWN_TIMEOUT, exit=True)
        try:
            if executor is not None:
                executor.shutdown()
            for node in nodes:
                node.destroy_node()
            rclpy.try_shutdown()
        finally:
            faulthandler.cancel_dump_traceback_later()
            request.restore()
    return status


def node_time_ns(node):
    """
    Return a function that reads the node's clock in integer nanoseconds, cheaply.

    Off simulated time a ROS clock reads the system clock, which ``time.time_ns``
    reads in 0.1 us where ``Clock.now`` takes 7 us.  Call it once ``use_sim_time``
    is final: the nodes hold it fixed after start, so the choice holds.

    :param node: the ``rclpy.node.Node``
    :returns: a function of no argument
    """
    clock = node.get_clock()
    if clock.clock_type == ClockType.ROS_TIME and not clock.ros_time_is_active:
        return time.time_ns
    return lambda: clock.now().nanoseconds


def log_lines(node, throttled, lines):
    """
    Log the core's lines: each line of a kind through ``throttled``, the others at once.

    :param node: the ``rclpy.node.Node`` whose logger to use
    :param throttled: the node's :class:`Throttled`
    :param lines: :class:`~wrist_singularity.core.monitor.LogLine` values
    """
    logger = node.get_logger()
    # one call site per severity: rclpy refuses a call site that changes its severity
    for line in lines:
        if line.kind and line.severity == 'error':
            throttled.error(line.kind, line.text)
        elif line.kind:
            throttled.warning(line.kind, line.text)
        elif line.severity == 'error':
            logger.error(line.text)
        elif line.severity == 'warning':
            logger.warning(line.text)
        else:
            logger.info(line.text)


class Throttled:
    """
    Warnings about bad inputs, each kind at most once per period, checked cheaply.

    rclpy's ``throttle_duration_sec`` inspects the caller's frame (reading its
    source file) on every call, about 100 µs even when it stays silent; a node
    warned of every bad message would pay that per message.  This checks a
    monotonic time first and calls the logger only when a warning is due.

    :param node: the ``rclpy.node.Node`` whose logger to use
    :param period: seconds between two warnings of one kind
    """

    def __init__(self, node, period=WARNING_PERIOD):
        self._logger = node.get_logger()
        self._period_ns = int(period * 1e9)
        self._last_ns = {}

    def _due(self, kind):
        now_ns = time.monotonic_ns()
        last_ns = self._last_ns.get(kind)
        if last_ns is not None and now_ns - last_ns < self._period_ns:
            return False
        self._last_ns[kind] = now_ns
        return True

    # warning and error stay two methods: rclpy ties each logging call site to one severity
    def warning(self, kind, text):
        """
        Log a warning unless one of the same kind was logged within the period.

        :param kind: a short name of the warning's kind
        :param text: the warning
        """
        if self._due(kind):
            self._logger.warning(text)

    def error(self, kind, text):
        """
        Log an error unless one of the same kind was logged within the period.

        :param kind: a short name of the error's kind
        :param text: the error
        """
        if self._due(kind):
            self._logger.error(text)
