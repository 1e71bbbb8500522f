"""
Policies that turn commanded task rates into joint rates, one class each.

Conventions as in :mod:`~wrist_singularity.core.policies.settings`.  Every
policy is one class with a ``name`` and a ``step``
(:class:`~wrist_singularity.core.policies.base.Policy`), in a module of its
own; :data:`POLICIES` maps the ``policy`` parameter's values to them, so a
new policy is one new class in one file, added there.  A step never returns
a non-finite number for finite inputs.  The limiting policies (all but
``raw``) keep the rate limits, the joint stops and the acceleration limit
(:mod:`~wrist_singularity.core.policies.limits`).

* 3-axis: ``raw`` (:mod:`.raw`), ``scaled`` (:mod:`.scaled`), ``dls`` (:mod:`.dls`);
* 4-axis: ``redundant`` (:mod:`.redundant`), ``gradient`` (:mod:`.gradient`),
  ``pinv`` (:mod:`.pinv`), ``nullspace`` (:mod:`.nullspace`);
* arm only: ``tolerance`` (:mod:`.tolerance`), the orientation tolerance.
"""

from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.dls import DampedLeastSquaresPolicy
from wrist_singularity.core.policies.gradient import GradientPolicy
from wrist_singularity.core.policies.limits import (acceleration_scale, peak_ratio, RateLimit,
                                                    scale_to_limit)
from wrist_singularity.core.policies.nullspace import NullSpacePolicy
from wrist_singularity.core.policies.pinv import PseudoInversePolicy
from wrist_singularity.core.policies.raw import RawPolicy
from wrist_singularity.core.policies.redundant import RedundantPolicy
from wrist_singularity.core.policies.scaled import ScaledPolicy
from wrist_singularity.core.policies.settings import (DEFAULT_DAMPING_MARGIN, DEFAULT_MAX_DAMPING,
                                                      DEFAULT_REDUNDANCY_RATE, PolicySettings,
                                                      PolicyStep)
from wrist_singularity.core.policies.tolerance import TolerancePolicy

__all__ = ['acceleration_scale', 'DampedLeastSquaresPolicy', 'DEFAULT_DAMPING_MARGIN',
           'DEFAULT_MAX_DAMPING', 'DEFAULT_REDUNDANCY_RATE', 'GradientPolicy', 'make_policy',
           'NullSpacePolicy', 'peak_ratio', 'POLICIES', 'Policy', 'PolicySettings', 'PolicyStep',
           'PseudoInversePolicy', 'RateLimit', 'RawPolicy', 'RedundantPolicy', 'scale_to_limit',
           'ScaledPolicy', 'switch_policy', 'TolerancePolicy', 'WRIST_POLICIES']

POLICIES = {policy.name: policy
            for policy in (RawPolicy, ScaledPolicy, RedundantPolicy, GradientPolicy,
                           PseudoInversePolicy, NullSpacePolicy, DampedLeastSquaresPolicy,
                           TolerancePolicy)}
"""The ``policy`` parameter's values and their classes."""

WRIST_POLICIES = {name: policy for name, policy in POLICIES.items() if policy.runs_on_wrist}
"""The policies that run on a wrist: all but the arm's own."""


def make_policy(name: str, settings: PolicySettings) -> Policy:
    """
    Return a new policy by name.

    :param name: one of :data:`POLICIES`
    :param settings: a :class:`~wrist_singularity.core.policies.settings.PolicySettings`
    :returns: a :class:`~wrist_singularity.core.policies.base.Policy`
    :raises ValueError: for an unknown name, listing the known ones, or a policy the
        settings' chain cannot run, with the reason
    """
    try:
        policy_class = POLICIES[name]
    except KeyError:
        raise ValueError(f"unknown policy '{name}'; choose one of: "
                         + ', '.join(POLICIES)) from None
    reason = policy_class.unsupported(settings.chain)
    if reason:
        raise ValueError(reason)
    return policy_class(settings)


def switch_policy(current: Policy, name: str, settings: PolicySettings) -> Policy:
    """
    Return a new policy that carries on from the current one's last step.

    The new policy starts from the rates the current one commanded last,
    so an acceleration limit holds across the switch.

    :param current: the policy in force
    :param name: one of :data:`POLICIES`
    :param settings: a :class:`~wrist_singularity.core.policies.settings.PolicySettings`
    :returns: the new policy
    :raises ValueError: for an unknown name, listing the known ones, or an unsupported one
    """
    policy = make_policy(name, settings)
    policy.previous_rates = current.previous_rates
    return policy
