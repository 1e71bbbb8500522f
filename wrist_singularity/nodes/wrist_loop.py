"""
All three nodes in one process and one executor: the lowest-latency layout.

``ros2 run wrist_singularity wrist_loop [--executor events] --ros-args ...``
starts ``plant``, ``controller`` and ``command`` as the three executables
would, with the same names, topics, parameters and services; a params file
with a section per node name applies to each.  For simulated time pass
``-p simulated_time:=true -p use_sim_time:=true`` (the plant owns ``/clock``,
the others follow it).
"""

import sys

from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.entry import run
from wrist_singularity.nodes.plant_node import PlantNode


def main(args=None):
    """
    Run the plant, controller and command nodes in one executor.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run([PlantNode, ControllerNode, CommandNode], args,
               __doc__.split('\n\n')[0].strip())


if __name__ == '__main__':
    sys.exit(main())
