"""
The 4-axis wrist's policies that choose the fourth joint's rate and solve eq. 6 for the rest.

Conventions as in :mod:`~wrist_singularity.core.policies.settings`.  A
policy of this kind picks ``alpha_dot`` (:meth:`FourthJointPolicy.alpha_rate`);
eq. 6 then gives the other three joints' rates, one point of the line of
exact solutions (:mod:`~wrist_singularity.core.policies.solution_line`).
When that point breaks a rate limit, the guard on time
(:meth:`FourthJointPolicy.kept_on_time`) takes the nearest point of the line
within the limits instead, so the wrist keeps the path and the time; only
when no point is within the limits does time scaling follow.  Within a few
bands of the 3-axis singular set, where eq. 6 is ill-conditioned and on the
set cannot give the lost direction at all, the line's point nearest the
policy's choice is taken always.
"""

from typing import Optional

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.limits import Bounds, peak_ratio
from wrist_singularity.core.policies.settings import PolicyStep
from wrist_singularity.core.policies.solution_line import (band, least_peak, on_line,
                                                           solution_line)
from wrist_singularity.core.singular import still

ALPHA = 3
"""Index of the fourth joint, ``alpha``."""

BLEND_REACH = 4.0
"""Within this many ``singular_band`` of the 3-axis singular set (with no joint stops set) the
line's point is blended into the minimum-norm one.  Wider than the band: at the rate limit and
30 Hz a joint crosses the band (0.86 deg of a proper-Euler pole) in one step, which the blend
could not smooth."""

ALPHA_DAMPING = 0.005
"""Where the solution line's ``alpha`` component is much smaller than this, the guard on time
takes the line's point nearest the minimum-norm one rather than the policy's ``alpha_dot``."""


class FourthJointPolicy(Policy):
    """A 4-axis policy of eq. 6 with a fourth-joint rate of its choosing, and the guard on time."""

    needs_redundant_joint = True
    keeps_path = True

    def alpha_rate(self, joints: Vector, hand_rates: Vector, dt: float,
                   bounds: Bounds) -> float:
        """
        Return the fourth joint's rate for this step.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s)
        :param bounds: the stops' range of rates, or None
        :returns: ``alpha_dot`` (rad/s)
        """
        raise NotImplementedError

    def guarded(self, rates: Vector) -> None:
        """
        Take note of the rates the guard on time chose (the gradient policy climbs from them).

        :param rates: the rates after the guard (rad/s)
        """

    def rates_for(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return eq. 6's joint rates with the policy's fourth-joint rate, guarded and limited.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s)
        :returns: a :class:`~wrist_singularity.core.policies.settings.PolicyStep`
        """
        bounds = self.position_bounds(joints, dt)
        alpha_rate = self.alpha_within_limits(self.alpha_rate(joints, hand_rates, dt, bounds),
                                              bounds)
        rates = self.chain.joint_rates(joints, hand_rates, alpha_rate)
        margin, band = self.chain.least_singular_value(joints), self.settings.singular_band
        # with stops set the line's point would ignore them: only the band itself, there
        near = margin < band or (bounds is None and margin < BLEND_REACH * band)
        blend = min(1.0, margin / (BLEND_REACH * band)) ** 2 if near else None
        if near or self.may_break_limits(rates, bounds):
            rates = self.kept_on_time(joints, hand_rates, rates, alpha_rate, blend)
            self.guarded(rates)
        return self.limited(rates, dt, bounds, joints, hand_rates)

    def may_break_limits(self, rates: Vector, bounds: Bounds) -> bool:
        """
        Say, cheaply, whether :meth:`kept_on_time` may have to act on a step's rates.

        With stops set the guard stays off: the policy's own hand-over to the
        other joints, then the time scaling, keep the wrist on the path as it
        halts.

        :param rates: the policy's rates (rad/s)
        :param bounds: the stops' rate range, or None
        :returns: False when the rates are within one common limit, or stops are set
        """
        limit = self.rate_limits
        return bounds is None and (not isinstance(limit, float)
                                   or max(map(abs, rates)) > limit)

    def kept_on_time(self, joints: Vector, hand_rates: Vector, rates: Vector,
                     alpha_rate: float, blend: Optional[float] = None) -> Vector:
        """
        Return rates that need no time scaling, when the policy's own do: the guard on time.

        The nearest point of the line of exact solutions within the limits
        gives the same hand rates.  When no point is within the limits, the
        point of least peak is taken, and the time scaling follows.  Parked on
        the 3-axis singularity the fourth joint's rate is fixed by the lost
        direction, and the point nearest the minimum-norm one is taken.

        :param joints: measured joints (rad)
        :param hand_rates: commanded hand rates (rad/s)
        :param rates: the policy's rates, eq. 6 with its ``alpha_rate``
        :param alpha_rate: the fourth joint's rate the policy chose (rad/s)
        :param blend: within :data:`BLEND_REACH` bands of the 3-axis singular set, the share
            of the policy's own point kept against the minimum-norm one, ``(sigma / reach)^2``:
            the line's point is then taken even when the policy's own rates are within the
            limits; None farther out
        :returns: the rates to limit
        """
        if blend is None and peak_ratio(rates, self.rate_limits) <= 1.0:
            return rates  # per-joint limits, which the cheap check leaves to this one
        caps = self.limits.caps
        line = solution_line(self.solver, joints, hand_rates)
        allowed = band(line, [-cap for cap in caps], list(caps))
        if allowed is None:
            return on_line(line, least_peak(line, caps))
        if self.solver.last is not None and self.solver.last.escape is not None:
            # the solve turns the joints off a singular set: alpha's rate is the escape's
            return on_line(line, min(allowed[1], max(allowed[0], 0.0)))
        along = float(line.null[ALPHA])
        # damped: where the line hardly moves alpha (on a proper-Euler wrist's 3-axis singular
        # set it does not at all) the choice of alpha cannot be had, and the point nearest the
        # minimum-norm one is taken, continuously, instead of an end of the band that flips
        # with the sign of a tiny component
        wanted = ((alpha_rate - float(line.particular[ALPHA])) * along
                  / (along * along + ALPHA_DAMPING ** 2))
        if blend is not None:
            # the line's point for a fixed alpha swings psi and phi through 1/margin as the
            # wrist crosses the set; the minimum-norm point does not: blend into it
            wanted *= blend
        return on_line(line, min(allowed[1], max(allowed[0], wanted)))

    @staticmethod
    def alpha_within_limits(alpha_rate: float, bounds: Optional[Bounds]) -> float:
        """
        Return the fourth joint's rate cut to what its stops allow.

        The other joints then take over the rest of the hand's motion through
        eq. 6, so a fourth joint at its stop does not halt the wrist.

        :param alpha_rate: the wanted fourth-joint rate (rad/s)
        :param bounds: the stops' rate range, or None
        :returns: the rate (rad/s)
        """
        if bounds is None:
            return alpha_rate
        low, high = bounds
        return min(float(high[ALPHA]), max(float(low[ALPHA]), alpha_rate))


def stopped(hand_rates: Vector) -> bool:
    """
    Say whether no hand rate is commanded, so the fourth joint rests as well.

    :param hand_rates: commanded ``(p, q, r)`` (rad/s)
    :returns: True when they count as no command (below
        :data:`~wrist_singularity.core.singular.MIN_TASK_RATE`)
    """
    return still(hand_rates)
