"""
Policies that turn commanded hand rates into joint rates.

Conventions as in :mod:`wrist_singularity.core.kinematics`: joint vectors are
``(psi, theta, phi, alpha)`` in rad and rad/s, hand rates ``(p, q, r)`` in
the hand frame in rad/s.  The 3-axis policies hold ``alpha`` where it is
(``alpha_dot = 0``) and use it as a fixed offset of the hand.

Every policy is one class with a ``name`` and a :meth:`Policy.step`; the
registry :data:`POLICIES` maps the ``policy`` parameter's values to them, so
a new policy is one new class added there.  A step never returns a
non-finite number for finite inputs; at ``theta = +-90 deg`` the raw policy
returns rates bounded only by :data:`~wrist_singularity.core.kinematics.MIN_COS_THETA`.
The limiting policies (all but raw) keep the actuator rate limit, the joint
position limits and the acceleration limit of :class:`PolicySettings`.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.limits import NO_LIMITS, position_scale, PositionLimits
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist

DEFAULT_REDUNDANCY_RATE = math.pi / 8.0
"""Theta of eq. 7; see :class:`RedundantPolicy` for why this value."""

DEFAULT_MAX_DAMPING = 0.25
"""lambda_max of the damped least squares; see :class:`DampedLeastSquaresPolicy`."""

DEFAULT_DAMPING_MARGIN = 0.2
"""``|cos(theta)|`` below which the damping starts (theta about 78.5 deg)."""

RateLimit = Union[float, Sequence[float]]
"""A rate limit (rad/s): one for every joint, or one per joint."""

SINGULAR_VALUE_FLOOR = 1e-9
"""Singular values below this share of the largest count as zero in a pseudo-inverse."""

NULL_FLOOR = 1e-12
"""Components of a unit null direction below this count as zero."""

NO_RATE_LIMITS = (math.inf,) * len(JOINT_NAMES)
"""Per-joint rate limits that leave ``max_joint_rate`` alone."""

STILL = (0.0,) * len(JOINT_NAMES)
"""Joint rates of a wrist at rest."""


@dataclass(frozen=True)
class PolicySettings:
    """
    Tunables shared by the policies; each policy reads the ones it needs.

    :param max_joint_rate: actuator limit on every joint rate (rad/s)
    :param redundancy_rate: Theta of eq. 7, the fourth joint's rate (rad/s)
    :param max_joint_accel: limit on every joint's rate change (rad/s^2); 0: none
    :param joint_position_limits: lower and upper stop of each joint, flat (rad),
        see :mod:`wrist_singularity.core.limits`
    :param max_damping: lambda_max of :class:`DampedLeastSquaresPolicy`
    :param damping_margin: the ``|cos(theta)|`` below which its damping starts
    :param joint_rate_limits: a limit per joint from ``psi`` (rad/s); a joint's
        limit is the smaller of its own and ``max_joint_rate``
    :param wrist: the wrist's geometry (:class:`~wrist_singularity.core.wrist.Wrist`)
    """

    max_joint_rate: float = paper.MAX_JOINT_RATE
    redundancy_rate: float = DEFAULT_REDUNDANCY_RATE
    max_joint_accel: float = 0.0
    joint_position_limits: tuple = NO_LIMITS
    max_damping: float = DEFAULT_MAX_DAMPING
    damping_margin: float = DEFAULT_DAMPING_MARGIN
    joint_rate_limits: tuple = NO_RATE_LIMITS
    wrist: Wrist = PAPER_WRIST


def rate_limits(settings: PolicySettings) -> np.ndarray:
    """
    Return each joint's rate limit: its own, or ``max_joint_rate`` if smaller.

    :param settings: a :class:`PolicySettings`
    :returns: numpy array of four limits (rad/s), ``psi`` first
    """
    own = np.full(len(JOINT_NAMES), math.inf)
    own[:len(settings.joint_rate_limits)] = settings.joint_rate_limits[:len(JOINT_NAMES)]
    return np.minimum(own, settings.max_joint_rate)


class PolicyStep(NamedTuple):
    """
    One control step's result (a named tuple: cheap on the hot path).

    :param joint_rates: ``(psi_dot, theta_dot, phi_dot, alpha_dot)`` (rad/s), a tuple of
        floats: on the controller's path from state to command no numpy call is made
    :param scale: factor the hand rates were multiplied by (1 = as commanded)
    :param path_kept: False when the acceleration limit could not be met
        along the commanded direction and the rates were clipped joint by joint
    :param stopped_joint: the joint whose position limit slowed the step, or ''
    """

    joint_rates: Tuple[float, ...]
    scale: float = 1.0
    path_kept: bool = True
    stopped_joint: str = ''


def scale_to_limit(rates: Vector, max_rate: RateLimit) -> Tuple[Tuple[float, ...], float]:
    """
    Divide all rates by the same ratio so that none exceeds its limit.

    This is the paper's time scaling: the direction of the joint-rate vector,
    and with it the hand's path, is kept; only its speed drops.

    :param rates: joint rates (rad/s), a sequence of floats
    :param max_rate: the largest allowed magnitude (rad/s), positive: one
        for every joint, or a sequence of one per joint
    :returns: ``(scaled_rates, scale)``: a tuple of floats, and ``scale`` in ``(0, 1]``
    """
    if not isinstance(max_rate, (int, float)):
        scale = min([limit / abs(rate) for rate, limit in zip(rates, max_rate)
                     if abs(rate) > limit], default=1.0)
        return tuple(float(rate) * scale for rate in rates), scale
    # every step of every policy with one limit comes here: a loop of float operations, not
    # max(map(abs, ...)) and tuple(map(float, ...)), whose builtins take several times as
    # long after an idle wait (see geometry.all_finite)
    floats, peak = [], 0.0
    for rate in rates:
        rate = float(rate)
        floats.append(rate)
        if rate > peak:
            peak = rate
        elif -rate > peak:
            peak = -rate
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
        return max(map(abs, rates)) / max_rate
    return max(abs(rate) / limit for rate, limit in zip(rates, max_rate))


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


class Policy:
    """
    Interface of a policy: ``step`` maps joints and hand rates to joint rates.

    :param settings: the tunables, a :class:`PolicySettings`
    """

    name = ''
    """Value of the controller's ``policy`` parameter that selects it."""

    needs_redundant_joint = False
    """Whether the policy turns the fourth joint, so a 3-axis wrist cannot run it."""

    @classmethod
    def unsupported(cls: type, wrist: Wrist) -> Optional[str]:
        """
        Return why the policy cannot run on a wrist, or None.

        :param wrist: the wrist's geometry
        :returns: the reason, or None
        """
        if cls.needs_redundant_joint and not wrist.redundant:
            return (f'policy {cls.name} turns the redundant fourth joint, and the wrist has '
                    'three: choose raw, scaled or dls for a 3-axis wrist')
        return None

    def __init__(self, settings: PolicySettings):
        self.settings = settings
        self.previous_rates = STILL

    @property
    def settings(self) -> PolicySettings:
        """Return the :class:`PolicySettings` in force; new ones take effect next step."""
        return self._settings

    @settings.setter
    def settings(self, settings: PolicySettings) -> None:
        self._settings = settings
        self.limits = PositionLimits(settings.joint_position_limits)
        self.wrist = settings.wrist
        limits = rate_limits(settings)
        # one number when all agree: the rollouts of the gradient policy run faster
        self.rate_limits = float(limits[0]) if np.all(limits == limits[0]) else tuple(limits)

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return the joint rates for one control step.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s)
        :returns: a :class:`PolicyStep`
        """
        raise NotImplementedError

    def reset(self) -> None:
        """Start again from rest: the last rates commanded count as zero."""
        self.previous_rates = STILL

    def position_bounds(self, joints: Vector,
                        dt: float) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """
        Return the range of rates the joints' stops allow this step, or None.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param dt: the control period (s)
        :returns: ``(low, high)`` from
            :meth:`~wrist_singularity.core.limits.PositionLimits.rate_bounds`, or
            None when no joint has stops
        """
        if not self.limits.any:
            return None
        return self.limits.rate_bounds(joints, dt, self.settings.max_joint_accel)

    def limited(self, rates: Vector, dt: float,
                bounds: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> PolicyStep:
        """
        Return a step's rates within the rate, position and acceleration limits.

        First the paper's time scaling to each joint's rate limit
        (:func:`rate_limits`); then, for joints
        with stops, a further common scale so that every joint can still stop
        before its stop (the wrist slows down and halts on the path instead
        of leaving it); then, with
        ``max_joint_accel`` set, a further common scale so that no rate
        changes by more than ``max_joint_accel * dt`` from the last step.
        When no common scale can (the direction itself must change faster,
        as at a corner of the path or when stopping), the last step's rates
        are braked along their own direction by the allowed change instead,
        until the new direction can be taken up, and ``path_kept`` is False.

        :param rates: the wanted joint rates, a sequence of four floats (rad/s)
        :param dt: the control period (s)
        :param bounds: the stops' rate range, from :meth:`position_bounds`
        :returns: a :class:`PolicyStep`
        """
        rates, scale = scale_to_limit(rates, self.rate_limits)
        kept, stopped = True, ''
        if bounds is not None:
            stop_scale, index = position_scale(rates, *bounds)
            if index is not None:
                rates = tuple(rate * stop_scale for rate in rates)
                scale, stopped = scale * stop_scale, JOINT_NAMES[index]
        max_change = self._settings.max_joint_accel * dt
        if max_change > 0.0:
            extra = acceleration_scale(rates, self.previous_rates, max_change)
            if extra is None:
                previous = self.previous_rates
                brake = max(0.0, 1.0 - max_change / max(map(abs, previous)))
                rates = tuple(rate * brake for rate in previous)
                if bounds is not None:
                    rates = tuple(np.clip(rates, *bounds).tolist())
                kept = False
            else:
                rates = tuple(rate * extra for rate in rates)
                scale *= extra
        self.previous_rates = rates
        return PolicyStep(rates, scale, kept, stopped)

    def rate_caps(self) -> Tuple[float, ...]:
        """Return each joint's rate limit (rad/s), four of them."""
        limits = self.rate_limits
        return (limits,) * len(JOINT_NAMES) if isinstance(limits, float) else tuple(limits)

    def may_break_limits(self, rates: Vector,
                         bounds: Optional[Tuple[np.ndarray, np.ndarray]]) -> bool:
        """
        Say, cheaply, whether :meth:`kept_on_time` may have to act on a step's rates.

        With stops set the guard stays off: the policy's own hand-over to the
        other joints, then the time scaling, keep the wrist on the path as it
        halts.

        :param rates: the policy's rates (rad/s)
        :param bounds: the stops' rate range, or None
        :returns: False when the rates are within one common limit, or stops are set
        """
        limits = self.rate_limits
        return bounds is None and (not isinstance(limits, float)
                                   or max(map(abs, rates)) > limits)

    def kept_on_time(self, joints: Vector, hand_rates: Vector, rates: Vector,
                     alpha_rate: float) -> Vector:
        """
        Return 4-axis rates that need no time scaling, when some do: the guard on time.

        A 4-axis policy picks one point of the line of exact solutions
        (:func:`solution_line`) through its fourth joint's rate.  When that
        point breaks a rate limit, the nearest point of the line within the
        limits gives the same hand rates, so the wrist keeps to the path and
        the time; only when no point is within the limits does the time
        scaling of :meth:`limited` follow, from the point of least peak.
        Parked on the 3-axis singularity the fourth joint's rate is fixed by
        the lost direction, and the point nearest the minimum-norm one is taken.
        Call it where :meth:`may_break_limits` says so.

        :param joints: measured joints (rad)
        :param hand_rates: commanded hand rates (rad/s)
        :param rates: the policy's rates, eq. 6 with its ``alpha_rate``
        :param alpha_rate: the fourth joint's rate the policy chose (rad/s)
        :returns: the rates to limit
        """
        if peak_ratio(rates, self.rate_limits) <= 1.0:
            return rates  # per-joint limits, which the cheap check leaves to this one
        caps = self.rate_caps()
        lowest, highest = [-cap for cap in caps], list(caps)
        line = solution_line(self.wrist, joints, hand_rates)
        allowed = band(line, lowest, highest)
        if allowed is None:
            return on_line(line, least_peak(line, caps))
        along = float(line.null[3])
        wanted = (alpha_rate - float(line.particular[3])) / along if abs(along) > 1e-9 else 0.0
        return on_line(line, min(allowed[1], max(allowed[0], wanted)))

    @staticmethod
    def alpha_within_limits(alpha_rate: float,
                            bounds: Optional[Tuple[np.ndarray, np.ndarray]]) -> float:
        """
        Return the fourth joint's rate cut to what its stops allow.

        The other joints then take over the rest of the hand's motion through
        eq. 6, so a fourth joint at its stop does not halt the wrist.

        :param alpha_rate: the wanted fourth-joint rate (rad/s)
        :param bounds: the stops' rate range, from :meth:`position_bounds`
        :returns: the rate (rad/s)
        """
        if bounds is None:
            return alpha_rate
        low, high = bounds
        return min(float(high[3]), max(float(low[3]), alpha_rate))


