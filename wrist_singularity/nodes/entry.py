"""
The ``main`` shared by the executables: init, spin, clean shutdown.

Each executable takes ``--executor single`` (rclpy's SingleThreadedExecutor,
the default) or ``--executor events`` (the experimental EventsExecutor,
driven by ``spin_once``, since its ``spin()`` processes nothing in the PyPI
wheels) before ``--ros-args``.  A node that refuses its start parameters
exits with status 2 and the reason on its log, instead of a traceback.
"""

import argparse
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.utilities import remove_ros_args

from wrist_singularity.nodes.executors import EXECUTORS, make_executor
from wrist_singularity.nodes.parameters import ParameterError


def parse_options(args, description):
    """
    Return this package's own options from a command line.

    :param args: the full argument list, ROS arguments included, or None
    :param description: text for ``--help``
    :returns: the parsed ``argparse.Namespace``
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument('--executor', choices=EXECUTORS, default='single',
                        help='rclpy executor (default: single)')
    return parser.parse_args(remove_ros_args(args)[1:])


def shutting_down(grace=1.0):
    """
    Say whether rclpy is shutting down, waiting up to ``grace`` seconds for it.

    :param grace: seconds to wait for the shutdown a signal started
    :returns: True when the default context is (or becomes) shut down
    """
    deadline = time.monotonic() + grace
    try:
        while rclpy.ok():
            if time.monotonic() > deadline:
                return False
            time.sleep(0.01)
    except KeyboardInterrupt:
        pass
    return True


def run(node_classes, args=None, description=''):
    """
    Create nodes of ``node_classes`` and spin them in one executor until shutdown.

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
    rclpy.init(args=full_args)
    nodes = []
    executor = None
    try:
        for node_class in node_classes:
            nodes.append(node_class())
        executor = make_executor(options.executor, None)
        for node in nodes:
            executor.add_node(node)
        if options.executor == 'single':
            executor.spin()
        else:
            while rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
    except ParameterError as error:
        rclpy.logging.get_logger(node_classes[len(nodes)].__name__).fatal(str(error))
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # On SIGINT rclpy shuts the context down while the executor may be
        # taking a message; that take then fails, sometimes just before the
        # shutdown completes.  Only if shutdown follows is this a clean exit;
        # any other RuntimeError is a real fault.
        if not shutting_down():
            raise
    finally:
        if executor is not None:
            executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
