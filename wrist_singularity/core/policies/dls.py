"""Damped least squares, as generic servo stacks use it, for comparison."""

import math

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.settings import PolicySettings, PolicyStep
from wrist_singularity.core.singular import (away_from_the_set, beyond_reach, escape_rates,
                                             least_damping, magnitude, short_of_the_set, still)


TURN_GAIN = 1.0
"""The turn away from the singular set goes at the joints' rate limits once 1 / TURN_GAIN of the
command is dropped, in proportion below: a weaker turn let the command hold the wrist in the
damping zone with up to 13 % of it dropped."""


class DampedLeastSquaresPolicy(Policy):
    """
    3-axis wrist, damped least squares, damped no more than the rate limits need.

    ``q_dot = J^T (J J^T + lambda^2 I)^-1 w``, with ``J`` the Jacobian of the
    first three joints and ``w`` the hand rates.  No damping while the
    margin ``m = |margin|`` (``|cos(theta)|`` on the paper's wrist) is at
    least ``damping_margin`` (eq. 2 exactly).  Below it the damping is the
    least that keeps every joint within its rate limit
    (:func:`~wrist_singularity.core.singular.least_damping`), and never more
    than ``lambda_m``, with ``lambda_m^2 = lambda_max^2 (1 - (m /
    damping_margin)^2)`` rising smoothly to ``max_damping`` at the
    singularity.  A damped inverse amplifies no hand rate by more than ``1 /
    (2 lambda)``, so with the default 0.25 the paper's 30 deg/s hand rate
    cannot ask it for more than 60 deg/s at the singularity.  The time
    scaling still brings every step within the limits.

    The price is that the hand does not turn as commanded near the
    singularity: the part of ``w`` along the lost direction is dropped, in
    full at the singular set, and the controller's ``hand_rate_error``
    reports it.  A damped inverse alone stalls there: the lost direction it
    drops is the one that would take the wrist away.  So the rate it drops
    also turns the joints straight away from the singular set, along the
    gradient of the Jacobian's smallest singular value
    (:func:`~wrist_singularity.core.singular.away_from_the_set`), in
    proportion to the share of the command dropped, at the joints' rate
    limits for all of it (:data:`TURN_GAIN`): the hand leaves the path for a
    moment, and the lost direction becomes reachable.  ``alpha`` stays fixed.
    On an arm, a damped step whose motion along the lost direction would carry
    it across the singular set is cut short of it
    (:func:`~wrist_singularity.core.singular.short_of_the_set`).
    """

    name = 'dls'
    runs_on_arm = True
    escapes = False

    def __init__(self, settings: PolicySettings):
        self._away = None
        super().__init__(settings)

    def rates_for(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return the damped least-squares joint rates, and the turn away from the singular set.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), for the limits
        :returns: a :class:`~wrist_singularity.core.policies.settings.PolicyStep`
        """
        most = self.damping(abs(self.chain.margin(joints)))
        if most == 0.0 or still(hand_rates):
            self._away = None
            return self.limited(self.solver.rates(joints, hand_rates), dt,
                                self.position_bounds(joints, dt), joints, hand_rates)
        driven = list(self.solver.driven)
        damping = least_damping(self.chain.task_jacobian(joints)[:, driven], hand_rates,
                                [self.limits.caps[i] for i in driven], most)
        rates = self._turned_away(joints, hand_rates,
                                  self.solver.rates(joints, hand_rates, damping))
        bounds = self.position_bounds(joints, dt)
        if getattr(self.chain, 'bounded_task', False):
            # the least damping leaves the lost direction's motion at the rate limit: from an
            # iiwa straight up it crossed the set and came straight back, A4 reversing at
            # its limit for 49 steps; cut short of the set, A4 stays within 0.08 of it
            rates = tuple(short_of_the_set(self.chain, joints, np.asarray(rates, dtype=float),
                                           dt, self.settings.damping_margin, self.limits.caps,
                                           bounds).tolist())
        return self.limited(rates, dt, bounds, joints, hand_rates)

    def _turned_away(self, joints, hand_rates, rates):
        driven = list(self.solver.driven)
        here = [float(joint) for joint in joints]

        def jacobian(driven_joints):
            moved = list(here)
            for index, angle in zip(driven, driven_joints):
                moved[index] = float(angle)
            return self.chain.task_jacobian(moved)[:, driven]

        matrix = jacobian([here[i] for i in driven])
        command = np.asarray(hand_rates, dtype=float)
        dropped = command - matrix @ np.array([rates[i] for i in driven])
        u, values, vt = np.linalg.svd(matrix)
        share = abs(float(u[:, -1] @ dropped)) / float(np.linalg.norm(command))
        if share < 1e-9:
            return rates
        if getattr(self.chain, 'bounded_task', False):
            near = vt[:len(values)][values < self.settings.damping_margin]
            if beyond_reach(jacobian, np.array([here[i] for i in driven]), near, dropped,
                            vt[len(values):]):
                # the dropped part points out of the workspace: turning away cannot make it
                self._away = None
                return rates
        _, self._away = away_from_the_set(jacobian, [here[i] for i in driven], self._away)
        if self._away is None:
            return rates
        turn = escape_rates(self._away, min(1.0, TURN_GAIN * share), magnitude(hand_rates),
                            [self.limits.caps[i] for i in driven])
        turned = list(rates)
        for index, component in zip(driven, turn):
            turned[index] += float(component)
        return tuple(turned)

    def reset(self) -> None:
        """Start again from rest; the next turn away chooses its sense afresh."""
        super().reset()
        self._away = None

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
