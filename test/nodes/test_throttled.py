"""Warnings about bad inputs at most once per kind and period, and the node clock read cheaply."""

import inspect
import time

from rclpy.node import Node
from rclpy.parameter import Parameter

from wrist_singularity.nodes.entry import node_time_ns, parse_options, Throttled
from wrist_singularity.nodes.executors import DEFAULT_EXECUTOR


class Recorder:
    """A logger stand-in that keeps what it is given."""

    def __init__(self):
        self.lines = []

    def warning(self, text):
        """Keep a warning."""
        self.lines.append(('warning', text))

    def error(self, text):
        """Keep an error."""
        self.lines.append(('error', text))


def test_each_kind_is_logged_once_per_period(context, monkeypatch):
    node = Node('throttled', context=context)
    try:
        throttled = Throttled(node, period=60.0)
        throttled._logger = Recorder()
        for k in range(1000):
            throttled.warning('bad state', f'state {k}')
            throttled.warning('bad command', f'command {k}')
            throttled.error('non-finite', f'rates {k}')
        assert throttled._logger.lines == [('warning', 'state 0'), ('warning', 'command 0'),
                                           ('error', 'rates 0')]
        quiet = Throttled(node, period=0.0)
        quiet._logger = Recorder()
        quiet.warning('bad state', 'a')
        quiet.warning('bad state', 'b')
        assert len(quiet._logger.lines) == 2
    finally:
        node.destroy_node()


def test_a_silent_warning_inspects_no_frame(context, monkeypatch):
    node = Node('throttled', context=context)
    try:
        throttled = Throttled(node, period=60.0)
        throttled.warning('bad state', 'logged once, to the real logger')
        calls = []
        monkeypatch.setattr(inspect, 'getframeinfo', lambda *a, **k: calls.append(a))
        for _ in range(100):
            throttled.warning('bad state', 'silent')
        # before: rclpy's throttle_duration_sec read the caller's source on every call
        assert calls == []
    finally:
        node.destroy_node()


def test_the_executables_default_to_the_events_executor():
    assert DEFAULT_EXECUTOR == 'events'
    assert parse_options(['controller_node'], 'a node').executor == 'events'
    assert parse_options(['controller_node', '--executor', 'single'], 'a node').executor == \
        'single'


def test_the_node_clock_is_read_cheaply_off_simulated_time_and_from_the_clock_on_it(context):
    wall = Node('wall', context=context)
    simulated = Node('simulated', context=context,
                     parameter_overrides=[Parameter('use_sim_time', value=True)])
    try:
        read = node_time_ns(wall)
        assert read is time.time_ns
        assert abs(read() - wall.get_clock().now().nanoseconds) < 50_000_000
        # no /clock received yet: simulated time is zero, not the wall's
        assert node_time_ns(simulated)() == simulated.get_clock().now().nanoseconds == 0
    finally:
        wall.destroy_node()
        simulated.destroy_node()
