"""
The two rclpy executors this package runs on, by name.

``single`` is rclpy's SingleThreadedExecutor.  ``events`` is rclpy's
experimental EventsExecutor, about ten times cheaper per message here; in the
PyPI wheels its ``spin()`` processes nothing, so it must be driven by
``spin_once``, which every loop of this package does.  The
MultiThreadedExecutor is not offered: in these wheels it runs timers at tens
of Hz whatever their period.
"""

from rclpy.executors import SingleThreadedExecutor

EXECUTORS = ('single', 'events')
"""Executor names :func:`make_executor` accepts."""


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
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    raise ValueError(f"unknown executor '{name}'; choose one of: " + ', '.join(EXECUTORS))
