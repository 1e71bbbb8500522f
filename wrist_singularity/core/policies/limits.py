"""
The limits a limiting policy keeps, as pieces applied one after the other.

Conventions as in :mod:`~wrist_singularity.core.policies.settings`.  Each
piece takes joint rates (rad/s) and returns them within its limit, with the
common factor it scaled them by; one common factor keeps the rates'
direction, and with it the commanded path:

1. :class:`RateScaling`: the paper's time scaling to each joint's rate limit;
2. :class:`~wrist_singularity.core.singular.SingularStop`: a further common
   factor so that a step near a singular set does not jump across it and back;
3. :class:`PositionStops`: a further common factor so that every joint can
   still stop before its stop (the wrist halts on the path instead of
   leaving it);
4. :class:`AccelerationLimit`: with ``max_joint_accel``, a further common
   factor so that no rate changes by more than ``max_joint_accel * dt``;
   where none can (the direction itself must turn faster, as at a corner or
   when stopping), the last rates are braked along their own direction, or
   on an arm, the rates within the limit whose task rates are nearest the
   wanted ones' are taken (:func:`nearest_within`).

:class:`Limits` is the four in that order, as every limiting policy uses them.
"""

import math
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from wrist_singularity.core.checks import finite_values, positive_number
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.settings import PolicySettings, PolicyStep
from wrist_singularity.core.position_limits import position_scale, PositionLimits
from wrist_singularity.core.singular import SingularStop

RateLimit = Union[float, Sequence[float]]
"""A rate limit (rad/s): one for every joint, or one per joint."""

Bounds = Optional[Tuple[np.ndarray, np.ndarray]]
"""The stops' range of rates this step, ``(low, high)``, or None with no stops."""


def scale_to_limit(rates: Vector, max_rate: RateLimit,
                   limits_checked: bool = False) -> Tuple[Tuple[float, ...], float]:
    """
    Divide all rates by the same ratio so that none exceeds its limit.

    This is the paper's time scaling: the direction of the joint-rate vector,
    and with it the hand's path, is kept; only its speed drops.

    :param rates: joint rates (rad/s), a sequence of floats
    :param max_rate: the largest allowed magnitude (rad/s), positive: one
        for every joint, or a sequence of one per joint
    :param limits_checked: the limits were checked already (a pipeline's, at its start)
    :returns: ``(scaled_rates, scale)``: a tuple of floats, and ``scale`` in ``(0, 1]``
    :raises ValueError: for a non-finite rate or a limit that is not above 0
    """
    floats = (rates.astype(float).tolist() if isinstance(rates, np.ndarray)
              else [float(rate) for rate in rates])
    finite_values('rates', floats)
    if not limits_checked:
        for limit in ([max_rate] if isinstance(max_rate, (int, float)) else max_rate):
            positive_number('max_rate', limit)
    if not isinstance(max_rate, (int, float)):
        scale = min([limit / abs(rate) for rate, limit in zip(floats, max_rate)
                     if abs(rate) > limit], default=1.0)
        if scale == 1.0:
            return tuple(floats), 1.0
        return tuple([rate * scale for rate in floats]), scale
    peak = max(map(abs, floats))
    if peak <= max_rate:
        return tuple(floats), 1.0
    scale = max_rate / peak
    return tuple([rate * scale for rate in floats]), scale


def peak_ratio(rates: Vector, max_rate: RateLimit) -> float:
    """
    Return the largest ratio of a joint's rate to its limit.

    :param rates: joint rates (rad/s)
    :param max_rate: one limit for all (rad/s), or a sequence of one per joint
    :returns: ``max |rate_i| / limit_i``; above 1, a limit is exceeded
    """
    if isinstance(max_rate, (int, float)):
        return max(abs(float(rate)) for rate in rates) / max_rate
    return max(abs(float(rate)) / limit for rate, limit in zip(rates, max_rate))


