"""A 4-axis policy: the pseudo-inverse moved along the null space, off its own singularity."""

import functools
import math
from typing import Tuple, Union

import numpy as np

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.limits import Bounds, peak_ratio
from wrist_singularity.core.policies.solution_line import (band, least_peak, on_line,
                                                           solution_line)
from wrist_singularity.core.policies.tolerance import LendsTolerance
from wrist_singularity.core.position_limits import PositionLimits
from wrist_singularity.core.singular import magnitude
from wrist_singularity.core.wrist import Wrist


class NullSpacePolicy(LendsTolerance, Policy):
    """
    4-axis wrist, the pseudo-inverse with null-space motion that climbs the 4-axis margin.

    The exact solutions of ``J q_dot = w`` form a line ``pinv(J) w + c n``
    (:func:`solution_line`); ``pinv`` takes ``c = 0``.  This policy moves
    along the line, which changes no hand rate, to climb the manipulability
    ``det(J J^T)`` of the 4-joint Jacobian (:func:`steering_measures`), the
    product of its squared singular values: it is zero exactly at the 4-axis
    wrist's own singularity, and smooth where the smallest singular value is
    not (climbing that greedily was tried first, and led into the
    singularity on 3 of 80 random paths; on an arm it takes
    ``orientation_tolerance`` where one is set, :class:`LendsTolerance`)::

        c = L * d(det(J J^T))/dc,  clipped to the band of c in which every joint
                                    rate stays within max(|w|, the largest pinv rate)
                                    and its own limit,

    ``L`` the largest joint-rate limit (so the gain follows the limits, not a
    tuned constant) and the slope taken by central differences of the
    joints ``PROBE`` along ``n`` (on an arm, exactly: :func:`steering_slope`).
    So it never asks more of a joint than the hand's own rate or what
    ``pinv`` asks at the same pose.  When no point of the line is within the
    limits, the band is widened to the point of least peak's and the time
    scaling follows.  On an arm, where the band would take the point far from
    the last step's rates for a sliver of time scaling, it stays near them
    (:meth:`_unless_a_jump`).  Like ``pinv`` it needs no formula of the wrist's own
    and runs on every axis sequence; the 3-axis margin ``cos(theta)`` plays
    no part, since the pseudo-inverse does not divide by it.  Cost: three
    3 x 4 Jacobians and one SVD per step (on an arm: one Jacobian, its
    derivative along ``n`` and one SVD).
    """

    name = 'nullspace'
    runs_on_arm = True
    keeps_path = True
    needs_redundant_joint = True
    PROBE = 1e-4
    """Central-difference step of the joints along the null direction (rad)."""

    def wanted_rates(self, joints: Vector, hand_rates: Vector, dt: float,
                     bounds: Bounds) -> np.ndarray:
        """
        Return the minimum-norm rates moved along the null space, before the limits.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s)
        :param bounds: the stops' rate range, from :meth:`position_bounds`, or None
        :returns: one rate per joint (rad/s)
        """
        wrist = self.chain
        line = solution_line(self.solver, joints, hand_rates)
        if self.solver.stopped:
            # a command mostly beyond the reach stops the chain, its null motion too
            return line.particular
        caps = self.limits.caps
        reach = max(magnitude(hand_rates), max(map(abs, line.particular.tolist())))
        relative = getattr(wrist, 'relative_steering', False)
        if bounds is not None:
            below, above = (np.asarray(side, dtype=float).tolist() for side in bounds)

        def allowed_within(highest):
            # the band of c whose rates lie within +-highest and within the stops' range
            lowest = [-top for top in highest]
            if bounds is not None:
                lowest = [max(a, b) for a, b in zip(lowest, below)]
                highest = [min(a, b) for a, b in zip(highest, above)]
            return band(line, lowest, highest)

        # on an arm the band is the rate limits: the hand's rate, in m/s and rad/s mixed, is no
        # bound of a joint's, and pinv's largest rate left no room to move along the line
        allowed = allowed_within(list(caps) if relative else [min(cap, reach) for cap in caps])
        if allowed is None:
            least = on_line(line, least_peak(line, caps))
            # no point within the limits: widen the band to the least peak's, which the time
            # scaling then brings back within them, and climb inside it as well; the stops'
            # range stays as it is. The least peak alone is one point of a flat bottom where
            # the joint at its limit does not move along the line (an iiwa's A4, which its
            # elbow's self-motion leaves still): retracting from a straight elbow it jumped
            # from c = 127 to -77 and back, A3 and A5 reversing at their rate limits in 26 of
            # the first 54 steps
            excess = peak_ratio(least, caps) * (1.0 + 1e-9)
            allowed = allowed_within([cap * excess for cap in caps])
            if allowed is None:
                return least
        slope, measure = steering_slope(wrist, self.limits.stops.limits,
                                        np.asarray(joints, dtype=float), line.null, self.PROBE)
        if relative:
            # the relative slope, times the largest joint rate the command needs: the null
            # motion is of the command's own size, whatever the measure's
            wanted = reach * slope / max(measure, MEASURE_FLOOR)
        else:
            wanted = max(caps) * slope
        c = min(allowed[1], max(allowed[0], wanted))
        if relative and c != wanted:
            c = self._unless_a_jump(line, c, max(caps) * dt / NULL_RAMP, allowed_within)
        change = self.settings.max_joint_accel * dt
        if change > 0.0:
            c = self._within_the_acceleration(line, c, change, allowed)
        return on_line(line, c)

    def _within_the_acceleration(self, line, c, change, allowed):
        """
        Return ``c`` moved no further along the line than the acceleration limit allows.

        The null motion makes no task rate, so keeping it within the limit costs the task
        nothing; chosen freely, it turned over each few steps at an iiwa's straight elbow,
        A3 and A5 reversing against each other, which the acceleration limit then braked
        while the retract waited. Within the rate limits' band still, where the two meet.
        """
        ramped = self._near_the_last(line, c, change / float(np.max(np.abs(line.null))))
        return min(allowed[1], max(allowed[0], ramped))

    def _near_the_last(self, line, c, largest_change):
        # c moved at most largest_change along the line from the point of the last step's rates
        nearest = float((np.asarray(self.limits.previous, dtype=float) - line.particular)
                        @ line.null)
        return min(nearest + largest_change, max(nearest - largest_change, c))

    def _unless_a_jump(self, line, c, largest_change, allowed_within):
        """
        Return ``c``, or where it is a jump for little, a point near the last step's rates.

        Where the band moved ``c`` from the steering's choice, it may lie far along the line from
        the rates commanded last step: a joint a hair over its limit that the null direction
        hardly moves took an iiwa's null motion, straight up, from -0.10 to -1.32 rad/s and back
        the next step, A1 and A7 jumping by 0.4-0.6 of their limits. Where the point within
        ``largest_change`` of the last step's rates (:data:`NULL_RAMP`) keeps every rate within
        :data:`SLIGHT_OVERSHOOT` of its limit (and within the stops' range), it is taken, and
        time scaling takes that sliver off instead.
        """
        if not any(self.limits.previous):
            return c  # from rest: no last motion to keep near
        ramped = self._near_the_last(line, c, largest_change)
        if ramped == c:
            return c
        slight = allowed_within([cap * (1.0 + SLIGHT_OVERSHOOT) for cap in self.limits.caps])
        return ramped if slight is not None and slight[0] <= ramped <= slight[1] else c


