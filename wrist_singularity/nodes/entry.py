"""
The ``main`` shared by the executables: init, spin, and a stop on every way out.

Each executable takes ``--executor events`` (rclpy's experimental
EventsExecutor, the default: about ten times cheaper per message) or
``--executor single`` (the SingleThreadedExecutor) before ``--ros-args``.
Either runs in batches (:func:`~wrist_singularity.nodes.executors.spin_batches`).

Ways out, and what each does before the process ends:

* SIGINT or SIGTERM: the handlers note the signal and end the running batch
  after its callback; an idle executor notices within :data:`SPIN_STEP`;
* an exception in a callback: logged as one line with its reason;
* an external shutdown of the context.

In every case each node's ``stop_motion()`` runs while the context is still
up (the controller publishes zero rates on every output and waits for them
to be acknowledged), then the nodes are destroyed.  SIGKILL cannot be
caught: a drive needs its own command watchdog for that.

The teardown after the stop gets :data:`TEARDOWN_TIMEOUT`.  Fast DDS 2.14 can
deadlock while it destroys a publisher when many peers leave at once
(eProsima/Fast-DDS#6502): the process would then never end.  A watchdog that
needs no Python (``faulthandler``) then prints every thread's stack and ends
the process with status 1.

Exit status: 0 after a signal or shutdown, 1 after a fault in a callback or
a teardown that hung, 2 when a node refuses its start parameters (the
reason on the log).
"""

import argparse
import faulthandler
import signal
import sys
import time

import rclpy
from rclpy.clock import ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.logging import LoggingSeverity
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
        """Handle SIGINT and SIGTERM by noting them."""
        for sig in (signal.SIGINT, signal.SIGTERM):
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
    options = parse_options(full_args, description)
    request = StopRequest()
    request.install()
    rclpy.init(args=full_args, signal_handler_options=SignalHandlerOptions.NO)
    logger = rclpy.logging.get_logger(node_classes[0].__name__)
    nodes, executor, status = [], None, 0
    try:
        for node_class in node_classes:
            logger = rclpy.logging.get_logger(node_class.__name__)
            nodes.append(node_class())
        executor = make_executor(options.executor, None)
        for node in nodes:
            executor.add_node(node)
        spin_batches(executor, lambda: request.signal is None and rclpy.ok(),
                     request.stopped, SPIN_STEP)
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


_RCUTILS_LOG = getattr(_rclpy, 'rclpy_logging_rcutils_log', None)


class CheapLogger:
    """
    A node's logger whose lines cost microseconds instead of a millisecond.

    rclpy's logger names the calling function, file and line with
    ``inspect.getframeinfo``, which looks for the source file among every
    loaded module: about 1 ms a line here, spent inside the callback that
    logs.  A controller at 1 kHz that logs its singularity status misses that
    cycle, and 40 wrists in one process passing the singularity together log
    160 lines within two seconds.  This logger hands rcutils the same
    severity, name, message and caller, read from the frame itself, so the
    console, ``/rosout`` and the log files get the same line.  The logger's
    level still applies.  It offers no filters (``once``,
    ``throttle_duration_sec``): :class:`Throttled` is the package's.  Any
    other attribute is the rclpy logger's.

    :param logger: the node's ``rclpy`` logger
    """

    def __init__(self, logger):
        self._logger = logger
        self.name = logger.name

    def __getattr__(self, attribute):
        return getattr(self._logger, attribute)

    def _log(self, severity, message):
        if _RCUTILS_LOG is None:
            # an rclpy without the call: its own logger, at its own cost
            return self._logger.log(message, severity)
        if not _rclpy.rclpy_logging_logger_is_enabled_for(self.name, severity):
            return False
        caller = sys._getframe(2)
        _RCUTILS_LOG(severity, self.name, str(message), caller.f_code.co_name,
                     caller.f_code.co_filename, caller.f_lineno)
        return True

    def _at(severity):
        def log(self, message):
            return self._log(severity, message)

        log.__doc__ = (f'Log a message at {severity.name}; return whether it was logged '
                       '(the level allows it).')
        return log

    debug = _at(LoggingSeverity.DEBUG)
    info = _at(LoggingSeverity.INFO)
    warning = _at(LoggingSeverity.WARN)
    error = _at(LoggingSeverity.ERROR)
    fatal = _at(LoggingSeverity.FATAL)
    del _at


class CheapLogging:
    """A mixin before ``rclpy.node.Node``: its ``get_logger()`` gives a :class:`CheapLogger`."""

    def get_logger(self):
        """
        Return the node's logger.

        :returns: a :class:`CheapLogger` of rclpy's logger of the node
        """
        try:
            return self._cheap_logger
        except AttributeError:
            self._cheap_logger = CheapLogger(super().get_logger())
            return self._cheap_logger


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
