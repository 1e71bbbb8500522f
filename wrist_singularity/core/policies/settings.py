"""
The policies' data: their settings and one step's result.

Conventions (``docs/conventions.md``): a policy maps the measured joints
(rad, in the chain's joint order) and the commanded task rates to joint
rates (rad/s).  On a wrist the task rates are the hand's angular velocity
``(p, q, r)`` in the hand frame (rad/s) and the joints ``(psi, theta, phi,
alpha)``.  The robot's kinematics is :attr:`PolicySettings.chain`: anything with
``joint_names`` and a task ``jacobian`` (a
:class:`~wrist_singularity.core.wrist.Wrist` is one).
"""

from dataclasses import dataclass
import math
from typing import NamedTuple, Sequence, Tuple

from wrist_singularity.core import paper
from wrist_singularity.core.arm import Arm
from wrist_singularity.core.checks import non_negative_number, positive_number
from wrist_singularity.core.position_limits import limits_problem, NO_LIMITS
from wrist_singularity.core.singular import DEFAULT_BAND
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist

DEFAULT_REDUNDANCY_RATE = math.pi / 8.0
"""Theta of eq. 7; :class:`~wrist_singularity.core.policies.redundant.RedundantPolicy` says
why this value."""

DEFAULT_MAX_DAMPING = 0.25
"""lambda_max of the damped least squares (:mod:`~wrist_singularity.core.policies.dls`)."""

DEFAULT_DAMPING_MARGIN = 0.2
"""``|cos(theta)|`` below which the damping starts (theta about 78.5 deg)."""

MAX_ORIENTATION_TOLERANCE = 0.2
"""The largest ``orientation_tolerance`` (rad, about 11.5 deg) the controller's parameter range
and the tools' options take."""

NO_RATE_LIMITS = ()
"""Per-joint rate limits that leave ``max_joint_rate`` alone."""


@dataclass(frozen=True)
class PolicySettings:
    """
    Tunables shared by the policies; each policy reads the ones it needs.

    :param max_joint_rate: actuator limit on every joint rate (rad/s)
    :param redundancy_rate: Theta of eq. 7, the fourth joint's rate (rad/s)
    :param max_joint_accel: limit on every joint's rate change (rad/s^2); 0: none
    :param joint_position_limits: lower and upper stop of each joint, flat (rad),
        see :mod:`wrist_singularity.core.position_limits`
    :param max_damping: lambda_max of the damped least squares
    :param damping_margin: the ``|margin|`` below which its damping starts
    :param joint_rate_limits: a limit per joint, first to last (rad/s); a joint's
        limit is the smaller of its own and ``max_joint_rate``; joints beyond the
        list have ``max_joint_rate`` alone
    :param singular_band: singular values of the task Jacobian below this are filtered to
        zero at the singular set, and what they lose is regained by turning off it
        (:mod:`~wrist_singularity.core.singular`)
    :param orientation_tolerance: on an arm, how far the tool's orientation may deviate
        from the commanded one while the tip keeps its path (rad; ``tolerance`` policy)
    :param chain: the robot's kinematics (a :class:`~wrist_singularity.core.wrist.Wrist`)
    """

    max_joint_rate: float = paper.MAX_JOINT_RATE
    redundancy_rate: float = DEFAULT_REDUNDANCY_RATE
    max_joint_accel: float = 0.0
    joint_position_limits: tuple = NO_LIMITS
    max_damping: float = DEFAULT_MAX_DAMPING
    damping_margin: float = DEFAULT_DAMPING_MARGIN
    joint_rate_limits: tuple = NO_RATE_LIMITS
    singular_band: float = DEFAULT_BAND
    orientation_tolerance: float = 0.0
    chain: Wrist = PAPER_WRIST

    def __post_init__(self):
        """Refuse settings the nodes would refuse, with the setting's name."""
        positive_number('max_joint_rate', self.max_joint_rate)
        non_negative_number('redundancy_rate', self.redundancy_rate)
        non_negative_number('max_joint_accel', self.max_joint_accel)
        positive_number('max_damping', self.max_damping)
        positive_number('damping_margin', self.damping_margin)
        positive_number('singular_band', self.singular_band)
        non_negative_number('orientation_tolerance', self.orientation_tolerance)
        for limit in self.joint_rate_limits:
            positive_number('joint_rate_limits', limit)
        reason = limits_problem(self.joint_position_limits, self.chain.joint_names)
        if reason:
            raise ValueError(f'joint_position_limits {reason}')


class PolicyStep(NamedTuple):
    """
    One control step's result (a named tuple: cheap on the hot path).

    :param joint_rates: one rate per joint (rad/s), a tuple of floats
    :param scale: factor the task rates were multiplied by (1 = as commanded)
    :param path_kept: False when the acceleration limit could not be met
        along the commanded direction and the rates were clipped joint by joint
    :param stopped_joint: the joint whose position limit slowed the step, or ''
    :param deviation: the tool's angle from the commanded orientation (rad; the
        ``tolerance`` policy's, 0 for the others)
    :param beyond_reach: a part of the command pointed out of the arm's reach (a straight
        elbow, outward) and was dropped
    """

    joint_rates: Tuple[float, ...]
    scale: float = 1.0
    path_kept: bool = True
    stopped_joint: str = ''
    deviation: float = 0.0
    beyond_reach: bool = False


def arm_settings(arm: Arm, joint_rate_limits: Sequence[float] = NO_RATE_LIMITS,
                 **settings) -> PolicySettings:
    """
    Return the settings for an arm: its URDF's rate and position limits.

    :param arm: an :class:`~wrist_singularity.core.arm.Arm`
    :param joint_rate_limits: a limit per joint (rad/s); a joint's limit is the smaller of
        this and its URDF velocity limit, so it may only lower it
    :param settings: the other :class:`PolicySettings` fields
    :returns: the settings, with ``chain`` the arm
    """
    for limit in joint_rate_limits[:len(arm.velocity_limits)]:
        positive_number('joint_rate_limits', limit)
    caps = arm.lowered_rate_limits(joint_rate_limits)
    settings.setdefault('joint_position_limits', arm.position_limits)
    return PolicySettings(max_joint_rate=max(caps), joint_rate_limits=caps, chain=arm,
                          **settings)