BOTH_SIDES = np.array([[1.0], [-1.0]])
"""Times the probe's step: the poses ahead and behind, one per row."""

NULL_RAMP = 0.1
"""On an arm, the time (s) in which the rates may move along the solution line by the largest rate
limit, where a jump of the line's point is left to time scaling (``SLIGHT_OVERSHOOT``)."""

SLIGHT_OVERSHOOT = 0.02
"""On an arm, a jump of the null motion is left to time scaling where it would keep the rates
within this share over their limits."""

MEASURE_FLOOR = 1e-12
"""A steering measure below this counts as this, for its relative slope."""

STOP_MARGIN = 0.1
"""Share of a joint's range, at each end, within which the steering measure falls to 0 at the
stop."""


def steering_slope(chain: Union[Wrist, Arm], stops: PositionLimits, joints: np.ndarray,
                   direction: np.ndarray, probe: float) -> Tuple[float, float]:
    """
    Return the steering measure's slope along a null direction, and the measure.

    On a chain that gives its task Jacobian's derivative (an arm), the slope
    is exact (:func:`exact_steering_slope`); on any other (a wrist) it is the
    central difference of :func:`steering_measures` at ``probe`` either side,
    and the measure their mean.

    :param chain: the chain
    :param stops: its :class:`~wrist_singularity.core.position_limits.PositionLimits`
    :param joints: the pose (rad)
    :param direction: the unit null direction
    :param probe: the central difference's step (rad)
    :returns: ``(d measure / dc, measure)``
    """
    if hasattr(chain, 'task_jacobian_derivative'):
        return exact_steering_slope(chain, stops, joints, direction)
    ahead, behind = steering_measures(chain, stops,
                                      joints + probe * direction * BOTH_SIDES).tolist()
    return (ahead - behind) / (2.0 * probe), 0.5 * (ahead + behind)