def acceleration_scale(rates: Vector, previous: Vector,
                       max_change: float) -> Optional[float]:
    """
    Return the largest ``s`` in ``[0, 1]`` with ``|s rates_i - previous_i| <= max_change``.

    Scaling all rates by one ``s`` keeps their direction, and so the path;
    this extends the paper's time scaling to an acceleration limit.

    :param rates: the rates wanted this step (rad/s)
    :param previous: the rates commanded last step (rad/s)
    :param max_change: the largest change of any rate in one step (rad/s)
    :returns: ``s``, or None when no ``s`` meets the limit on every joint
    """
    low, high = 0.0, 1.0
    # Python floats: a rate so small that the division overflows gives inf without a warning
    for wanted, before in zip(map(float, rates), map(float, previous)):
        if wanted == 0.0:
            if abs(before) > max_change:
                return None
            continue
        a, b = (before - max_change) / wanted, (before + max_change) / wanted
        low, high = max(low, min(a, b)), min(high, max(a, b))
        if low > high:
            return None
    return high


def rate_caps(settings: PolicySettings, count: int) -> Tuple[float, ...]:
    """
    Return each joint's rate limit: its own, or ``max_joint_rate`` if smaller.

    :param settings: a :class:`PolicySettings`
    :param count: number of joints
    :returns: ``count`` limits (rad/s), first joint first
    """
    own = list(settings.joint_rate_limits[:count]) + [math.inf] * count
    return tuple(min(float(limit), settings.max_joint_rate) for limit in own[:count])


class RateScaling:
    """
    The paper's time scaling: one common factor brings every joint within its rate limit.

    :param caps: each joint's rate limit (rad/s)
    """

    def __init__(self, caps: Sequence[float]):
        self.caps = tuple(caps)
        for cap in self.caps:
            positive_number('max_rate', cap)
        # one number when all agree: the rollouts of the gradient policy run faster
        self.limit: RateLimit = (self.caps[0] if all(cap == self.caps[0] for cap in self.caps)
                                 else self.caps)

    def apply(self, rates: Vector) -> Tuple[Tuple[float, ...], float]:
        """
        Return the rates scaled within the limits, and the factor.

        :param rates: joint rates (rad/s)
        :returns: ``(rates, scale)``
        """
        return scale_to_limit(rates, self.limit, limits_checked=True)


class PositionStops:
    """
    The joints' stops: a common factor so that every joint can still stop before its stop.

    :param limits: the joints' :class:`~wrist_singularity.core.position_limits.PositionLimits`
    :param max_accel: the acceleration limit (rad/s^2) a joint must brake with; 0: none
    """

    def __init__(self, limits: PositionLimits, max_accel: float = 0.0):
        self.limits = limits
        self.max_accel = max_accel

    def bounds(self, joints: Vector, dt: float) -> Bounds:
        """
        Return the range of rates the stops allow this step, or None when no joint has stops.

        :param joints: measured joints (rad)
        :param dt: the control period (s)
        :returns: ``(low, high)`` from
            :meth:`~wrist_singularity.core.position_limits.PositionLimits.rate_bounds`
        """
        if not self.limits.any:
            return None
        return self.limits.rate_bounds(joints, dt, self.max_accel)

    @staticmethod
    def apply(rates: Vector, bounds: Bounds) -> Tuple[Tuple[float, ...], float, Optional[int]]:
        """
        Return the rates scaled within the bounds, the factor and the joint that set it.

        :param rates: joint rates (rad/s)
        :param bounds: from :meth:`bounds`
        :returns: ``(rates, scale, index or None)``
        """
        rates = tuple(rates)
        if bounds is None:
            return rates, 1.0, None
        scale, index = position_scale(rates, *bounds)
        if index is None:
            return rates, 1.0, None
        return tuple(rate * scale for rate in rates), scale, index


