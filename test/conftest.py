"""
Shared test set-up: isolated ROS runs, and the reliability table.

Every test run gets its own ``ROS_DOMAIN_ID`` in 1-101 (from the process id;
Linux has ports for domains 0-101) and discovery stays on this host, so
parallel runs and other machines' nodes never meet ours.  Each test that
needs ROS gets a private ``rclpy.context.Context`` from the ``context``
fixture.  rclpy is imported only inside the ROS fixtures: the core tests
(``test/core``) run without it.
"""

import gc
import os
from pathlib import Path

import pytest

os.environ['ROS_DOMAIN_ID'] = str(1 + os.getpid() % 101)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


@pytest.fixture
def context():
    """
    Yield a private, initialised rclpy context; shut it down afterwards.

    :returns: the context
    """
    import rclpy
    from rclpy.context import Context

    ros_context = Context()
    rclpy.init(context=ros_context)
    yield ros_context
    rclpy.try_shutdown(context=ros_context)
    forget_the_tests_nodes()


def forget_the_tests_nodes():
    """
    Collect the nodes a test made and did not destroy, and with them their DDS entities.

    A shut-down context keeps its participant until its nodes are gone, and a node whose
    callbacks are its own methods is a reference cycle, freed only by the garbage
    collector: its publishers stayed in the graph until it ran. In CI a second ``/command``
    and ``/controller``, most likely an earlier test's, stayed on ``hand_rates`` and
    ``joint_rate_cmd`` for 8.6 s, the next test's nodes held the wrist still for a second
    writer, and its path arrived 300 s of simulated time late.
    """
    gc.collect()


class Loop:
    """
    Nodes in one executor, spun until a condition holds.

    :param context: the rclpy context of all the nodes
    :param executor: ``single`` (rclpy's SingleThreadedExecutor) or ``events``
    """

    def __init__(self, context, executor='single'):
        from wrist_singularity.nodes.executors import make_executor

        self.context = context
        self.executor = make_executor(executor, context)
        self.nodes = []

    def add(self, node):
        """
        Add a node to the executor.

        :param node: the node
        :returns: the same node
        """
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def remove(self, node):
        """
        Take a node out of the executor and destroy it.

        :param node: one of the loop's nodes
        """
        self.nodes.remove(node)
        self.executor.remove_node(node)
        node.destroy_node()

    def spin_until(self, condition, timeout):
        """
        Spin until ``condition()`` is true or ``timeout`` wall seconds pass.

        :param condition: callable returning a bool
        :param timeout: seconds
        :returns: the last value of ``condition()``
        """
        from wrist_singularity.nodes.executors import spin_until

        return spin_until(self.executor, condition, timeout)

    def spin_for(self, seconds):
        """
        Spin for a number of wall seconds.

        :param seconds: how long
        """
        self.spin_until(lambda: False, seconds)

    def wait_for(self, future, timeout=5.0):
        """
        Spin until a future completes and return its result.

        :param future: an rclpy future
        :param timeout: seconds
        :returns: the future's result
        """
        assert self.spin_until(future.done, timeout), 'future did not complete in time'
        return future.result()

    def close(self):
        """Shut the executor down and destroy the nodes."""
        self.executor.shutdown()
        for node in self.nodes:
            node.destroy_node()


@pytest.fixture
def loop(context):
    """
    Yield a :class:`Loop` on the test's private context.

    :returns: the loop
    """
    harness = Loop(context)
    yield harness
    harness.close()


@pytest.fixture
def new_loop():
    """
    Return a function that makes a :class:`Loop` on a new context, so a new DDS participant.

    The loops and their contexts are closed after the test.

    :returns: the function, of no arguments
    """
    import rclpy
    from rclpy.context import Context

    made = []

    def make():
        ros_context = Context()
        rclpy.init(context=ros_context)
        made.append(Loop(ros_context))
        return made[-1]

    yield make
    for harness in made:
        harness.close()
        rclpy.try_shutdown(context=harness.context)
    forget_the_tests_nodes()


@pytest.fixture(params=['single', 'events'])
def each_loop(request, context):
    """
    Yield a :class:`Loop` on the test's private context, once with each executor.

    :returns: the loop
    """
    harness = Loop(context, request.param)
    yield harness
    harness.close()


RELIABILITY_ROWS = []


@pytest.fixture
def reliability():
    """
    Return a function that records one row of the reliability table.

    Call it as ``reliability(fault, cases, happened, lost)``.  With
    ``WRIST_RELIABILITY_REPORT=<file>`` set, the rows of the session are
    written there as a Markdown table when the tests finish.

    :returns: the recording function
    """
    def record(fault, cases, happened, lost):
        # a test run once with each executor gives its row once
        if (fault, cases, happened, lost) not in RELIABILITY_ROWS:
            RELIABILITY_ROWS.append((fault, cases, happened, lost))
    return record


TABLE_BEGIN, TABLE_END = '<!-- reliability table: begin -->', '<!-- reliability table: end -->'
"""Markers in ``docs/reliability.md`` between which the table is written."""


def pytest_sessionfinish(session, exitstatus):
    """
    Write the reliability table if asked to.

    A target file with the two markers gets the table between them, the
    rest of it kept; any other target gets the table alone.

    :param session: the pytest session
    :param exitstatus: the run's status
    """
    target = os.environ.get('WRIST_RELIABILITY_REPORT')
    if not target or not RELIABILITY_ROWS:
        return
    lines = ['| fault or bad input | cases | what happened | what was lost |',
             '|---|---|---|---|']
    lines += [f'| {fault} | {cases} | {happened} | {lost} |'
              for fault, cases, happened, lost in RELIABILITY_ROWS]
    table = '\n'.join(lines)
    path = Path(target)
    text = path.read_text() if path.exists() else ''
    if TABLE_BEGIN in text and TABLE_END in text:
        head, rest = text.split(TABLE_BEGIN, 1)
        tail = rest.split(TABLE_END, 1)[1]
        path.write_text(f'{head}{TABLE_BEGIN}\n{table}\n{TABLE_END}{tail}')
    else:
        path.write_text(table + '\n')
