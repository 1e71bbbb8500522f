"""
Joint position limits: the stops a real joint has.

Conventions (``docs/conventions.md``): joints in rad, rates in rad/s.  The
limits are given flat, as a ROS parameter holds them: ``lower_0, upper_0,
lower_1, upper_1, ...`` in joint order (on the wrist ``psi, theta, phi,
alpha``).  A range of exactly a full turn (2 pi, the wrist's default ``-pi, pi``)
has no stops: the joint is continuous, as URDF calls it, and its angle is
wrapped into ``[-pi, pi)``.  Any other range has stops at both ends, a wider
one too (a UR's +-2 pi: its cables allow two turns, not endless ones); a
joint with stops is never wrapped.

The plant stops a joint at its limit (:meth:`PositionLimits.clamp`); the
policies keep the commanded rates within what lets every joint still stop
before its limit (:meth:`PositionLimits.rate_bounds`).  A joint already
beyond a limit may only move back inside.
"""

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.kinematics import JOINT_NAMES

FULL_TURN = 2.0 * math.pi

NO_LIMITS = (-math.pi, math.pi) * len(JOINT_NAMES)
"""The wrist's default: every joint continuous."""


def no_limits(count: int) -> Tuple[float, ...]:
    """
    Return flat limits that leave ``count`` joints continuous.

    :param count: number of joints
    :returns: ``2 * count`` floats
    """
    return (-math.pi, math.pi) * count


def limits_in_degrees(**stops: Tuple[float, float]) -> Tuple[float, ...]:
    """
    Return the wrist's flat limits from stops in degrees by joint name; other joints continuous.

    :param stops: ``joint=(lower_deg, upper_deg)``, e.g. ``psi=(60, 150)``
    :returns: 8 floats (rad), as the ``joint_position_limits`` parameter takes them
    :raises ValueError: for a name that is not a joint's
    """
    unknown = set(stops) - set(JOINT_NAMES)
    if unknown:
        raise ValueError(f'no joints named {sorted(unknown)}; the joints are {list(JOINT_NAMES)}')
    flat = []
    for name in JOINT_NAMES:
        pair = stops.get(name)
        flat += [math.radians(pair[0]), math.radians(pair[1])] if pair else [-math.pi, math.pi]
    return tuple(flat)


def limits_problem(flat: Sequence[float],
                   names: Sequence[str] = JOINT_NAMES) -> Optional[str]:
    """
    Return why a flat list of limits is unusable, or None.

    :param flat: ``lower_0, upper_0, ...``, two numbers per joint (rad)
    :param names: the joints' names, in order
    :returns: the reason, or None when good
    """
    if len(flat) != 2 * len(names):
        return (f'needs {2 * len(names)} numbers: lower and upper limit of '
                + ', '.join(names))
    if not all(math.isfinite(x) for x in flat):
        return 'needs finite numbers'
    for name, lower, upper in zip(names, flat[0::2], flat[1::2]):
        if not lower < upper:
            return f'needs the lower limit of {name} below its upper limit'
    return None


