"""
Shared test set-up: isolated ROS contexts and an in-process loop harness.

Every test run gets its own ``ROS_DOMAIN_ID`` (from the process id) and
discovery stays on this host, so parallel runs and other machines' nodes
never meet ours.  Each test that needs ROS gets a private
``rclpy.context.Context``.
"""

import os

os.environ['ROS_DOMAIN_ID'] = str(1 + os.getpid() % 200)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

import pytest  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from wrist_singularity.executors import spin_until  # noqa: E402


@pytest.fixture
def context():
    """
    Yield a private, initialised rclpy context; shut it down afterwards.

    :returns: the context
    """
    ros_context = Context()
    rclpy.init(context=ros_context)
    yield ros_context
    rclpy.try_shutdown(context=ros_context)


class Loop:
    """
    Nodes in one SingleThreadedExecutor, spun until a condition holds.

    :param context: the rclpy context of all the nodes
    """

    def __init__(self, context):
        self.context = context
        self.executor = SingleThreadedExecutor(context=context)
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

    def spin_until(self, condition, timeout):
        """
        Spin until ``condition()`` is true or ``timeout`` wall seconds pass.

        :param condition: callable returning a bool
        :param timeout: seconds
        :returns: the last value of ``condition()``
        """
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
        RELIABILITY_ROWS.append((fault, cases, happened, lost))
    return record


def pytest_sessionfinish(session, exitstatus):
    """
    Write the reliability table if asked to.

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
    with open(target, 'w') as stream:
        stream.write('\n'.join(lines) + '\n')