def exact_steering_slope(arm: Arm, stops: PositionLimits, joints: np.ndarray,
                         direction: np.ndarray) -> Tuple[float, float]:
    """
    Return the steering measure's exact slope along a direction, and the measure, on an arm.

    With ``J = U S V^T``, a singular value moves at ``u_i^T dJ v_i`` as the
    joints move along the direction (``dJ`` from
    :meth:`~wrist_singularity.core.arm.Arm.task_jacobian_derivative`), so
    ``d det(J J^T) = 2 det(J J^T) sum_i (u_i^T dJ v_i) / s_i``; a clearance
    changes at the direction's component over its fall's length, where it
    falls.  One Jacobian derivative instead of two Jacobians and their
    determinants, and exact where the difference was not: 1e-3 rad from an
    iiwa's straight elbow, where the measure is 3e-9 and its LU determinant
    has lost the last digits, a difference 1e-4 rad either side read 3.2
    times the slope.

    :param arm: the arm
    :param stops: its position limits
    :param joints: the pose (rad)
    :param direction: the direction (rad per unit of ``c``)
    :returns: ``(d measure / dc, measure)``
    """
    u, values, vt = arm.decomposition(joints)
    rows = len(values)
    motions = np.add.reduce((u.T @ arm.task_jacobian_derivative(joints, direction)) * vt[:rows],
                            axis=1)
    # Python floats from here: on six values numpy's calls cost more than their arithmetic
    manipulability, relative = 1.0, 0.0
    for value, motion in zip(values.tolist(), motions.tolist()):
        manipulability *= value * value
        relative += motion / value if value > 0.0 else 0.0
    # on the set the measure is 0, and so is its slope
    slope = 2.0 * manipulability * relative if manipulability > 0.0 else 0.0
    if not stops.any:
        return slope, manipulability
    clearance, falling = 1.0, []
    for angle, along, (lower, upper, _), fall in zip(
            joints.tolist(), np.asarray(direction, dtype=float).tolist(), stops.ends,
            _falls(stops.ends)):
        below, above = angle - lower, upper - angle
        if below >= fall and above >= fall:
            continue
        room, sense = (below, 1.0) if below <= above else (above, -1.0)
        if room <= 0.0:
            return 0.0, 0.0
        clearance *= room / fall
        falling.append((room, sense * along))
    # d(m c_1 ... c_k) = c_1 ... c_k (dm + m sum_i dc_i / c_i), c_i = room_i / fall_i
    return (clearance * (slope + manipulability * sum(along / room for room, along in falling)),
            manipulability * clearance)


@functools.lru_cache(maxsize=16)
def _falls(ends):
    # each joint's room to a stop within which its clearance falls; a continuous joint's
    # -inf, as it never falls
    return tuple(-math.inf if continuous else STOP_MARGIN * (upper - lower)
                 for lower, upper, continuous in ends)


def steering_measures(wrist: Wrist, stops: PositionLimits, poses: np.ndarray) -> np.ndarray:
    """
    Return what the null-space motion climbs at some poses: the manipulability, times clearances.

    A joint's clearance is 1 in the middle of its range and falls linearly to 0
    at a stop over the last :data:`STOP_MARGIN` of the range; a continuous
    joint's is 1.  Away from every stop the measure is the manipulability
    alone.

    :param wrist: the chain
    :param stops: its :class:`~wrist_singularity.core.position_limits.PositionLimits`
    :param poses: joint angles (rad), one pose per row
    :returns: one value per pose: 0 at the chain's own singularity and at a stop
    """
    # the manipulability det(J J^T), the squared singular values' product: the poses'
    # determinants in one call, since a probe's own call cost more than its arithmetic
    manipulabilities = np.linalg.det(np.array(
        [matrix @ matrix.T for matrix in (wrist.task_jacobian(pose) for pose in poses)]))
    if not stops.any:
        return manipulabilities
    # Python floats: on a few joints numpy's calls cost more than their arithmetic
    clearances = []
    for pose in np.asarray(poses, dtype=float).tolist():
        clearance = 1.0
        for angle, (lower, upper, continuous) in zip(pose, stops.ends):
            if not continuous:
                room = min(angle - lower, upper - angle)
                clearance *= max(min(room / (STOP_MARGIN * (upper - lower)), 1.0), 0.0)
        clearances.append(clearance)
    return manipulabilities * np.array(clearances)