class PositionLimits:
    """
    Lower and upper stop of each joint.

    :param flat: ``lower_0, upper_0, ...`` (rad), see :func:`limits_problem`
    :param names: the joints' names, in order
    :raises ValueError: for unusable limits, with the reason
    """

    def __init__(self, flat: Sequence[float] = NO_LIMITS,
                 names: Sequence[str] = JOINT_NAMES):
        reason = limits_problem(flat, names)
        if reason:
            raise ValueError(f'joint position limits {reason}')
        self.names = tuple(names)
        self.lower = np.array(flat[0::2], dtype=float)
        self.upper = np.array(flat[1::2], dtype=float)
        self.continuous = np.isclose(self.upper - self.lower, FULL_TURN, rtol=0.0, atol=1e-9)
        self.any = not bool(np.all(self.continuous))
        self.any_continuous = bool(np.any(self.continuous))
        self.ends = tuple(zip(self.lower.tolist(), self.upper.tolist(),
                              self.continuous.tolist()))
        """Each joint's ``(lower, upper, continuous)`` in Python numbers, for a step's loops."""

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

    def clamp(self, joints: Vector, before: Optional[Vector] = None
              ) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the joints stopped at their limits, and which were stopped.

        A joint that was already beyond a stop before the step (limits set
        while it stood there) is not moved to the stop; it may move back
        inside, never farther out.

        :param joints: joint angles after a step (rad)
        :param before: the joint angles before the step, or None
        :returns: ``(joints, at_stop)``: numpy arrays, ``at_stop`` boolean
        """
        joints = np.asarray(joints, dtype=float)
        lower, upper = self.lower, self.upper
        if before is not None:
            before = np.asarray(before, dtype=float)
            lower, upper = np.minimum(lower, before), np.maximum(upper, before)
        clamped = np.where(self.continuous, joints, np.clip(joints, lower, upper))
        return clamped, clamped != joints

    def rate_bounds(self, joints: Vector, dt: float,
                    max_accel: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the range of rates each joint may take this step.

        Towards a stop a joint may move no farther than the stop in one step;
        with ``max_accel`` it must also be able to brake before it in steps of
        ``c = max_accel dt`` (:func:`braking_rate`).  Beyond a stop there is no
        room: the joint may only move back.

        :param joints: joint angles (rad)
        :param dt: step length (s)
        :param max_accel: the acceleration limit (rad/s^2); 0: none
        :returns: ``(low, high)``: numpy arrays, ``low <= 0 <= high``
        """
        joints = np.asarray(joints, dtype=float)[:len(self.lower)]
        room_up = np.maximum(self.upper - joints, 0.0)
        room_down = np.maximum(joints - self.lower, 0.0)
        high, low = room_up / dt, room_down / dt
        if max_accel > 0.0:
            high = np.minimum(high, braking_rate(room_up, dt, max_accel))
            low = np.minimum(low, braking_rate(room_down, dt, max_accel))
        if self.any_continuous:
            high = np.where(self.continuous, math.inf, high)
            low = np.where(self.continuous, math.inf, low)
        return -low, high


def braking_rate(room: np.ndarray, dt: float, max_accel: float) -> np.ndarray:
    """
    Return the fastest rate from which a joint can still stop within ``room``, step by step.

    Braking by ``c = max_accel dt`` a step from ``v``, the joint's rates are ``v, v - c, ...``
    down to the last one above 0, and it covers ``dt`` times their sum. With ``n`` whole
    steps of ``c`` below ``v`` (``n c <= v < (n + 1) c``), the sum is
    ``(n + 1) v - c n (n + 1) / 2``: within ``room / dt`` for ``n`` the largest with
    ``c n (n + 1) / 2 <= room / dt``. A joint at this rate, braked by ``c`` a step, is at it
    again each step, and stops at the stop. (The continuous ``sqrt(2 max_accel room)``
    left a KR 6's A4 at 0.08 rad/s a step from its stop, which took it to 0 in that step:
    16 rad/s^2 against 10.)

    :param room: each joint's distance to its stop (rad), at least 0; infinite: no stop
    :param dt: step length (s)
    :param max_accel: the acceleration limit (rad/s^2), above 0
    :returns: rad/s, one per joint
    """
    change = max_accel * dt
    budget = np.where(np.isfinite(room), room, 0.0) / dt
    steps = np.floor(0.5 * (np.sqrt(1.0 + 8.0 * budget / change) - 1.0))
    rate = (budget + 0.5 * change * steps * (steps + 1.0)) / (steps + 1.0)
    # no stop on that side: no bound
    return np.where(np.isfinite(room), rate, math.inf)


def position_scale(rates: Vector, low: Vector, high: Vector) -> Tuple[float, Optional[int]]:
    """
    Return the largest ``s`` in ``[0, 1]`` that keeps ``s rates`` within bounds, and the joint.

    :param rates: joint rates (rad/s)
    :param low: lowest rate of each joint (rad/s), ``<= 0``
    :param high: highest rate of each joint (rad/s), ``>= 0``
    :returns: ``(s, index)``, ``index`` the joint that set ``s < 1`` or None
    """
    scale, index = 1.0, None
    # Python floats: indexing numpy arrays one joint at a time costs more than the sums
    low, high = np.asarray(low, dtype=float).tolist(), np.asarray(high, dtype=float).tolist()
    for i, rate in enumerate(rates):
        bound = high[i] if rate > 0.0 else low[i]
        if rate != 0.0 and abs(rate) > abs(bound):
            joint_scale = abs(bound) / abs(rate)
            if joint_scale < scale:
                scale, index = joint_scale, i
    return scale, index