class RawPolicy(Policy):
    """3-axis wrist, inverse Jacobian (eq. 2): blows up near the singularity."""

    name = 'raw'

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return eq. 2's joint rates, unlimited.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), unused
        :returns: a :class:`PolicyStep` with ``scale = 1``
        """
        return PolicyStep(tuple(map(float, self.wrist.joint_rates(joints, hand_rates))))


class ScaledPolicy(Policy):
    """3-axis wrist with time scaling: keeps the path, loses time."""

    name = 'scaled'

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return eq. 2's joint rates divided down to the actuator limit.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), for the acceleration limit
        :returns: a :class:`PolicyStep` whose ``scale`` is the slow-down
        """
        return self.limited(self.wrist.joint_rates(joints, hand_rates), dt,
                            self.position_bounds(joints, dt))


class RedundantPolicy(Policy):
    """
    4-axis wrist, eq. 7: ``alpha_dot = -Theta sgn(sin(phi))``.

    The fourth joint turns at the constant rate Theta, its sign chosen so
    that the roll ``phi`` it induces reverses ``theta_dot`` before
    ``cos(theta) = 0``.  The paper does not print Theta.  The default,
    ``pi/8 rad/s`` (22.5 deg/s), is the value that reproduces the paper's
    result on its path: ``theta`` peaks near 45 deg with every joint rate
    under 60 deg/s and no delay.  Time scaling stays on as a guard, so the
    limit also holds on other paths; on the paper's path it never engages.
    With no hand rate commanded the fourth joint rests too, so an idle wrist
    does not drift (eq. 7 read literally would keep turning it).
    """

    name = 'redundant'
    needs_redundant_joint = True

    @classmethod
    def unsupported(cls: type, wrist: Wrist) -> Optional[str]:
        """
        Return why eq. 7 cannot run on a wrist: it is the paper's sign law for z-y-x-z.

        :param wrist: the wrist's geometry
        :returns: the reason, or None
        """
        if wrist.redundant and not wrist.paper:
            return (f"policy redundant is eq. 7, the paper's sign law for the zyxz wrist, and "
                    f'the wrist is {wrist.axes}: choose gradient or pinv')
        return super().unsupported(wrist)

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return eq. 6's joint rates with eq. 7's fourth-joint rate.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), for the acceleration limit
        :returns: a :class:`PolicyStep`
        """
        sign = 1.0 if math.sin(joints[2]) >= 0.0 else -1.0
        moving = hand_rates[0] != 0.0 or hand_rates[1] != 0.0 or hand_rates[2] != 0.0
        alpha_rate = -self.settings.redundancy_rate * sign if moving else 0.0
        bounds = self.position_bounds(joints, dt)
        alpha_rate = self.alpha_within_limits(alpha_rate, bounds)
        rates = self.wrist.joint_rates(joints, hand_rates, alpha_rate)
        if self.may_break_limits(rates, bounds):
            rates = self.kept_on_time(joints, hand_rates, rates, alpha_rate)
        return self.limited(rates, dt, bounds)


def predicted_margin(joints: Vector, hand_rates: Vector, alpha_rate: float, horizon: float,
                     steps: int, max_rate: RateLimit,
                     alpha_stops: Tuple[float, float] = (-math.inf, math.inf),
                     wrist: Wrist = PAPER_WRIST) -> float:
    """
    Return the smallest squared singularity margin over a short rollout of the wrist.

    The margin is ``cos(theta)`` on the paper's wrist
    (:meth:`~wrist_singularity.core.wrist.Wrist.margin`).

    The hand rates and the fourth joint's rate are held for ``horizon``
    seconds, integrated in ``steps`` Euler steps with the rates scaled to
    ``max_rate`` as the guard would; the fourth joint halts at its stops.

    :param joints: ``(psi, theta, phi, alpha)`` (rad)
    :param hand_rates: ``(p, q, r)`` (rad/s)
    :param alpha_rate: the fourth joint's rate (rad/s)
    :param horizon: rollout length (s)
    :param steps: Euler steps
    :param max_rate: joint-rate limit (rad/s), one or one per joint
    :param alpha_stops: lower and upper stop of the fourth joint (rad)
    :param wrist: the wrist's geometry
    :returns: the performance index, in ``[0, 1]``
    """
    psi, theta, phi, alpha = (float(j) for j in joints)
    lower, upper = alpha_stops
    h = horizon / steps
    rates_of, margin_of = wrist.joint_rates, wrist.margin_of_q2
    margin = margin_of(theta) ** 2
    for _ in range(steps):
        if (alpha >= upper and alpha_rate > 0.0) or (alpha <= lower and alpha_rate < 0.0):
            alpha_rate = 0.0
        rates = rates_of((psi, theta, phi, alpha), hand_rates, alpha_rate)
        ratio = peak_ratio(rates, max_rate)
        scale = h if ratio <= 1.0 else h / ratio
        psi += scale * rates[0]
        theta += scale * rates[1]
        phi += scale * rates[2]
        alpha = min(upper, max(lower, alpha + scale * rates[3]))
        margin = min(margin, margin_of(theta) ** 2)
    return margin


class SolutionLine(NamedTuple):
    """
    Every joint-rate vector of the 4-axis wrist that gives the commanded hand rates.

    The 4-joint Jacobian ``J`` (3 x 4) has rank 3 except at the 4-axis
    wrist's own singularity, so the exact solutions of ``J q_dot = w`` form
    a line ``particular + c null``; ``particular`` is the minimum-norm one,
    ``pinv(J) w``, and ``null`` spans ``J``'s null space.

    :param particular: the minimum-norm solution (rad/s)
    :param null: unit null-space direction of ``J``
    :param smallest_singular_value: the 4-axis wrist's distance from its own
        singularity (0 there), in hand rad/s per joint rad/s
    """

    particular: np.ndarray
    null: np.ndarray
    smallest_singular_value: float


def solution_line(wrist: Wrist, joints: Vector, hand_rates: Vector) -> SolutionLine:
    """
    Return the line of exact solutions for the hand rates.

    :param wrist: a 4-axis wrist
    :param joints: joint angles (rad)
    :param hand_rates: ``(p, q, r)`` in the hand frame (rad/s)
    :returns: a :class:`SolutionLine`
    """
    u, sigma, vt = np.linalg.svd(wrist.jacobian(joints))
    inverse = np.where(sigma > SINGULAR_VALUE_FLOOR * sigma[0], 1.0 / sigma, 0.0)
    particular = vt[:3].T @ (inverse * (u.T @ np.asarray(hand_rates, dtype=float)))
    return SolutionLine(particular, vt[3], float(sigma[2]))


def band(line: SolutionLine, lowest: Sequence[float],
         highest: Sequence[float]) -> Optional[Tuple[float, float]]:
    """
    Return the range of ``c`` for which every ``particular_i + c null_i`` is within bounds.

    :param line: a :class:`SolutionLine`
    :param lowest: each joint's lowest rate (rad/s)
    :param highest: each joint's highest rate (rad/s)
    :returns: ``(low, high)``, or None when no point of the line is within the bounds
    """
    low, high = -math.inf, math.inf
    for start, along, bottom, top in zip(line.particular, line.null, lowest, highest):
        if abs(along) < NULL_FLOOR:
            if not bottom <= start <= top:
                return None
            continue
        a, b = (bottom - start) / along, (top - start) / along
        low, high = max(low, min(a, b)), min(high, max(a, b))
    return (low, high) if low <= high else None


def least_peak(line: SolutionLine, limits: Sequence[float]) -> float:
    """
    Return the ``c`` whose rates have the smallest largest ratio to their limits.

    The largest ratio is convex and piecewise linear in ``c``; its minimum
    lies where two joints' ratios meet, or where one is zero.

    :param line: a :class:`SolutionLine`
    :param limits: each joint's rate limit (rad/s)
    :returns: ``c``
    """
    lines = [(start / limit, along / limit)
             for start, along, limit in zip(line.particular, line.null, limits)]
    candidates = [0.0] + [-start / along for start, along in lines if abs(along) > NULL_FLOOR]
    for i, (a0, a1) in enumerate(lines):
        for b0, b1 in lines[i + 1:]:
            for sign in (1.0, -1.0):
                slope = a1 - sign * b1
                if abs(slope) > NULL_FLOOR:
                    candidates.append((sign * b0 - a0) / slope)
    return min(candidates, key=lambda c: max(abs(a0 + c * a1) for a0, a1 in lines))


def on_line(line: SolutionLine, c: float) -> np.ndarray:
    """
    Return the point ``c`` of a solution line.

    :param line: a :class:`SolutionLine`
    :param c: the coordinate along ``null``
    :returns: joint rates (rad/s)
    """
    return line.particular + c * line.null


class GradientPolicy(Policy):
    """
    4-axis wrist, the fourth joint's rate climbing the singularity margin.

    Performance index: the smallest ``cos(theta)^2`` the wrist would reach
    over the next :attr:`HORIZON` seconds if the commanded hand rates and a
    fourth-joint rate ``alpha_dot`` were held (:func:`predicted_margin`).
    ``cos(theta)`` is the 3-axis Jacobian's determinant, the quantity that
    makes eq. 6 blow up, so its square is the margin that matters; a
    manipulability measure of the 4-axis Jacobian stays large at
    ``theta = 90 deg`` and would not keep the 3-axis part away.  The rollout
    is needed because at ``phi = 0``, as on the paper's path, ``alpha_dot``
    has no first-order effect on ``theta_dot`` and an instantaneous
    gradient is zero.

    The redundancy is one-dimensional; ``alpha_dot`` is its coordinate and
    is moved by gradient ascent on the index, from its own last value:
    ``alpha_dot += clip(ETA dI/d(alpha_dot) dt, +-MAX_ALPHA_ACCEL dt)``,
    kept within ``+-MAX_ALPHA_RATE``, the derivative taken by central
    differences of :attr:`PROBE` either side.  So ``alpha_dot`` changes
    by a bounded amount per second instead of switching sign as eq. 7 does,
    and works for either sign of theta.  Where the index has a saddle
    (both directions better, as at the paper's start), eq. 7's sign breaks
    the tie.  With no hand rate commanded ``alpha_dot`` is zero.  The guard
    scales all rates to ``max_joint_rate``.

    Constants from a sweep on the paper's path and its mirror towards
    theta = -90 deg (A 30 and 45 deg/s, ETA 20-150, horizon 1-2.5 s, slew
    90 and 180 deg/s^2, with and without a joint-rate penalty in the index):
    the values below give the lowest peak joint rate and a larger min
    ``cos(theta)`` than eq. 7 on both, with no delay, and the result did not
    change across ETA and horizon.  Cost: two rollouts per step.
    """

    name = 'gradient'
    needs_redundant_joint = True
    HORIZON = 1.5
    """Rollout length (s)."""
    STEPS = 6
    """Euler steps per rollout."""
    ETA = 50.0
    """Ascent gain: rad/s^2 of ``alpha_dot`` change per unit of ``dI/d(alpha_dot)`` (rad/s)."""
    PROBE = math.radians(2.0)
    """Central-difference half-width on ``alpha_dot`` (rad/s)."""
    MAX_ALPHA_RATE = math.radians(30.0)
    """A: the largest fourth-joint rate (rad/s)."""
    MAX_ALPHA_ACCEL = math.radians(180.0)
    """The fastest change of ``alpha_dot`` the ascent makes (rad/s^2)."""
    SADDLE = 1e-9
    """Index differences below this count as no gradient."""

    def __init__(self, settings: PolicySettings):
        super().__init__(settings)
        self.alpha_rate = 0.0

    def reset(self) -> None:
        """Start again from rest, the fourth joint included."""
        super().reset()
        self.alpha_rate = 0.0

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return eq. 6's joint rates with the fourth joint climbing the margin.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s)
        :returns: a :class:`PolicyStep`
        """
        bounds = self.position_bounds(joints, dt)
        if hand_rates[0] == 0.0 and hand_rates[1] == 0.0 and hand_rates[2] == 0.0:
            self.alpha_rate = 0.0
        else:
            self.alpha_rate = self.alpha_within_limits(self._ascend(joints, hand_rates, dt),
                                                       bounds)
        rates = self.wrist.joint_rates(joints, hand_rates, self.alpha_rate)
        if self.may_break_limits(rates, bounds):
            rates = self.kept_on_time(joints, hand_rates, rates, self.alpha_rate)
            self.alpha_rate = float(rates[3])
        return self.limited(rates, dt, bounds)

    def _ascend(self, joints, hand_rates, dt):
        limit, here = self.rate_limits, self.alpha_rate
        stops = (-math.inf, math.inf)
        if not self.limits.continuous[3]:
            stops = (float(self.limits.lower[3]), float(self.limits.upper[3]))

        def index(alpha_rate):
            return predicted_margin(joints, hand_rates, alpha_rate, self.HORIZON, self.STEPS,
                                    limit, stops, self.wrist)

        ahead, back = index(here + self.PROBE), index(here - self.PROBE)
        gradient = (ahead - back) / (2.0 * self.PROBE)
        if abs(ahead - back) < self.SADDLE and ahead > index(here) + self.SADDLE:
            gradient = -1.0 if math.sin(joints[2]) >= 0.0 else 1.0
        most = self.MAX_ALPHA_ACCEL * dt
        change = min(most, max(-most, self.ETA * gradient * dt))
        return min(self.MAX_ALPHA_RATE, max(-self.MAX_ALPHA_RATE, here + change))


class PseudoInversePolicy(Policy):
    """
    4-axis wrist, the minimum-norm pseudo-inverse of the 4-joint Jacobian.

    ``q_dot = pinv(J) w`` with ``J`` the 3 x 4 Jacobian of all four joints
    (:func:`solution_line`), then the common time scaling to the limits.
    This is the generic answer (KDL's ``ChainIkSolverVel_pinv``, or
    ``pinv(J4) w`` by hand), the baseline the other 4-axis policies are
    measured against.  It needs no formula of the wrist's own: it runs on
    every axis sequence.  ``theta = +-90 deg`` is singular only for the first
    three joints, and the fourth turns the hand about the lost direction, so
    it passes through; it can come close to the 4-axis wrist's own
    singularity, where the fourth axis lines up with the second.
    """

    name = 'pinv'
    needs_redundant_joint = True

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return the minimum-norm joint rates, limited.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), for the limits
        :returns: a :class:`PolicyStep`
        """
        line = solution_line(self.wrist, joints, hand_rates)
        return self.limited(line.particular, dt, self.position_bounds(joints, dt))


class NullSpacePolicy(Policy):
    """
    4-axis wrist, the pseudo-inverse with null-space motion that climbs the 4-axis margin.

    The exact solutions of ``J q_dot = w`` form a line ``pinv(J) w + c n``
    (:func:`solution_line`); ``pinv`` takes ``c = 0``.  This policy moves
    along the line, which changes no hand rate, to climb the manipulability
    ``det(J J^T)`` of the 4-joint Jacobian (:func:`manipulability`), the
    product of its squared singular values: it is zero exactly at the 4-axis
    wrist's own singularity, and smooth where the smallest singular value is
    not (climbing that greedily was tried first, and led into the
    singularity on 3 of 80 random paths)::

        c = L * d(det(J J^T))/dc,  clipped to the band of c in which every joint
                                    rate stays within max(|w|, the largest pinv rate)
                                    and its own limit,

    ``L`` the largest joint-rate limit (so the gain follows the limits, not a
    tuned constant) and the slope taken by central differences of the
    joints ``PROBE`` along ``n``.  So it never asks more of a joint than the
    hand's own rate or what ``pinv`` asks at the same pose.  When no point
    of the line is within the limits, the band is widened to the point of
    least peak's and the time scaling follows.  Like ``pinv`` it needs no
    formula of the wrist's own and runs on every axis sequence; the 3-axis
    margin ``cos(theta)`` plays no part, since the pseudo-inverse does not
    divide by it.  Cost: three 3 x 4 Jacobians and one SVD per step.
    """

    name = 'nullspace'
    needs_redundant_joint = True
    PROBE = 1e-4
    """Central-difference step of the joints along the null direction (rad)."""

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return the minimum-norm rates moved along the null space, limited.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), for the limits
        :returns: a :class:`PolicyStep`
        """
        wrist = self.wrist
        bounds = self.position_bounds(joints, dt)
        line = solution_line(wrist, joints, hand_rates)
        caps = self.rate_caps()
        reach = max(float(np.linalg.norm(hand_rates)), float(np.max(np.abs(line.particular))))
        highest = [min(cap, reach) for cap in caps]
        lowest = [-cap for cap in highest]
        if bounds is not None:
            lowest = [max(a, float(b)) for a, b in zip(lowest, bounds[0])]
            highest = [min(a, float(b)) for a, b in zip(highest, bounds[1])]
        allowed = band(line, lowest, highest)
        if allowed is None:
            least = on_line(line, least_peak(line, caps))
            if bounds is None:
                # no point within the limits: widen the band to the least peak's, which the
                # time scaling then brings back within them, and climb inside it as well
                excess = peak_ratio(least, caps) * (1.0 + 1e-9)
                allowed = band(line, [-cap * excess for cap in caps],
                               [cap * excess for cap in caps])
            if allowed is None:
                return self.limited(least, dt, bounds)
        joints = np.asarray(joints, dtype=float)
        step = self.PROBE * line.null
        slope = (manipulability(wrist, joints + step)
                 - manipulability(wrist, joints - step)) / (2.0 * self.PROBE)
        wanted = max(caps) * slope
        return self.limited(on_line(line, min(allowed[1], max(allowed[0], wanted))), dt, bounds)


