"""
The two rclpy executors this package runs on, by name.

``single`` is rclpy's SingleThreadedExecutor.  ``events`` is rclpy's
experimental EventsExecutor, about ten times cheaper per message here; in the
PyPI wheels its ``spin()`` processes nothing, so it must be driven by
``spin_once``, which every loop of this package does.  The
MultiThreadedExecutor is not offered: in these wheels it runs timers at tens
of Hz whatever their period.
"""

import time

from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor

EXECUTORS = ('single', 'events')
"""Executor names :func:`make_executor` accepts."""

DEFAULT_EXECUTOR = 'events'
"""The executables' executor: the EventsExecutor passes the whole test suite and costs a
tenth of the SingleThreadedExecutor per message (``docs/performance.md``)."""


def make_executor(name, context=None):
    """
    Return a new executor by name.

    :param name: one of :data:`EXECUTORS`
    :param context: the rclpy context, or None for the default one
    :returns: the executor
    :raises ValueError: for an unknown name
    """
    if name == 'single':
        return SingleThreadedExecutor(context=context)
    if name == 'events':
        return EventsExecutor(context=context)
    raise ValueError(f"unknown executor '{name}'; choose one of: " + ', '.join(EXECUTORS))


def spin_until(executor, condition, timeout):
    """
    Spin an executor until ``condition()`` holds or ``timeout`` wall seconds pass.

    :param executor: the executor
    :param condition: callable returning a bool
    :param timeout: wall seconds
    :returns: the last value of ``condition()``
    """
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    return condition()
