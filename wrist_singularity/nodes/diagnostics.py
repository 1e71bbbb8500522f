"""
The nodes' reports on ``/diagnostics``, once a second.

A core :class:`~wrist_singularity.core.monitor.Report` becomes a
``diagnostic_msgs/DiagnosticStatus`` named after the node's full name
(``/left/controller: wrist singularity``), so two wrists in one domain are
told apart, with the wrist's namespace as its hardware id (``/left/wrist``)
and its values as text: floats to 6 significant digits, None empty, booleans
lower case.

Nodes of one wrist often share a process and an executor (``wrist_loop``,
the in-process loop): their reports would all fall in one control period,
and at 1 kHz that period would then run late.  Each kind of node starts its
reports at its own share of the second (:data:`PHASES`), and the message is
refilled in place rather than built anew.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from wrist_singularity.core.monitor import Report

PERIOD = 1.0
"""Seconds between two reports of a node."""

PHASES = {'plant': 0.0, 'controller': 1.0 / 3.0, 'command': 2.0 / 3.0}
"""Each node's first report after this share of :data:`PERIOD`; other nodes at 0."""


def report_text(value):
    """
    Return a reported value as the text of a ``KeyValue``.

    :param value: a value of a :class:`~wrist_singularity.core.monitor.Report`
    :returns: text: floats to 6 significant digits, None empty, booleans lower case
    """
    if value is None:
        return ''
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f'{value:.6g}'
    return str(value)


def diagnostic_array(stamp_ns, node, what, report: Report, array=None):
    """
    Return a ``diagnostic_msgs/DiagnosticArray`` holding one report of a node.

    :param stamp_ns: the header's stamp (integer ns)
    :param node: the reporting ``rclpy.node.Node``
    :param what: what the report is about, e.g. ``'wrist singularity'``
    :param report: the :class:`~wrist_singularity.core.monitor.Report`
    :param array: a message this function made before, to refill instead of a new one
    :returns: the message
    """
    if array is None:
        namespace = node.get_namespace().rstrip('/')
        array = DiagnosticArray(status=[DiagnosticStatus(
            name=f'{node.get_fully_qualified_name()}: {what}',
            hardware_id=f'{namespace}/wrist')])
    status = array.status[0]
    status.level = bytes([report.level])
    status.message = report.message
    keys = list(report.values)
    if [pair.key for pair in status.values] != keys:
        status.values = [KeyValue(key=key) for key in keys]
    for pair, value in zip(status.values, report.values.values()):
        pair.value = report_text(value)
    array.header.stamp.sec, array.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return array


class Diagnostics:
    """
    A node's report on ``/diagnostics`` once a second, from its own share of the second on.

    :param node: the ``rclpy.node.Node``
    :param what: what the report is about
    :param report: callable of no argument returning the
        :class:`~wrist_singularity.core.monitor.Report`
    :param stamp_ns: callable of no argument returning the stamp (integer ns)
    :param clock: the clock the timer runs on, or None for the node's
    :param backstop: also report from the monotonic clock when the node's clock
        has not let a report out for a period (a frozen simulated clock)
    """

    def __init__(self, node, what, report, stamp_ns, clock=None, backstop=None):
        self._node, self._what, self._report, self._stamp_ns = node, what, report, stamp_ns
        self._publisher = node.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._array = None
        self._sent_ns = time.monotonic_ns()
        self._clock = clock
        self._timer = node.create_timer(PHASES.get(node.get_name(), 0.0) or PERIOD,
                                        self._first, clock=clock)
        if backstop is not None:
            node.create_timer(PERIOD, self._backstop, clock=backstop)

    def _first(self):
        # the one-shot wait for the node's share of the second is over: report every period
        self._node.destroy_timer(self._timer)
        self._timer = self._node.create_timer(PERIOD, self.publish, clock=self._clock)
        self.publish()

    def _backstop(self):
        if (time.monotonic_ns() - self._sent_ns) * 1e-9 >= PERIOD:
            self.publish()

    def publish(self):
        """Publish the node's report now."""
        self._sent_ns = time.monotonic_ns()
        self._array = diagnostic_array(self._stamp_ns(), self._node, self._what,
                                       self._report(), self._array)
        self._publisher.publish(self._array)
