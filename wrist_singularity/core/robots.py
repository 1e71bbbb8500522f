"""
The test robots shipped in the package: kinematic URDFs written from published figures.

Each file in ``wrist_singularity/robots/`` says in its first comment where its
numbers come from; ``test/core/test_arm.py`` checks each against them.
Conventions as in :mod:`~wrist_singularity.core.arm`.
"""

import math
from pathlib import Path
from typing import Dict, NamedTuple, Optional, Tuple
import xml.etree.ElementTree as ElementTree

FOLDER = Path(__file__).resolve().parents[1] / 'robots'


class Tool(NamedTuple):
    """
    A rigid tool fixed to a link: a fixed joint and the tool's tip link.

    :param parent: the link it is fixed to
    :param tip: the name of its tip link
    :param xyz: the tip's origin in the parent's frame (m)
    :param rpy: the tip frame's roll, pitch, yaw in the parent's frame (rad)
    """

    parent: str
    tip: str
    xyz: Tuple[float, float, float]
    rpy: Tuple[float, float, float]


class Robot(NamedTuple):
    """
    A shipped robot: its URDF file and the links its chain runs between.

    :param file: the URDF's file name in :data:`FOLDER`
    :param base_link: the chain's first link
    :param tip_link: its last link
    :param summary: what it stands for
    :param tool: a tool added to the URDF, or None
    """

    file: str
    base_link: str
    tip_link: str
    summary: str
    tool: Optional[Tool] = None


NECK_ANGLE = math.radians(30.0)
NECK_LENGTH = 0.12
TORCH = Tool('tool0', 'torch_tip', (NECK_LENGTH * math.sin(NECK_ANGLE), 0.0,
                                    NECK_LENGTH * math.cos(NECK_ANGLE)), (0.0, NECK_ANGLE, 0.0))
"""A welding torch's bent neck: its tip 0.12 m from the flange, its axis (z) 30 deg off the
flange's, as a torch neck is bent, so that the last joint does not turn the tool about it."""


ROBOTS: Dict[str, Robot] = {
    'ur5e': Robot('ur5e_class.urdf', 'base_link', 'tool0',
                  'UR5e-class, 6 joints, offset wrist'),
    'kr6': Robot('kr6_class.urdf', 'base_link', 'tool0',
                 'KUKA KR 6 R900-class, 6 joints, spherical wrist'),
    'iiwa14': Robot('iiwa14_class.urdf', 'base_link', 'tool0',
                    'KUKA LBR iiwa 14-class, 7 joints'),
    'ur5e_torch': Robot('ur5e_class.urdf', 'base_link', 'torch_tip',
                        'UR5e-class with a torch neck bent 30 deg, 0.12 m', TORCH),
}
"""The shipped robots by name."""


def robot_description(name: str) -> str:
    """
    Return a shipped robot's URDF.

    :param name: one of :data:`ROBOTS`
    :returns: the XML
    :raises ValueError: for an unknown name, listing the known ones
    """
    if name not in ROBOTS:
        raise ValueError(f"no shipped robot '{name}'; choose one of: " + ', '.join(ROBOTS))
    robot = ROBOTS[name]
    description = (FOLDER / robot.file).read_text()
    return description if robot.tool is None else with_tool(description, robot.tool)


def with_tool(description: str, tool: Tool) -> str:
    """
    Return a URDF with a tool fixed to one of its links.

    :param description: the URDF's XML
    :param tool: the tool
    :returns: the XML with the tool's link and fixed joint added
    """
    root = ElementTree.fromstring(description)
    ElementTree.SubElement(root, 'link', name=tool.tip)
    joint = ElementTree.SubElement(root, 'joint', name=f'{tool.parent}-{tool.tip}', type='fixed')
    ElementTree.SubElement(joint, 'parent', link=tool.parent)
    ElementTree.SubElement(joint, 'child', link=tool.tip)
    ElementTree.SubElement(joint, 'origin', xyz=' '.join(f'{v:.12g}' for v in tool.xyz),
                           rpy=' '.join(f'{v:.12g}' for v in tool.rpy))
    return ElementTree.tostring(root, encoding='unicode')
