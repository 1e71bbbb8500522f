"""
Kinematic model of an arm: integrates joint rates into joint positions, the URDF's limits kept.

Conventions as in :mod:`~wrist_singularity.core.arm`.  Each joint saturates at
its URDF velocity limit and stops at its position limits, as a drive would;
the model is the wrist's (:class:`~wrist_singularity.core.wrist_model.WristModel`)
on the arm's chain, with the tip pose in the base link's frame.
"""

from typing import List, Optional, Tuple

import numpy as np

from wrist_singularity.core import euler_parameters as ep
from wrist_singularity.core.arm import Arm
from wrist_singularity.core.checks import finite_values
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.position_limits import PositionLimits
from wrist_singularity.core.wrist_model import INTEGRATORS, WristModel


class ArmModel(WristModel):
    """
    An arm's rate-controlled joints and the tip link they carry.

    :param arm: the :class:`~wrist_singularity.core.arm.Arm`
    :param initial_joints: the chain's joints at start and reset (rad, m); None: every joint
        at 0, or at its nearer limit where 0 is outside
    :param integrator: one of :data:`~wrist_singularity.core.wrist_model.INTEGRATORS`
    :raises ValueError: for a wrong length, non-finite joints, joints outside the limits or an
        unknown integrator
    """

    def __init__(self, arm: Arm, initial_joints: Optional[Vector] = None,
                 integrator: str = 'euler'):
        if integrator not in INTEGRATORS:
            raise ValueError(f"unknown integrator '{integrator}'; choose one of: "
                             + ', '.join(INTEGRATORS))
        self.arm = arm
        self.limits = PositionLimits(arm.position_limits, arm.joint_names)
        if initial_joints is None:
            initial_joints = np.clip(0.0, self.limits.lower, self.limits.upper)
        if len(initial_joints) != len(arm.joint_names):
            raise ValueError(f'initial joints need {len(arm.joint_names)} values, got '
                             f'{len(initial_joints)}')
        finite_values('initial_joints', initial_joints)
        outside = self.limits.outside(initial_joints)
        if outside is not None:
            raise ValueError(f'initial joints put {arm.joint_names[outside]} outside its '
                             'position limits')
        self.caps = [float(limit) for limit in arm.velocity_limits]
        self.max_joint_rate = max(self.caps)
        self.stops = 0
        self.initial_joints = np.array(initial_joints, dtype=float)
        self.probe_length = 0.0
        self.integrator = integrator
        self.wrist = arm
        self.reset()

    def reset(self) -> None:
        """Return to the initial joints, at rest."""
        self.joints = self.initial_joints.copy()
        self.rates = np.zeros(len(self.joints))
        self._previous_rates = None

    def _clipped(self, rates: Vector) -> List[float]:
        return [min(max(float(rate), -cap), cap) for rate, cap in zip(rates, self.caps)]

    def tip(self) -> np.ndarray:
        """
        Return the tip link's origin in the base link's frame (m).

        :returns: numpy array (3,)
        """
        return self.arm.pose(self.joints)[0]

    def rotation(self) -> np.ndarray:
        """
        Return the tip link's rotation in the base link's frame.

        :returns: 3 x 3 matrix
        """
        return self.arm.pose(self.joints)[1]

    def orientation(self) -> np.ndarray:
        """
        Return the tip link's orientation as a unit quaternion ``(w, x, y, z)``.

        :returns: numpy array, ``w >= 0``
        """
        return ep.from_matrix(self.rotation())

    def pose(self) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
        """
        Return the tip link's position and orientation, as ``tip_pose`` carries them.

        :returns: ``(position, (w, x, y, z))``, tuples of floats
        """
        position, rotation = self.arm.pose(self.joints)
        return tuple(position.tolist()), tuple(ep.from_matrix(rotation).tolist())
