"""The policies: eq. 2 raw, time scaling, and eq. 7 redundancy."""

import math

import numpy as np
import pytest

from wrist_singularity.core.kinematics import hand_rates_from_joint_rates, joint_rates
from wrist_singularity.core.policies import (acceleration_scale, make_policy, PolicySettings,
                                             RawPolicy, RedundantPolicy, scale_to_limit,
                                             ScaledPolicy, WRIST_POLICIES as POLICIES)

LIMIT = math.radians(60)
SETTINGS = PolicySettings(max_joint_rate=LIMIT, redundancy_rate=math.radians(20))
NEAR_SINGULAR = (math.pi / 2, math.radians(89.0), 0.3, 0.0)
HAND_RATES = (0.1, 0.2, -math.radians(30))


def test_registry_names_the_three_paper_policies():
    assert set(POLICIES) >= {'raw', 'scaled', 'redundant'}
    for name, policy_class in POLICIES.items():
        assert make_policy(name, SETTINGS).name == name
        assert policy_class.name == name


def test_unknown_policy_names_the_known_ones():
    with pytest.raises(ValueError, match='raw, scaled, redundant'):
        make_policy('fast', SETTINGS)


def test_raw_is_eq2_and_exceeds_the_limit_near_the_singularity():
    step = RawPolicy(SETTINGS).step(NEAR_SINGULAR, HAND_RATES, 1 / 30)
    np.testing.assert_allclose(step.joint_rates, joint_rates(NEAR_SINGULAR, HAND_RATES))
    assert step.scale == 1.0
    assert np.max(np.abs(step.joint_rates)) > 10 * LIMIT


def test_raw_is_finite_exactly_at_the_singularity():
    rates = RawPolicy(SETTINGS).step((0, math.pi / 2, 0, 0), HAND_RATES, 1 / 30).joint_rates
    assert np.all(np.isfinite(rates))


def test_scaled_keeps_direction_and_limit():
    raw = joint_rates(NEAR_SINGULAR, HAND_RATES)
    step = ScaledPolicy(SETTINGS).step(NEAR_SINGULAR, HAND_RATES, 1 / 30)
    assert np.max(np.abs(step.joint_rates)) == pytest.approx(LIMIT)
    assert step.scale == pytest.approx(LIMIT / np.max(np.abs(raw)))
    np.testing.assert_allclose(step.joint_rates, raw * step.scale)
    hand = hand_rates_from_joint_rates(NEAR_SINGULAR, step.joint_rates)
    np.testing.assert_allclose(hand, np.array(HAND_RATES) * step.scale, atol=1e-9)


def test_scaled_leaves_slow_rates_alone():
    joints = (0.0, 0.2, 0.1, 0.0)
    step = ScaledPolicy(SETTINGS).step(joints, (0.0, 0.1, 0.0), 1 / 30)
    assert step.scale == 1.0
    np.testing.assert_allclose(step.joint_rates, joint_rates(joints, (0.0, 0.1, 0.0)))


@pytest.mark.parametrize('phi, sign', [(0.3, -1.0), (0.0, -1.0), (-0.3, 1.0)])
def test_redundant_eq7_sign_law(phi, sign):
    joints = (0.2, 0.3, phi, 0.4)
    step = RedundantPolicy(SETTINGS).step(joints, HAND_RATES, 1 / 30)
    assert step.joint_rates[3] == pytest.approx(sign * SETTINGS.redundancy_rate)
    hand = hand_rates_from_joint_rates(joints, step.joint_rates)
    np.testing.assert_allclose(hand, HAND_RATES, atol=1e-9)


def test_redundant_guard_keeps_the_time_with_another_exact_solution_when_eq7_would_scale():
    eq7 = joint_rates(NEAR_SINGULAR, HAND_RATES, -math.radians(20))
    assert np.max(np.abs(eq7)) > 5 * LIMIT
    step = RedundantPolicy(SETTINGS).step(NEAR_SINGULAR, HAND_RATES, 1 / 30)
    assert np.max(np.abs(step.joint_rates)) <= LIMIT + 1e-12
    assert step.scale == 1.0
    np.testing.assert_allclose(hand_rates_from_joint_rates(NEAR_SINGULAR, step.joint_rates),
                               HAND_RATES, atol=1e-9)


