"""
The two rclpy executors this package runs on, by name.

``single`` is rclpy's SingleThreadedExecutor.  ``events`` is rclpy's
experimental EventsExecutor, about ten times cheaper per message here; in the
PyPI wheels its ``spin()`` processes nothing, so it is driven by
``spin_once`` (:func:`spin_until`, which checks a condition after every
callback) or by ``spin_until_future_complete`` (:func:`spin_batches`, which
runs callbacks in C++ until the executor is idle).  The MultiThreadedExecutor
is not offered: in these wheels it runs timers at tens of Hz whatever their
period.
"""

import time

from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor

BATCH = 0.05
"""Longest idle wait (s) of one batch in :func:`spin_batches`."""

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


class BatchStop:
    """
    What ends a batch of :func:`spin_batches` early: a future of one use.

    The EventsExecutor waits on anything with ``add_done_callback`` and
    ``remove_done_callback``.  This one takes no lock, so a signal handler
    may complete it: rclpy's ``Future`` takes a lock that the handler could
    interrupt its own thread holding, and wait on for ever.
    """

    def __init__(self):
        self._callbacks = []
        self._done = False

    def done(self):
        """
        Return whether the stop was asked for.

        :returns: bool
        """
        return self._done

    def set_result(self, result=None):
        """
        Ask for the stop: call every waiting callback.

        :param result: ignored, for the shape of a future
        """
        self._done = True
        for callback in list(self._callbacks):
            callback(self)

    def add_done_callback(self, callback):
        """
        Call ``callback(self)`` when the stop is asked for, or now if it was.

        :param callback: callable of one argument
        """
        # appended before the check: a signal between the two still finds it
        self._callbacks.append(callback)
        if self._done:
            callback(self)

    def remove_done_callback(self, callback):
        """
        Forget a callback.

        :param callback: one given to :meth:`add_done_callback`
        """
        try:
            self._callbacks.remove(callback)
        except ValueError:
            pass


def spin_batches(executor, keep_going, stop=None, batch=BATCH):
    """
    Spin an executor in batches while ``keep_going()`` holds.

    On the EventsExecutor a batch runs callbacks in C++ until ``stop``
    completes or the executor has waited ``batch`` seconds with nothing to
    do, without coming back to Python between callbacks as ``spin_once``
    does on every message (that round trip was about a twentieth of a busy
    process's time).  While callbacks keep coming a batch does not end by
    itself, so a signal handler completes ``stop`` to end it after the
    running callback.  The SingleThreadedExecutor runs one callback per
    batch: its ``spin_until_future_complete`` adds a callback to the future
    on every call, which a future that never completes would collect.

    :param executor: the executor
    :param keep_going: callable returning a bool, asked between batches
    :param stop: a :class:`BatchStop`, or None
    :param batch: the longest idle wait of one batch (s)
    """
    if isinstance(executor, Executor):
        while keep_going():
            executor.spin_once(timeout_sec=batch)
        return
    stop = BatchStop() if stop is None else stop
    while keep_going():
        executor.spin_until_future_complete(stop, timeout_sec=batch)
