"""
A reference of MoveIt Servo's singularity rule, written from its published algorithm.

MoveIt Servo (moveit_servo, ``velocityScalingFactorForSingularity`` in
``src/utils/common.cpp``; defaults in ``config/servo_parameters.yaml``) turns
a Cartesian command into joint rates by the pseudo-inverse, then scales it
down by the Jacobian's condition number ``k = s_max / s_min``:

* it finds the direction toward the singularity: the last left singular
  vector ``u``, signed so that a small step ``J^+ u / 100`` raises ``k``;
* moving toward it (``u . twist > 0``) the upper threshold is
  ``hard_stop_singularity_threshold``; moving away it is
  ``lower + (hard - lower) * leaving_singularity_threshold_multiplier``;
* between ``lower_singularity_threshold`` and the upper threshold the command
  is scaled by ``1 - (k - lower) / (upper - lower)``; at or past the upper
  threshold it halts (``HALT_FOR_SINGULARITY``, scale 0);
* the joint rates are then scaled together so that none exceeds its limit.

This is a reference for comparison, not part of the package: it is written
here from that description, no code of moveit_servo is used.
"""

import math

import numpy as np

from wrist_singularity.core.policies.settings import PolicyStep

LOWER_SINGULARITY_THRESHOLD = 17.0
HARD_STOP_SINGULARITY_THRESHOLD = 30.0
LEAVING_SINGULARITY_THRESHOLD_MULTIPLIER = 2.0
"""moveit_servo's defaults (``servo_parameters.yaml``)."""

HALT_FOR_SINGULARITY = 'halt for singularity'


def condition_number(matrix: np.ndarray) -> float:
    """
    Return ``s_max / s_min`` of a matrix, inf when it has lost rank.

    :param matrix: the Jacobian
    :returns: the condition number
    """
    values = np.linalg.svd(matrix, compute_uv=False)
    return math.inf if values[-1] <= 0.0 else float(values[0] / values[-1])


class ServoRule:
    """
    The pseudo-inverse under MoveIt Servo's singularity scaling and its joint-rate limit.

    :param arm: the :class:`~wrist_singularity.core.arm.Arm`
    :param caps: each joint's rate limit (rad/s)
    """

    name = 'servo'

    def __init__(self, arm, caps):
        self.arm = arm
        self.caps = np.asarray(caps, dtype=float)
        self.halted = False
        self.status = ''
        """HALT_FOR_SINGULARITY once it has halted."""

    def scale(self, joints: np.ndarray, twist: np.ndarray) -> float:
        """
        Return Servo's singularity scale for a command at the joints.

        :param joints: measured joints
        :param twist: the command
        :returns: in ``[0, 1]``
        """
        jacobian = self.arm.task_jacobian(joints)
        u, values, _ = np.linalg.svd(jacobian)
        if values[-1] <= 0.0:
            return 0.0
        current = float(values[0] / values[-1])
        toward = u[:, len(values) - 1]
        nudged = joints + np.linalg.pinv(jacobian) @ (toward / 100.0)
        if current >= condition_number(self.arm.task_jacobian(nudged)):
            toward = -toward
        lower, hard = LOWER_SINGULARITY_THRESHOLD, HARD_STOP_SINGULARITY_THRESHOLD
        approaching = float(toward @ twist) > 0.0
        upper = hard if approaching else (
            lower + (hard - lower) * LEAVING_SINGULARITY_THRESHOLD_MULTIPLIER)
        if lower < current < upper:
            return 1.0 - (current - lower) / (upper - lower)
        if current >= upper:
            return 0.0
        return 1.0

    def step(self, joints, twist, dt) -> PolicyStep:
        """
        Return Servo's joint rates for the command.

        :param joints: measured joints
        :param twist: the command (6,)
        :param dt: the period (s), unused
        :returns: a :class:`~wrist_singularity.core.policies.PolicyStep`
        """
        joints = np.asarray(joints, dtype=float)
        twist = np.asarray(twist, dtype=float)
        scale = self.scale(joints, twist)
        self.halted = scale == 0.0
        if self.halted:
            # kept once set: the run's outcome says it halted, though it crept on after
            self.status = HALT_FOR_SINGULARITY
            return PolicyStep((0.0,) * len(joints), 0.0)
        rates = scale * (np.linalg.pinv(self.arm.task_jacobian(joints)) @ twist)
        ratio = float(np.max(np.abs(rates) / self.caps))
        if ratio > 1.0:
            rates, scale = rates / ratio, scale / ratio
        return PolicyStep(tuple(rates.tolist()), scale)
