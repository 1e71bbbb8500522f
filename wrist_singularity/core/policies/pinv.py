"""The generic 4-axis answer: the pseudo-inverse of the 4-joint Jacobian."""

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.limits import Bounds
from wrist_singularity.core.policies.solution_line import solution_line
from wrist_singularity.core.policies.tolerance import LendsTolerance


class PseudoInversePolicy(LendsTolerance, Policy):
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
    singularity, where the fourth axis lines up with the second.  On an arm
    it takes ``orientation_tolerance`` where one is set (:class:`LendsTolerance`).
    """

    name = 'pinv'
    runs_on_arm = True
    keeps_path = True
    needs_redundant_joint = True

    def wanted_rates(self, joints: Vector, hand_rates: Vector, dt: float,
                     bounds: Bounds) -> np.ndarray:
        """
        Return the minimum-norm joint rates, before the limits.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s)
        :param bounds: the stops' rate range (unused: the limits take it)
        :returns: one rate per joint (rad/s)
        """
        return solution_line(self.solver, joints, hand_rates).particular
