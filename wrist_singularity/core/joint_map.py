"""
A robot's wrist joints, in the package's convention and the robot's.

The package's joints are ``(psi, theta, phi, alpha)`` (``docs/conventions.md``).
A robot names its joints as it likes, counts them from its own zero and may
turn some the other way.  A :class:`JointMap` says, for each of the
package's joints from the first, which robot joint it is, and how its angle
reads on the robot:

    robot_angle = direction * package_angle + offset
    robot_rate  = direction * package_rate

with ``direction`` +1 or -1 and ``offset`` in rad.  Three names describe a
3-axis wrist (``alpha`` stays 0 and is never commanded); four, a wrist with
the redundant joint.  Joints a robot has beyond the wrist are not the map's:
readers ignore them and writers give them zero rate.
"""

import math
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

from wrist_singularity.core.kinematics import JOINT_NAMES


def joint_map_problem(names: Sequence[str], offsets: Sequence[float],
                      directions: Sequence[int]) -> Optional[str]:
    """
    Return why a joint mapping is unusable, or None.

    :param names: the robot's names of the wrist joints, first to last
    :param offsets: one per name (rad)
    :param directions: one per name, +1 or -1
    :returns: the reason, or None
    """
    if len(names) not in (3, 4):
        return 'joint_names needs 3 names (a 3-axis wrist) or 4 (with the redundant joint)'
    if any(not name for name in names) or len(set(names)) != len(names):
        return 'joint_names needs distinct, non-empty names'
    if len(offsets) != len(names) or len(directions) != len(names):
        return (f'joint_offsets and joint_directions need one value per joint name '
                f'({len(names)})')
    if not all(math.isfinite(offset) for offset in offsets):
        return 'joint_offsets needs finite numbers'
    if any(direction not in (1, -1) for direction in directions):
        return 'joint_directions needs +1 or -1 for each joint'
    return None


class JointMap(NamedTuple):
    """
    Which robot joint each package joint is, and how its angle reads there.

    :param names: the robot's names, one per package joint from ``psi``
    :param offsets: added to the package's angle, after the direction (rad)
    :param directions: +1 or -1
    """

    names: tuple = JOINT_NAMES
    offsets: tuple = (0.0, 0.0, 0.0, 0.0)
    directions: tuple = (1, 1, 1, 1)

    @property
    def redundant(self) -> bool:
        """Say whether the wrist has the fourth, redundant joint."""
        return len(self.names) == 4

    @property
    def identity(self) -> bool:
        """Say whether the robot's angles and rates are the package's: no offset, none turned."""
        return all(offset == 0.0 for offset in self.offsets) and all(
            direction == 1 for direction in self.directions)

    def package_joints(self, robot_angles: Dict[str, float]) -> Tuple[float, ...]:
        """
        Return the package's four joints from the robot's angles by name.

        :param robot_angles: robot joint name to angle (rad); other joints are ignored
        :returns: ``(psi, theta, phi, alpha)``; alpha 0 on a 3-axis wrist
        :raises KeyError: naming a wrist joint the angles lack
        """
        return self.joints_from_robot([robot_angles[name] for name in self.names])

    def joints_from_robot(self, angles: Sequence[float]) -> Tuple[float, ...]:
        """
        Return the package's four joints from the robot's angles of the wrist joints.

        :param angles: one per name, in the order of :attr:`names` (rad)
        :returns: ``(psi, theta, phi, alpha)``; alpha 0 on a 3-axis wrist
        """
        joints = [direction * (angle - offset) for angle, offset, direction in
                  zip(angles, self.offsets, self.directions)]
        return tuple(joints + [0.0] * (len(JOINT_NAMES) - len(joints)))

    def robot_angles(self, joints: Sequence[float]) -> List[float]:
        """
        Return the robot's angles of the wrist joints, in the order of :attr:`names`.

        :param joints: the package's ``(psi, theta, phi, alpha)`` (rad)
        :returns: list, one per name
        """
        return [direction * float(joint) + offset for joint, offset, direction in
                zip(joints, self.offsets, self.directions)]

    def robot_rates(self, rates: Sequence[float]) -> List[float]:
        """
        Return the robot's rates of the wrist joints, in the order of :attr:`names`.

        :param rates: the package's joint rates (rad/s)
        :returns: list, one per name
        """
        return [direction * float(rate) for rate, direction in zip(rates, self.directions)]

    def package_rates(self, robot_rates: Dict[str, float]) -> Tuple[float, ...]:
        """
        Return the package's four joint rates from the robot's rates by name.

        A wrist joint the rates do not name stands still; other joints are ignored.

        :param robot_rates: robot joint name to rate (rad/s)
        :returns: ``(psi_dot, theta_dot, phi_dot, alpha_dot)``
        """
        return self.rates_from_robot([robot_rates.get(name, 0.0) for name in self.names])

    def rates_from_robot(self, rates: Sequence[float]) -> Tuple[float, ...]:
        """
        Return the package's four joint rates from the robot's rates of the wrist joints.

        :param rates: one per name, in the order of :attr:`names` (rad/s)
        :returns: ``(psi_dot, theta_dot, phi_dot, alpha_dot)``; alpha 0 on a 3-axis wrist
        """
        package = [direction * rate for rate, direction in zip(rates, self.directions)]
        return tuple(package + [0.0] * (len(JOINT_NAMES) - len(package)))

    def output(self, rates: Sequence[float], order: Sequence[str]) -> List[float]:
        """
        Return the robot's rates for a list of joints, zero for those not in the wrist.

        :param rates: the package's joint rates (rad/s)
        :param order: the robot joint names a velocity controller takes, in its order
        :returns: one rate per name in ``order``
        """
        by_name = dict(zip(self.names, self.robot_rates(rates)))
        return [by_name.get(name, 0.0) for name in order]
