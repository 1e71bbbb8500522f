"""Time scaling (the paper's case 2): the path is kept, time is lost."""

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.settings import PolicyStep
from wrist_singularity.core.policies.turn import BrakedTurn


class ScaledPolicy(BrakedTurn, Policy):
    """
    3-axis wrist with time scaling: keeps the path, loses time.

    Eq. 2's rates, all divided by one ratio so that none exceeds its limit
    (:mod:`~wrist_singularity.core.policies.limits`).  Within
    ``singular_band`` of the singular set eq. 2 is filtered, and the wrist
    turns off the set along the direction the time-scaled inverse takes
    there: the hand waits on its path while the joints turn, as at the
    paper's corner (:mod:`~wrist_singularity.core.singular`).  On an arm under
    ``max_joint_accel`` a jog from rest in the direction lost near a wrist
    singularity has its turn braked in time
    (:class:`~wrist_singularity.core.policies.turn.BrakedTurn`).
    """

    name = 'scaled'
    runs_on_arm = True
    keeps_path = True

    def rates_for(self, joints: Vector, hand_rates: Vector, dt: float) -> PolicyStep:
        """
        Return eq. 2's joint rates divided down to the actuator limit.

        :param joints: measured ``(psi, theta, phi, alpha)`` (rad)
        :param hand_rates: commanded ``(p, q, r)`` (rad/s)
        :param dt: control period (s), for the acceleration limit
        :returns: a :class:`~wrist_singularity.core.policies.settings.PolicyStep` whose
            ``scale`` is the slow-down
        """
        rates = self._turn_braked(joints, self.solver.rates(joints, hand_rates), hand_rates, dt)
        return self.limited(rates, dt, self.position_bounds(joints, dt), joints, hand_rates)
