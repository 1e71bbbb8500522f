"""
Kinematic model of the wrist: integrates joint rates into joint angles.

Conventions as in :mod:`wrist_singularity.core.kinematics`: joints
``(psi, theta, phi, alpha)`` in rad, rates in rad/s, the tip on the hand's
x axis.  Each joint is a rate-controlled actuator that saturates at
``max_joint_rate``: a commanded rate beyond it is clipped, joint by joint,
as a real drive would (this is how the raw policy fails to follow the path).
A joint with position limits stops at them (:mod:`wrist_singularity.core.position_limits`);
the angles of continuous joints are wrapped into ``[-pi, pi)``.

Integrators (one step of length ``dt``):

* ``euler``: ``x += dt * u_k``.
* ``adams_bashforth2``: ``x += dt/2 * (3 u_k - u_{k-1})``, the paper's eq. 8,
  with an Euler first step.
"""

from typing import List, Sequence, Tuple

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.checks import finite_values, positive_number
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.kinematics import wrap_angle
from wrist_singularity.core.position_limits import NO_LIMITS, PositionLimits
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist

INTEGRATORS = ('euler', 'adams_bashforth2')
"""Names accepted by :class:`WristModel`'s ``integrator``."""


class WristModel:
    """
    Four rate-controlled joints and the probe tip they carry.

    :param initial_joints: ``(psi, theta, phi, alpha)`` at start and reset (rad)
    :param probe_length: tip distance from the wrist centre
    :param max_joint_rate: actuator saturation, every joint (rad/s)
    :param integrator: one of :data:`INTEGRATORS`
    :param position_limits: lower and upper stop of each joint, flat (rad)
    :param wrist: the wrist's geometry (:class:`~wrist_singularity.core.wrist.Wrist`)
    :raises ValueError: for an unknown integrator, unusable limits or initial
        joints outside them
    """

    def __init__(self, initial_joints: Vector = paper.START,
                 probe_length: float = paper.PROBE_LENGTH,
                 max_joint_rate: float = paper.MAX_JOINT_RATE, integrator: str = 'euler',
                 position_limits: Sequence[float] = NO_LIMITS, wrist: Wrist = PAPER_WRIST):
        if integrator not in INTEGRATORS:
            raise ValueError(f"unknown integrator '{integrator}'; choose one of: "
                             + ', '.join(INTEGRATORS))
        finite_values('initial_joints', initial_joints)
        positive_number('probe_length', probe_length)
        positive_number('max_joint_rate', max_joint_rate)
        self.limits = PositionLimits(position_limits)
        if self.limits.outside(initial_joints) is not None:
            raise ValueError('initial joints outside the position limits')
        self.stops = 0
        self.initial_joints = np.array(initial_joints, dtype=float)
        self.probe_length = float(probe_length)
        self.max_joint_rate = float(max_joint_rate)
        self.integrator = integrator
        self.wrist = wrist
        self.reset()

    def reset(self) -> None:
        """Return to the initial joints, at rest."""
        self.joints = self.initial_joints.copy()
        self.rates = np.zeros(4)
        self._previous_rates = None

    def saturate(self, rates: Vector) -> List[float]:
        """
        Return the rates each actuator can deliver, clipped joint by joint.

        :param rates: commanded joint rates (rad/s)
        :returns: rates within ``+-max_joint_rate``, a list of floats (numpy's calls on
            four numbers cost more than the arithmetic: the plant steps at its rate)
        :raises ValueError: for a non-finite rate (a NaN would pass ``min`` and ``max``)
        """
        finite_values('rates', rates)
        return self._clipped(rates)

    def _clipped(self, rates: Vector) -> List[float]:
        limit = self.max_joint_rate
        return [min(max(float(rate), -limit), limit) for rate in rates]

    def step(self, commanded_rates: Vector, dt: float) -> None:
        """
        Advance the joints by one step under the commanded rates.

        :param commanded_rates: ``(psi_dot, theta_dot, phi_dot, alpha_dot)`` (rad/s)
        :param dt: step length (s)
        :raises ValueError: for a non-finite rate or a ``dt`` not above 0, naming it
        """
        finite_values('commanded_rates', commanded_rates)
        positive_number('dt', dt)
        rates = self._clipped(commanded_rates)
        previous = self._previous_rates
        if self.integrator == 'adams_bashforth2' and previous is not None:
            half = 0.5 * dt
            increment = [half * (3.0 * rate - before) for rate, before in zip(rates, previous)]
        else:
            increment = [dt * rate for rate in rates]
        self._previous_rates = rates
        moved = [angle + change for angle, change in zip(self.joints.tolist(), increment)]
        if self.limits.any:
            clamped, at_stop = self.limits.clamp(np.array(moved), self.joints)
            if np.any(at_stop):
                self.stops += 1
                rates = np.where(at_stop, (clamped - self.joints) / dt, rates).tolist()
            moved = clamped.tolist()
        self.rates = np.array(rates)
        self.joints = np.array([wrap_angle(angle) if continuous else angle
                                for angle, continuous in zip(moved, self.limits.continuous)])

    def tip(self) -> np.ndarray:
        """
        Return the probe tip in the forearm frame.

        :returns: numpy array of shape (3,)
        """
        return self.wrist.tip(self.joints, self.probe_length)

    def pose(self) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
        """
        Return the probe tip and the hand orientation, as :meth:`tip` and :meth:`orientation`.

        :returns: ``(tip, e)``, tuples of floats; ``e`` is ``(eta, q1, q2, q3)`` with ``eta >= 0``
        """
        return self.wrist.pose(self.joints, self.probe_length)

    def rotation(self) -> np.ndarray:
        """
        Return the hand orientation, hand to forearm.

        :returns: 3x3 rotation matrix
        """
        return self.wrist.rotation(self.joints)

    def orientation(self) -> np.ndarray:
        """
        Return the hand orientation as Euler parameters ``(eta, q1, q2, q3)``.

        :returns: unit Euler parameters, scalar part ``eta >= 0``
        """
        return self.wrist.orientation(self.joints)
