"""The nodes' logger: rclpy's line on /rosout, without rclpy's search for the caller's source."""

import inspect

from rcl_interfaces.msg import Log
from rclpy.logging import LoggingSeverity
from rclpy.node import Node

from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.entry import CheapLogging


class Speaker(CheapLogging, Node):
    """A node with the package's logger."""

    def __init__(self, **kwargs):
        super().__init__('speaker', **kwargs)


def say_it(node, text):
    node.get_logger().warning(text)
    return inspect.currentframe().f_lineno - 1


def test_a_line_reaches_rosout_with_its_severity_name_and_caller(loop):
    speaker = loop.add(Speaker(context=loop.context))
    listener = loop.add(Node('listener', context=loop.context))
    lines = []
    listener.create_subscription(Log, '/rosout', lines.append, 100)
    loop.spin_until(lambda: speaker.count_subscribers('/rosout') > 0, 5.0)
    line = say_it(speaker, 'approaching the singularity')
    assert loop.spin_until(lambda: any(m.name == 'speaker' for m in lines), 5.0)
    said = next(m for m in lines if m.name == 'speaker')
    assert (said.level, said.msg) == (Log.WARN, 'approaching the singularity')
    assert (said.function, said.line) == ('say_it', line)
    assert said.file.endswith('test_logging.py')


def test_the_level_still_applies(loop):
    speaker = loop.add(Speaker(context=loop.context))
    speaker.get_logger().set_level(LoggingSeverity.ERROR)
    assert speaker.get_logger().warning('not at this level') is False
    assert speaker.get_logger().error('at this level') is True


def test_a_line_does_not_look_for_the_callers_source(context, monkeypatch):
    # rclpy's logger calls inspect.getframeinfo on every line, which searches every loaded
    # module for the source file: about 1 ms a line, inside the callback that logs
    controller = ControllerNode(context=context)

    def refused(*args, **kwargs):
        raise AssertionError('inspect.getframeinfo called')

    try:
        monkeypatch.setattr(inspect, 'getframeinfo', refused)
        for log in (controller.get_logger().info, controller.get_logger().warning,
                    controller.get_logger().error):
            assert log('singularity status: at singularity') is True
    finally:
        monkeypatch.undo()
        controller.destroy_node()
