"""
The test robots shipped in the package: kinematic URDFs written from published figures.

Each file in ``wrist_singularity/robots/`` says in its first comment where its
numbers come from; ``test/core/test_arm.py`` checks each against them.
Conventions as in :mod:`~wrist_singularity.core.arm`.
"""

from pathlib import Path
from typing import Dict, NamedTuple

FOLDER = Path(__file__).resolve().parents[1] / 'robots'


class Robot(NamedTuple):
    """
    A shipped robot: its URDF file and the links its chain runs between.

    :param file: the URDF's file name in :data:`FOLDER`
    :param base_link: the chain's first link
    :param tip_link: its last link
    :param summary: what it stands for
    """

    file: str
    base_link: str
    tip_link: str
    summary: str


ROBOTS: Dict[str, Robot] = {
    'ur5e': Robot('ur5e_class.urdf', 'base_link', 'tool0',
                  'UR5e-class, 6 joints, offset wrist'),
    'kr6': Robot('kr6_class.urdf', 'base_link', 'tool0',
                 'KUKA KR 6 R900-class, 6 joints, spherical wrist'),
    'iiwa14': Robot('iiwa14_class.urdf', 'base_link', 'tool0',
                    'KUKA LBR iiwa 14-class, 7 joints'),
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
    return (FOLDER / ROBOTS[name].file).read_text()
