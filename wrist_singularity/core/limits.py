"""
Joint position limits of the wrist: the stops a real wrist has.

Conventions as in :mod:`wrist_singularity.core.kinematics`: joints ``(psi, theta,
phi, alpha)`` in rad, rates in rad/s.  The limits are given flat, as a ROS
parameter holds them: ``lower_psi, upper_psi, lower_theta, upper_theta, ...``
in joint order.  A range of a full turn (2 pi) or more has no stops: the
joint is continuous, as URDF calls it, and its angle is wrapped into
``[-pi, pi)``; a joint with stops is never wrapped.

The plant stops a joint at its limit (:meth:`PositionLimits.clamp`); the
controller keeps the commanded rates within what lets every joint still stop
before its limit (:meth:`PositionLimits.rate_bounds`).
"""

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.kinematics import JOINT_NAMES

FULL_TURN = 2.0 * math.pi

NO_LIMITS = (-math.pi, math.pi) * 4
"""The default: every joint continuous."""


def limits_in_degrees(**stops: Tuple[float, float]) -> Tuple[float, ...]:
    """
    Return flat limits from stops given in degrees by joint name; other joints are continuous.

    :param stops: ``joint=(lower_deg, upper_deg)``, e.g. ``psi=(60, 150)``
    :returns: 8 floats (rad), as the ``joint_position_limits`` parameter takes them
    :raises ValueError: for a name that is not a joint's
    """
    unknown = set(stops) - set(JOINT_NAMES)
    if unknown:
        raise ValueError(f'no joints named {sorted(unknown)}; the joints are {list(JOINT_NAMES)}')
    flat = []
    for name, free in zip(JOINT_NAMES, zip(NO_LIMITS[0::2], NO_LIMITS[1::2])):
        pair = stops.get(name)
        flat += [math.radians(pair[0]), math.radians(pair[1])] if pair else list(free)
    return tuple(flat)


def limits_problem(flat: Sequence[float]) -> Optional[str]:
    """
    Return why a flat list of limits is unusable, or None.

    :param flat: ``lower_psi, upper_psi, ...``, 8 numbers (rad)
    :returns: the reason, or None when good
    """
    if len(flat) != 8:
        return 'needs 8 numbers: lower and upper limit of psi, theta, phi, alpha'
    if not all(math.isfinite(x) for x in flat):
        return 'needs finite numbers'
    for name, lower, upper in zip(('psi', 'theta', 'phi', 'alpha'), flat[0::2], flat[1::2]):
        if not lower < upper:
            return f'needs the lower limit of {name} below its upper limit'
    return None


class PositionLimits:
    """
    Lower and upper stop of each joint.

    :param flat: ``lower_psi, upper_psi, ...`` (rad), see :func:`limits_problem`
    :raises ValueError: for unusable limits, with the reason
    """

    def __init__(self, flat: Sequence[float] = NO_LIMITS):
        reason = limits_problem(flat)
        if reason:
            raise ValueError(f'joint position limits {reason}')
        self.lower = np.array(flat[0::2], dtype=float)
        self.upper = np.array(flat[1::2], dtype=float)
        self.continuous = self.upper - self.lower >= FULL_TURN
        self.any = not bool(np.all(self.continuous))

    def outside(self, joints: Vector) -> Optional[int]:
        """
        Return the index of the first joint outside its limits, or None.

        :param joints: joint angles (rad)
        :returns: index or None
        """
        for i, angle in enumerate(joints):
            if not self.continuous[i] and not self.lower[i] <= angle <= self.upper[i]:
                return i
        return None

    def clamp(self, joints: Vector) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the joints stopped at their limits, and which were stopped.

        :param joints: joint angles after a step (rad)
        :returns: ``(joints, at_stop)``: numpy arrays, ``at_stop`` boolean
        """
        joints = np.asarray(joints, dtype=float)
        clamped = np.where(self.continuous, joints, np.clip(joints, self.lower, self.upper))
        return clamped, clamped != joints

    def rate_bounds(self, joints: Vector, dt: float,
                    max_accel: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the range of rates each joint may take this step.

        Towards a stop a joint may move no farther than the stop in one step;
        with ``max_accel`` it must also be able to brake before it, so its
        speed is at most ``sqrt(2 max_accel room)``.

        :param joints: joint angles (rad)
        :param dt: step length (s)
        :param max_accel: the acceleration limit (rad/s^2); 0: none
        :returns: ``(low, high)``: numpy arrays, ``low <= 0 <= high``
        """
        joints = np.asarray(joints, dtype=float)[:4]
        room_up = np.maximum(self.upper - joints, 0.0)
        room_down = np.maximum(joints - self.lower, 0.0)
        high, low = room_up / dt, room_down / dt
        if max_accel > 0.0:
            high = np.minimum(high, np.sqrt(2.0 * max_accel * room_up))
            low = np.minimum(low, np.sqrt(2.0 * max_accel * room_down))
        high = np.where(self.continuous, math.inf, high)
        low = np.where(self.continuous, math.inf, low)
        return -low, high


def position_scale(rates: Vector, low: Vector, high: Vector) -> Tuple[float, Optional[int]]:
    """
    Return the largest ``s`` in ``[0, 1]`` that keeps ``s rates`` within bounds, and the joint.

    :param rates: joint rates (rad/s)
    :param low: lowest rate of each joint (rad/s), ``<= 0``
    :param high: highest rate of each joint (rad/s), ``>= 0``
    :returns: ``(s, index)``, ``index`` the joint that set ``s < 1`` or None
    """
    scale, index = 1.0, None
    for i, rate in enumerate(rates):
        bound = high[i] if rate > 0.0 else low[i]
        if rate != 0.0 and abs(rate) > abs(bound):
            joint_scale = abs(bound) / abs(rate)
            if joint_scale < scale:
                scale, index = joint_scale, i
    return scale, index