class AccelerationLimit:
    """
    A common factor so that no rate changes by more than ``max_accel * dt`` in one step.

    :param max_accel: the limit (rad/s^2); 0: none
    """

    def __init__(self, max_accel: float):
        self.max_accel = max_accel

    def apply(self, rates: Vector, previous: Vector, dt: float,
              bounds: Bounds) -> Tuple[Tuple[float, ...], float, bool]:
        """
        Return the rates within the limit, the factor, and whether their direction was kept.

        When no common factor can meet the limit, the previous rates are
        braked along their own direction by the allowed change (within the
        stops' bounds), and the direction is not kept.

        :param rates: the rates wanted this step (rad/s)
        :param previous: the rates commanded last step (rad/s)
        :param dt: the control period (s)
        :param bounds: the stops' range, or None
        :returns: ``(rates, scale, kept)``
        """
        rates = tuple(rates)
        max_change = self.max_accel * dt
        if max_change <= 0.0:
            return rates, 1.0, True
        extra = acceleration_scale(rates, previous, max_change)
        if extra is not None:
            return tuple(rate * extra for rate in rates), extra, True
        brake = max(0.0, 1.0 - max_change / max(map(abs, previous)))
        braked = tuple(rate * brake for rate in previous)
        if bounds is not None:
            braked = tuple(np.clip(braked, *bounds).tolist())
        return braked, 1.0, False


TIP_WEIGHT = 10.0
"""In :func:`nearest_within`, what a tip velocity (m/s) weighs against the tool's angular velocity
(rad/s): the tool turning about a point 0.1 m away, so that the tip's path comes first."""

NEAREST_DAMPING = 1e-6
"""In :func:`nearest_within`, the weight of the rates' own distance from the wanted rates, which
settles the directions the task rates hardly see (near a singular set)."""


def nearest_within(task_jacobian: np.ndarray, wanted: Vector, low: np.ndarray,
                   high: np.ndarray) -> Optional[Tuple[float, ...]]:
    """
    Return the rates within ``[low, high]`` whose task rates are nearest the wanted rates'.

    A small QP (proxsuite's dense solver, box constraints only): the linear rows
    weighted by :data:`TIP_WEIGHT`, plus :data:`NEAREST_DAMPING` times the rates'
    own distance from the wanted ones.  Near a wrist singularity the wrist joints'
    turn against each other makes hardly any task rate; braked along with every
    other joint, as the common brake does, it held the whole arm back: a
    UR5e-class arm's near misses under ``tolerance`` were 0.37-0.69 s late, the
    tip 11-15 mm off its path (now on time, within 0.3 mm).

    :param task_jacobian: the arm's task Jacobian at the measured joints (linear rows first)
    :param wanted: the rates the limits before this one left (rad/s)
    :param low: each joint's lowest rate this step (rad/s)
    :param high: each joint's highest rate this step (rad/s), at least ``low``
    :returns: the rates, or None where the solver gives no answer
    """
    from proxsuite import proxqp
    weighted = np.array(task_jacobian, dtype=float)
    weighted[:3] *= TIP_WEIGHT
    count = weighted.shape[1]
    hessian = weighted.T @ weighted + NEAREST_DAMPING * np.eye(count)
    gradient = -hessian @ np.asarray(wanted, dtype=float)
    solver = proxqp.dense.QP(count, 0, 0, True)
    solver.settings.verbose = False
    solver.settings.eps_abs = 1e-9
    solver.init(hessian, gradient, None, None, None, None, None, low, high)
    solver.solve()
    if solver.results.info.status != proxqp.QPSolverOutput.PROXQP_SOLVED:
        return None
    # exactly within the box: the solver's answer lies within its accuracy of it
    return tuple(np.clip(solver.results.x, low, high).tolist())


