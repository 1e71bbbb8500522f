"""
The ``main`` shared by the executables: init, spin, clean shutdown.

A node that refuses its start parameters exits with status 2 and the reason
on its log, instead of a traceback.
"""

import rclpy
from rclpy.executors import ExternalShutdownException

from wrist_singularity.parameters import ParameterError


def run(node_class, args=None):
    """
    Create one node of ``node_class`` and spin it until shutdown.

    :param node_class: a ``rclpy.node.Node`` subclass taking ``**kwargs``
    :param args: command-line arguments for ``rclpy.init``, or None
    :returns: the process exit status
    """
    rclpy.init(args=args)
    node = None
    try:
        node = node_class()
        rclpy.spin(node)
    except ParameterError as error:
        rclpy.logging.get_logger(node_class.__name__).fatal(str(error))
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        # On SIGINT rclpy shuts the context down while the executor may be
        # taking a message; that take then fails.  Only after shutdown has
        # begun is this a clean exit; any other RuntimeError is a real fault.
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