def test_scale_to_limit():
    rates, scale = scale_to_limit(np.array([2.0, -4.0, 1.0]), 2.0)
    np.testing.assert_allclose(rates, [1.0, -2.0, 0.5])
    assert scale == 0.5


def test_redundant_rests_when_the_hand_rests():
    step = RedundantPolicy(SETTINGS).step((0.2, 0.3, 0.1, 0.4), (0.0, 0.0, 0.0), 1 / 30)
    np.testing.assert_array_equal(step.joint_rates, np.zeros(4))


def test_acceleration_scale_keeps_direction_when_it_can():
    assert acceleration_scale((1.0, 0.5), (0.0, 0.0), 0.5) == pytest.approx(0.5)
    assert acceleration_scale((1.0, 0.5), (0.9, 0.45), 0.5) == 1.0
    assert acceleration_scale((0.0, 1.0), (1.0, 0.0), 0.1) is None
    assert acceleration_scale((1.0, -1.0), (0.5, 0.5), 0.1) is None


def test_ramp_down_within_the_acceleration_limit_when_the_hand_stops():
    policy = make_policy('scaled', PolicySettings(max_joint_accel=3.0))
    joints = (0.0, 0.2, 0.1, 0.0)
    for _ in range(30):
        moving = policy.step(joints, (0.0, 0.5, 0.0), 1 / 30)
    cruise = 0.5 * math.cos(0.1)
    assert moving.joint_rates[1] == pytest.approx(cruise, rel=1e-9)
    speeds = []
    for _ in range(10):
        step = policy.step(joints, (0.0, 0.0, 0.0), 1 / 30)
        speeds.append(abs(step.joint_rates[1]))
    assert speeds[0] == pytest.approx(cruise - 0.1)
    assert speeds[-1] == 0.0


@pytest.mark.parametrize('name', ['scaled', 'redundant', 'gradient', 'dls'])
def test_a_joint_with_its_own_lower_limit_is_held_to_it_and_the_path_kept(name):
    theta_limit = math.radians(10)
    settings = PolicySettings(max_joint_rate=LIMIT, redundancy_rate=math.radians(20),
                              joint_rate_limits=(LIMIT, theta_limit, LIMIT, LIMIT))
    joints, hand = (0.2, 0.3, 0.4, 0.0), (0.3, math.radians(30), 0.1)
    free = make_policy(name, PolicySettings(max_joint_rate=LIMIT,
                                            redundancy_rate=math.radians(20)))
    step = make_policy(name, settings).step(joints, hand, 1 / 30)
    wanted = free.step(joints, hand, 1 / 30).joint_rates
    assert abs(wanted[1]) > theta_limit  # without its own limit theta would go faster
    assert abs(step.joint_rates[1]) == pytest.approx(theta_limit)
    assert np.max(np.abs(step.joint_rates)) <= LIMIT + 1e-12
    if name in ('scaled', 'dls'):  # the 4-axis ones may take another exact solution
        np.testing.assert_allclose(step.joint_rates, np.array(wanted) * step.scale, rtol=1e-9)
    produced = hand_rates_from_joint_rates(joints, step.joint_rates)
    if name != 'dls':
        np.testing.assert_allclose(produced, np.array(hand) * step.scale, atol=1e-9)


def test_max_joint_rate_stays_the_cap_over_larger_per_joint_limits():
    settings = PolicySettings(max_joint_rate=LIMIT, joint_rate_limits=(10.0,) * 4)
    step = ScaledPolicy(settings).step(NEAR_SINGULAR, HAND_RATES, 1 / 30)
    assert np.max(np.abs(step.joint_rates)) == pytest.approx(LIMIT)