class Limits:
    """
    The limiting policies' pipeline: time scaling, the stops, the acceleration limit.

    It keeps the rates it commanded last, which the acceleration limit
    changes from; :meth:`reset` sets them to zero.

    :param settings: the :class:`PolicySettings` (rates, stops, acceleration, the chain)
    :param names: the joints' names, in order
    :param driven: the joints the policy turns, by index, for the singular stop
    """

    def __init__(self, settings: PolicySettings, names: Sequence[str], driven: Sequence[int]):
        self.names = tuple(names)
        self.singular = SingularStop(settings.chain, driven, settings.singular_band)
        self.rate = RateScaling(rate_caps(settings, len(self.names)))
        self.stops = PositionStops(PositionLimits(settings.joint_position_limits, self.names),
                                   settings.max_joint_accel)
        self.acceleration = AccelerationLimit(settings.max_joint_accel)
        # an arm's task Jacobian, for the rates nearest the wanted ones where no common factor
        # meets the acceleration limit
        self._task_jacobian = (settings.chain.task_jacobian
                               if getattr(settings.chain, 'bounded_task', False) else None)
        self.still = (0.0,) * len(self.names)
        self.previous = self.still
        self.pose: Optional[np.ndarray] = None
        """The step's measured joints (rad), set by the policy under an acceleration limit: where
        it is set on an arm, :func:`nearest_within` replaces the brake."""

    @property
    def rate_limit(self) -> RateLimit:
        """Return the rate limit (rad/s): one number when every joint has the same."""
        return self.rate.limit

    @property
    def caps(self) -> Tuple[float, ...]:
        """Return each joint's rate limit (rad/s)."""
        return self.rate.caps

    def reset(self) -> None:
        """Count the last rates commanded as zero."""
        self.previous = self.still

    def _nearest(self, wanted, joints, dt, bounds):
        # the rates the acceleration limit allows from the last ones, within the rate limits
        # and the stops' range; where those exclude each other, the brake stands
        change = self.acceleration.max_accel * dt
        previous = np.asarray(self.previous, dtype=float)
        caps = np.asarray(self.caps, dtype=float)
        low = np.maximum(previous - change, -caps)
        high = np.minimum(previous + change, caps)
        if bounds is not None:
            low, high = np.maximum(low, bounds[0]), np.minimum(high, bounds[1])
        if np.any(low > high):
            return None
        return nearest_within(self._task_jacobian(joints), wanted, low, high)

    def reachable(self, dt: float) -> Tuple[float, ...]:
        """
        Return each joint's largest rate this step: its limit, or what the acceleration allows.

        With ``max_joint_accel`` a joint reaches at most its last rate's size plus the change
        allowed in a step (the size only in the last rate's own sense; the acceleration limit,
        applied last, keeps the other).

        :param dt: the control period (s)
        :returns: one rate per joint (rad/s), above 0
        """
        change = self.acceleration.max_accel * dt
        if change <= 0.0:
            return self.caps
        return tuple(min(cap, abs(rate) + change) for cap, rate in zip(self.caps, self.previous))

    def bounds(self, joints: Vector, dt: float) -> Bounds:
        """
        Return the stops' range of rates this step, or None with no stops.

        :param joints: measured joints (rad)
        :param dt: the control period (s)
        :returns: see :meth:`PositionStops.bounds`
        """
        return self.stops.bounds(joints, dt)

    def apply(self, rates: Vector, dt: float, bounds: Bounds = None, joints: Vector = None,
              task_rates: Vector = None) -> PolicyStep:
        """
        Return the rates through the four limits, as this step's result.

        :param rates: the wanted joint rates (rad/s)
        :param dt: the control period (s)
        :param bounds: the stops' range, from :meth:`bounds`
        :param joints: the measured joints (rad), for the singular stop; None: no stop
        :param task_rates: the command, for the singular stop
        :returns: a :class:`~wrist_singularity.core.policies.settings.PolicyStep`
        """
        rates, scale = self.rate.apply(rates)
        if joints is not None:
            rates, singular_scale = self.singular.apply(rates, joints, task_rates, dt,
                                                        scale < 1.0)
            scale *= singular_scale
        rates, stop_scale, index = self.stops.apply(rates, bounds)
        wanted = rates
        rates, accel_scale, kept = self.acceleration.apply(rates, self.previous, dt, bounds)
        if (not kept and self._task_jacobian is not None and self.pose is not None
                and any(wanted)):
            # a stop (a zero command, a stale one) keeps the brake: every joint ramps down
            # together, the tip slowing along the way it went
            rates = self._nearest(wanted, self.pose, dt, bounds) or rates
        self.previous = rates
        scale *= stop_scale * (accel_scale if kept else 1.0)
        return PolicyStep(rates, scale, kept, '' if index is None else self.names[index])
