"""The raw inverse Jacobian (the paper's case 1): unbounded near the singularity."""

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.settings import PolicyStep


class RawPolicy(Policy):
    """3-axis wrist, inverse Jacobian (eq. 2): blows up near the singularity."""

    name = 'raw'

    def step(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return eq. 2's joint rates, unlimited.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), unused
        :returns: a :class:`~wrist_singularity.core.policies.settings.PolicyStep` with
            ``scale = 1``
        """
        return PolicyStep(tuple(map(float, self.chain.joint_rates(joints, hand_rates))))
