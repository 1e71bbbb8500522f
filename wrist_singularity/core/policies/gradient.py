"""A 4-axis policy: the fourth joint's rate climbing the 3-axis margin predicted ahead."""

import math
from typing import Tuple

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.fourth_joint import FourthJointPolicy, stopped
from wrist_singularity.core.policies.limits import Bounds, peak_ratio, RateLimit
from wrist_singularity.core.policies.settings import PolicySettings
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist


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


class GradientPolicy(FourthJointPolicy):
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
    and works for either sign of theta.  The bound holds for every joint's
    rate (a change of ``alpha_dot`` moves the others by it over the null
    direction's ``alpha`` component, many times over near the 3-axis
    singular set), and a step that reverses the last is halved, down to
    :attr:`LEAST_GAIN` of itself, so the ascent does not zigzag across the
    kinks of its index.  Where the index has a saddle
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
    """The fastest change of any joint's rate the ascent makes (rad/s^2)."""
    SADDLE = 1e-9
    """Index differences below this count as no gradient."""

    LEAST_GAIN = 1.0 / 16.0
    """The smallest share of its step the ascent takes after reversing step after step."""

    def __init__(self, settings: PolicySettings):
        self.last_alpha_rate = 0.0
        self._last_change = 0.0
        self._gain = 1.0
        super().__init__(settings)

    def reset(self) -> None:
        """Start again from rest, the fourth joint included."""
        super().reset()
        self.last_alpha_rate = 0.0
        self._last_change = 0.0
        self._gain = 1.0

    def alpha_rate(self, joints: Vector, hand_rates: Vector, dt: float,
                   bounds: Bounds) -> float:
        """
        Return the fourth joint's rate moved up the margin's gradient; zero with no command.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s)
        :param bounds: the stops' range of rates, or None
        :returns: ``alpha_dot`` (rad/s)
        """
        if stopped(hand_rates):
            self.last_alpha_rate = 0.0
        else:
            self.last_alpha_rate = self.alpha_within_limits(
                self._ascend(joints, hand_rates, dt), bounds)
        return self.last_alpha_rate

    def guarded(self, rates: Vector) -> None:
        """
        Climb on from the fourth-joint rate the guard on time chose.

        :param rates: the rates after the guard (rad/s)
        """
        self.last_alpha_rate = float(rates[3])

    def _ascend(self, joints, hand_rates, dt):
        limit, here = self.rate_limits, self.last_alpha_rate
        stops = (-math.inf, math.inf)
        if not self.limits.stops.limits.continuous[3]:
            position = self.limits.stops.limits
            stops = (float(position.lower[3]), float(position.upper[3]))

        def index(alpha_rate):
            return predicted_margin(joints, hand_rates, alpha_rate, self.HORIZON, self.STEPS,
                                    limit, stops, self.chain)

        ahead, back = index(here + self.PROBE), index(here - self.PROBE)
        gradient = (ahead - back) / (2.0 * self.PROBE)
        if abs(ahead - back) < self.SADDLE and ahead > index(here) + self.SADDLE:
            gradient = -1.0 if math.sin(joints[2]) >= 0.0 else 1.0
        # a change of alpha_dot moves the other joints' rates by it over the null direction's
        # alpha component: near the 3-axis singular set, many times over; so the change is
        # bounded for every joint's rate, not only alpha's
        null = np.linalg.svd(self.chain.task_jacobian(joints))[2][-1]
        most = self.MAX_ALPHA_ACCEL * dt * min(1.0, abs(float(null[3]))
                                               / float(np.max(np.abs(null))))
        change = min(most, max(-most, self.ETA * gradient * dt))
        # the index is a minimum over a rollout, with kinks where the ascent zigzags: a step
        # that reverses the last is halved, and the gain grows back while the sense holds
        if change * self._last_change < 0.0:
            self._gain = max(self.LEAST_GAIN, 0.5 * self._gain)
        else:
            self._gain = min(1.0, 2.0 * self._gain)
        change *= self._gain
        self._last_change = change
        return min(self.MAX_ALPHA_RATE, max(-self.MAX_ALPHA_RATE, here + change))
