"""The raw inverse Jacobian (the paper's case 1): unbounded near the singularity."""

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.settings import PolicyStep


class RawPolicy(Policy):
    """
    3-axis wrist, inverse Jacobian (eq. 2): blows up near the singularity.

    Its rates grow as the inverse of the distance to the singular set, far
    beyond any limit (that is what it is for: the paper's case 1).  Within
    ``singular_band`` of the set, where eq. 2 grows without bound and on the
    set has no value, its singular values are filtered, so its rates peak at
    about the command over the band (about 35 times the rate limit on the
    paper's path), and the wrist turns off the set for what it cannot make
    (:mod:`~wrist_singularity.core.singular`).
    """

    name = 'raw'
    runs_on_arm = True

    def rates_for(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return eq. 2's joint rates, unlimited.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), unused
        :returns: a :class:`~wrist_singularity.core.policies.settings.PolicyStep` with
            ``scale = 1``
        """
        return PolicyStep(self.solver.rates(joints, hand_rates))
