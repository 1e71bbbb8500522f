"""
The naive reference policies the benchmark measures the core against.

The same computations as :mod:`wrist_singularity.core.policies`, written the
way one would first write them with numpy: build the Jacobian and invert it
with ``numpy.linalg.inv``, scale with numpy's reductions.  They are the
baseline of the benchmark's core table, which first checks that both give
the same rates.  Conventions as in ``docs/conventions.md``.
"""

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import rot_z
from wrist_singularity.core.policies import GradientPolicy
from wrist_singularity.core.policies.redundant import SIGN_HYSTERESIS


def naive_jacobian(theta, phi):
    """
    Return the 3-axis Jacobian built with numpy's functions.

    :param theta: pitch
    :param phi: roll
    :returns: 3x3 array
    """
    return np.array([
        [-np.sin(theta), 0.0, 1.0],
        [np.cos(theta) * np.sin(phi), np.cos(phi), 0.0],
        [np.cos(theta) * np.cos(phi), -np.sin(phi), 0.0]])


def naive_joint_rates(joints, hand_rates, alpha_rate):
    """
    Return eq. 6's joint rates the naive way: build the Jacobian, invert it.

    :param joints: ``(psi, theta, phi, alpha)``
    :param hand_rates: ``(p, q, r)``
    :param alpha_rate: the fourth joint's rate
    :returns: joint rates (4,)
    """
    theta, phi, alpha = joints[1], joints[2], joints[3]
    jacobian = naive_jacobian(theta, phi)
    before_alpha = rot_z(alpha) @ np.asarray(hand_rates) - np.array([0.0, 0.0, alpha_rate])
    return np.append(np.linalg.inv(jacobian) @ before_alpha, alpha_rate)


def naive_scaled(rates, limit):
    """
    Return rates divided down to the limit, numpy style.

    :param rates: joint rates
    :param limit: the largest magnitude
    :returns: rates
    """
    peak = np.max(np.abs(rates))
    return rates * (limit / peak) if peak > limit else rates


def naive_margin(joints, hand_rates, alpha_rate, settings):
    """
    Return the gradient policy's index, rolled out with the naive rates.

    :param joints: ``(psi, theta, phi, alpha)``
    :param hand_rates: ``(p, q, r)``
    :param alpha_rate: the fourth joint's rate
    :param settings: PolicySettings
    :returns: smallest cos(theta)^2 over the rollout
    """
    policy = GradientPolicy
    state = np.array(joints, dtype=float)
    margin = np.cos(state[1]) ** 2
    for _ in range(policy.STEPS):
        rates = naive_scaled(naive_joint_rates(state, hand_rates, alpha_rate),
                             settings.max_joint_rate)
        state = state + policy.HORIZON / policy.STEPS * rates
        margin = min(margin, np.cos(state[1]) ** 2)
    return margin


NAIVE = ('raw', 'scaled', 'redundant', 'gradient', 'pinv', 'dls')
"""The policies with a naive version here."""


def naive_step(policy, joints, hand_rates, settings, memory):
    """
    Return one policy step computed the naive way, with numpy matrix inversion.

    The 4-axis policies' guard on time and dls's escape from the singularity
    are left out: compare where they do not act (rates within the limits,
    ``|cos(theta)|`` above ``damping_margin``).

    :param policy: policy name
    :param joints: ``(psi, theta, phi, alpha)``
    :param hand_rates: ``(p, q, r)``
    :param settings: PolicySettings
    :param memory: a dict the stateful policies keep their state in: eq. 7's sign, the
        gradient policy's last ``alpha_dot``, change and gain
    :returns: joint rates (4,)
    """
    moving = np.any(np.asarray(hand_rates) != 0.0)
    alpha_rate = 0.0
    if policy == 'redundant' and moving:
        sign = memory.get('sign', 1.0 if np.sin(joints[2]) >= 0.0 else -1.0)
        if np.sin(joints[2]) * sign < -np.sin(SIGN_HYSTERESIS):
            sign = -sign
        memory['sign'] = sign
        alpha_rate = -settings.redundancy_rate * sign
    if policy == 'gradient' and moving:
        alpha_rate = naive_ascent(joints, hand_rates, settings, memory)
    memory['alpha_rate'] = alpha_rate
    if policy == 'dls':
        return naive_scaled(naive_damped(joints, hand_rates, settings), settings.max_joint_rate)
    if policy == 'pinv':
        jacobian = np.column_stack([rot_z(joints[3]).T @ naive_jacobian(joints[1], joints[2]),
                                    (0.0, 0.0, 1.0)])
        return naive_scaled(np.linalg.pinv(jacobian) @ np.asarray(hand_rates),
                            settings.max_joint_rate)
    rates = naive_joint_rates(joints, hand_rates, alpha_rate)
    return rates if policy == 'raw' else naive_scaled(rates, settings.max_joint_rate)


def naive_damped(joints, hand_rates, settings):
    """
    Return the damped least-squares rates with numpy matrix inversion.

    :param joints: ``(psi, theta, phi, alpha)``
    :param hand_rates: ``(p, q, r)``
    :param settings: PolicySettings
    :returns: joint rates (4,)
    """
    theta, phi, alpha = joints[1], joints[2], joints[3]
    jacobian = naive_jacobian(theta, phi)
    margin = abs(np.cos(theta))
    damping_squared = 0.0
    if margin < settings.damping_margin:
        damping_squared = settings.max_damping ** 2 * (1 - (margin / settings.damping_margin) ** 2)
    inverse = jacobian.T @ np.linalg.inv(jacobian @ jacobian.T + damping_squared * np.eye(3))
    return np.append(inverse @ (rot_z(alpha) @ np.asarray(hand_rates)), 0.0)


def naive_ascent(joints, hand_rates, settings, memory):
    """
    Return the gradient policy's next ``alpha_dot``, numpy style.

    :param joints: ``(psi, theta, phi, alpha)``
    :param hand_rates: ``(p, q, r)``
    :param settings: PolicySettings
    :param memory: the last ``alpha_dot``, the last change and the ascent's gain
    :returns: the next ``alpha_dot``
    """
    policy = GradientPolicy
    alpha_rate = memory.get('alpha_rate', 0.0)
    ahead = naive_margin(joints, hand_rates, alpha_rate + policy.PROBE, settings)
    back = naive_margin(joints, hand_rates, alpha_rate - policy.PROBE, settings)
    gradient = (ahead - back) / (2 * policy.PROBE)
    if (abs(ahead - back) < policy.SADDLE
            and ahead > naive_margin(joints, hand_rates, alpha_rate, settings) + policy.SADDLE):
        gradient = -np.sign(np.sin(joints[2])) or -1.0
    jacobian = np.column_stack([rot_z(joints[3]).T @ naive_jacobian(joints[1], joints[2]),
                                (0.0, 0.0, 1.0)])
    null = np.linalg.svd(jacobian)[2][-1]
    most = policy.MAX_ALPHA_ACCEL * paper.PERIOD * min(1.0, abs(null[3]) / np.max(np.abs(null)))
    change = np.clip(policy.ETA * gradient * paper.PERIOD, -most, most)
    last, gain = memory.get('change', 0.0), memory.get('gain', 1.0)
    gain = max(policy.LEAST_GAIN, gain / 2) if change * last < 0 else min(1.0, 2 * gain)
    memory['change'], memory['gain'] = change * gain, gain
    return float(np.clip(alpha_rate + change * gain, -policy.MAX_ALPHA_RATE,
                         policy.MAX_ALPHA_RATE))
