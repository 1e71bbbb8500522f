"""Damped least squares, as generic servo stacks use it, for comparison."""

import math

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.settings import PolicyStep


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
        wrist = self.chain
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
