"""
The nodes' reports on ``/diagnostics``.

A core :class:`~wrist_singularity.core.monitor.Report` becomes a
``diagnostic_msgs/DiagnosticStatus`` named after the node's full name
(``/left/controller: wrist singularity``), so two wrists in one domain are
told apart, with the wrist's namespace as its hardware id (``/left/wrist``)
and its values as text: floats to 6 significant digits, None empty, booleans
lower case.
"""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from wrist_singularity.core.monitor import Report
from wrist_singularity.nodes.conversions import time_msg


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


def diagnostic_array(stamp_ns, node, what, report: Report):
    """
    Return a ``diagnostic_msgs/DiagnosticArray`` holding one report of a node.

    :param stamp_ns: the header's stamp (integer ns)
    :param node: the reporting ``rclpy.node.Node``
    :param what: what the report is about, e.g. ``'wrist singularity'``
    :param report: the :class:`~wrist_singularity.core.monitor.Report`
    :returns: the message
    """
    namespace = node.get_namespace().rstrip('/')
    status = DiagnosticStatus(
        name=f'{node.get_fully_qualified_name()}: {what}', hardware_id=f'{namespace}/wrist',
        level=bytes([report.level]), message=report.message,
        values=[KeyValue(key=key, value=report_text(value))
                for key, value in report.values.items()])
    array = DiagnosticArray(status=[status])
    array.header.stamp = time_msg(stamp_ns)
    return array
