"""The paper's 4-axis wrist (case 3): eq. 7's sign law for the fourth joint."""

import math
from typing import Optional

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.fourth_joint import FourthJointPolicy, stopped
from wrist_singularity.core.policies.limits import Bounds
from wrist_singularity.core.policies.settings import PolicySettings
from wrist_singularity.core.wrist import Wrist


SIGN_HYSTERESIS = math.radians(5.0)
"""Eq. 7's sign changes only once ``phi`` is this far on the other side of 0: near the 3-axis
singular set ``phi`` moves fast, and a sign read afresh each step switched back and forth."""


class RedundantPolicy(FourthJointPolicy):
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
    does not drift (eq. 7 read literally would keep turning it).  The sign
    has a hysteresis of :data:`SIGN_HYSTERESIS` in ``phi``.
    """

    name = 'redundant'

    def __init__(self, settings: PolicySettings):
        self._sign = None
        super().__init__(settings)

    @classmethod
    def unsupported(cls: type, chain: Wrist) -> Optional[str]:
        """
        Return why eq. 7 cannot run on a chain: it is the paper's sign law for z-y-x-z.

        :param chain: the robot's kinematics
        :returns: the reason, or None
        """
        reason = super().unsupported(chain)
        if reason is None and chain.redundant and not chain.paper:
            return (f"policy redundant is eq. 7, the paper's sign law for the zyxz wrist, and "
                    f'the wrist is {chain.axes}: choose gradient or pinv')
        return reason

    def alpha_rate(self, joints: Vector, hand_rates: Vector, dt: float,
                   bounds: Bounds) -> float:
        """
        Return eq. 7's fourth-joint rate, zero while no hand rate is commanded.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), unused
        :param bounds: the stops' range of rates, unused
        :returns: ``alpha_dot`` (rad/s)
        """
        if stopped(hand_rates):
            self._sign = None
            return 0.0
        roll = math.sin(joints[2])
        if self._sign is None:
            self._sign = 1.0 if roll >= 0.0 else -1.0
        elif roll * self._sign < -math.sin(SIGN_HYSTERESIS):
            self._sign = -self._sign
        return -self.settings.redundancy_rate * self._sign

    def reset(self) -> None:
        """Start again from rest: eq. 7's sign is chosen afresh."""
        super().reset()
        self._sign = None