def manipulability(wrist: Wrist, joints: Vector) -> float:
    """
    Return ``det(J J^T)`` of the wrist's whole Jacobian, its squared singular values' product.

    :param wrist: the wrist's geometry
    :param joints: joint angles (rad)
    :returns: 0 at the wrist's own singularity, smooth in the joints
    """
    matrix = wrist.jacobian(joints)
    return float(np.linalg.det(matrix @ matrix.T))


class DampedLeastSquaresPolicy(Policy):
    """
    3-axis wrist, damped least squares with damping that rises as the margin falls.

    ``q_dot = J^T (J J^T + lambda^2 I)^-1 w``, with ``J`` the 3-axis
    Jacobian (hand rates before ``alpha`` from ``psi_dot, theta_dot,
    phi_dot``) and ``w`` the hand rates turned into that frame.  The damping
    is zero while the margin ``m = |cos(theta)|`` is at least
    ``damping_margin`` (eq. 2 exactly) and rises smoothly below it,
    ``lambda^2 = lambda_max^2 (1 - (m / damping_margin)^2)``, to
    ``max_damping`` at the singularity.  A damped inverse amplifies no hand
    rate by more than ``1 / (2 lambda)``, so with the default 0.25 the
    paper's 30 deg/s hand rate cannot ask it for more than 60 deg/s at the
    singularity.  The turn off the singularity (below) adds to the second
    joint at most the rate the damping dropped, itself at most ``|w|``: a
    step asks for at most ``|w| (1 / (2 lambda) + 1)``.  The guard still
    scales every step to ``max_joint_rate``.

    The price is that the hand does not turn as commanded near the
    singularity: the part of ``w`` along the lost direction (normal to the
    ``psi`` and ``phi`` axes, which align) is dropped, in full at
    ``theta = +-90 deg``.  A follower working from the measured tip then
    waits for the tip, so the price is paid in time as well as in path
    error.  At a waypoint on the singularity itself, as the paper's corner
    or a wrist parked there, the commanded rate lies wholly in the lost
    direction and a damped inverse alone gives nothing: the wrist would stay
    frozen.  So the rate the damping drops along the lost direction (the
    normal to the first two joints' axes) also turns the second joint away
    from the singularity, which makes the
    lost direction reachable again after a few steps; the price is path
    error and time, both reported.  ``alpha`` stays fixed.
    """

    name = 'dls'

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return the damped least-squares joint rates.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), for the limits
        :returns: a :class:`PolicyStep`
        """
        wrist = self.wrist
        before_alpha = np.array(wrist.before_last(joints, hand_rates))
        matrix = wrist.jacobian3(joints)
        damping = self.damping(abs(wrist.margin(joints)))
        rates = matrix.T @ np.linalg.solve(
            matrix @ matrix.T + damping * damping * np.eye(3), before_alpha)
        if damping > 0.0:
            # what the damping drops turns the second joint off the singularity, so a
            # command wholly in the lost direction does not leave the wrist frozen there
            lost = np.cross(matrix[:, 0], matrix[:, 1])  # normal to the first two axes
            dropped = abs(float(lost @ (before_alpha - matrix @ rates)))
            rates[1] += wrist.away_from_singularity(joints) * dropped
        return self.limited((rates[0], rates[1], rates[2], 0.0), dt,
                            self.position_bounds(joints, dt))

    def damping(self, margin: float) -> float:
        """
        Return lambda for a margin ``|cos(theta)|``.

        :param margin: ``|cos(theta)|``, in ``[0, 1]``
        :returns: lambda, 0 at or above ``damping_margin``, ``max_damping`` at 0
        """
        start = self.settings.damping_margin
        if margin >= start:
            return 0.0
        return self.settings.max_damping * math.sqrt(1.0 - (margin / start) ** 2)


POLICIES = {policy.name: policy
            for policy in (RawPolicy, ScaledPolicy, RedundantPolicy, GradientPolicy,
                           PseudoInversePolicy, NullSpacePolicy, DampedLeastSquaresPolicy)}
"""The ``policy`` parameter's values and their classes."""


def make_policy(name: str, settings: PolicySettings) -> Policy:
    """
    Return a new policy by name.

    :param name: one of :data:`POLICIES`
    :param settings: a :class:`PolicySettings`
    :returns: a :class:`Policy`
    :raises ValueError: for an unknown name, listing the known ones
    """
    try:
        return POLICIES[name](settings)
    except KeyError:
        raise ValueError(f"unknown policy '{name}'; choose one of: "
                         + ', '.join(POLICIES)) from None


def switch_policy(current: Policy, name: str, settings: PolicySettings) -> Policy:
    """
    Return a new policy that carries on from the current one's last step.

    The new policy starts from the rates the current one commanded last,
    so an acceleration limit holds across the switch.

    :param current: the :class:`Policy` in force
    :param name: one of :data:`POLICIES`
    :param settings: a :class:`PolicySettings`
    :returns: the new :class:`Policy`
    :raises ValueError: for an unknown name, listing the known ones
    """
    policy = make_policy(name, settings)
    policy.previous_rates = current.previous_rates
    return policy
