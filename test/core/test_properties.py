"""Property tests of the core (hypothesis): random joints and hand rates."""

import math
import warnings

from hypothesis import given, settings, strategies as st
import numpy as np

from wrist_singularity.core import euler_parameters as ep
from wrist_singularity.core.geometry import all_finite
from wrist_singularity.core.kinematics import hand_rates_from_joint_rates, joint_rates
from wrist_singularity.core.policies import (make_policy, PolicySettings, scale_to_limit,
                                             WRIST_POLICIES as POLICIES)
from wrist_singularity.core.singular import EXACT, MIN_TASK_RATE
from wrist_singularity.core.wrist import PAPER_WRIST

ANGLE = st.floats(-4 * math.pi, 4 * math.pi, allow_nan=False)
RATE = st.floats(-100.0, 100.0, allow_nan=False)
JOINTS = st.tuples(ANGLE, ANGLE, ANGLE, ANGLE)
HAND_RATES = st.tuples(RATE, RATE, RATE)
NEAR_SINGULAR = st.tuples(ANGLE, st.sampled_from([math.pi / 2, -math.pi / 2]).flatmap(
    lambda centre: st.floats(centre - 1e-6, centre + 1e-6)), ANGLE, ANGLE)
LIMITS = st.floats(1e-3, 100.0)
SETTINGS = {'deadline': None, 'max_examples': 300}
ANY_FLOAT = st.one_of(st.floats(), st.sampled_from([0.0, -0.0, math.inf, -math.inf, math.nan,
                                                    1.7976931348623157e308, 5e-324]))
NUMBERS = st.lists(st.one_of(ANY_FLOAT, ANY_FLOAT.map(np.float64),
                             st.floats(width=32).map(np.float32), st.integers(-10**6, 10**6)),
                   max_size=6)
CASES = {'policy steps': 0, 'direction checks': 0, 'Jacobian checks': 0,
         'long integrations': 0}


@settings(**SETTINGS)
@given(joints=st.one_of(JOINTS, NEAR_SINGULAR), hand_rates=HAND_RATES, limit=LIMITS,
       theta_rate=st.floats(0.0, 100.0))
def test_every_policy_returns_finite_rates_within_its_limit(joints, hand_rates, limit,
                                                            theta_rate):
    configuration = PolicySettings(max_joint_rate=limit, redundancy_rate=theta_rate)
    for name in POLICIES:
        step = make_policy(name, configuration).step(joints, hand_rates, 1 / 30)
        assert np.all(np.isfinite(step.joint_rates)), (name, step)
        assert 0.0 < step.scale <= 1.0
        if name != 'raw':
            assert np.max(np.abs(step.joint_rates)) <= limit * (1 + 1e-12)
    CASES['policy steps'] += len(POLICIES)


@settings(**SETTINGS)
@given(joints=st.one_of(JOINTS, NEAR_SINGULAR), hand_rates=HAND_RATES, limit=LIMITS)
def test_scaled_keeps_the_direction_of_eq_2(joints, hand_rates, limit):
    joints = (*joints[:3], 0.0)
    if PAPER_WRIST.least_singular_value(joints) <= EXACT:
        return  # on the singular set each turns off it its own way (test_singular_starts.py)
    if np.linalg.norm(hand_rates) < MIN_TASK_RATE:
        return  # below the threshold the core commands nothing (test_checks.py)
    exact = PAPER_WRIST.joint_rates(joints, hand_rates, 0.0)
    scaled = make_policy('scaled', PolicySettings(max_joint_rate=limit)).step(
        joints, hand_rates, 1 / 30)
    np.testing.assert_allclose(scaled.joint_rates, np.array(exact) * scaled.scale,
                               rtol=1e-9, atol=1e-12 * limit)  # an SVD there: 1e-18 for 0
    CASES['direction checks'] += 1


@settings(**SETTINGS)
@given(joints=JOINTS, hand_rates=HAND_RATES, alpha_rate=RATE)
def test_joint_rates_produce_the_hand_rates_away_from_the_singularity(joints, hand_rates,
                                                                      alpha_rate):
    if abs(math.cos(joints[1])) < 1e-3:
        return
    rates = joint_rates(joints, hand_rates, alpha_rate)
    np.testing.assert_allclose(hand_rates_from_joint_rates(joints, rates), hand_rates,
                               atol=1e-6 * (1 + np.max(np.abs(rates))))
    CASES['Jacobian checks'] += 1


@settings(deadline=None, max_examples=20)
@given(rates=st.tuples(RATE, RATE, RATE), steps=st.integers(1000, 5000))
def test_quaternion_stays_unit_over_long_integrations(rates, steps):
    e = ep.identity()
    for _ in range(steps):
        e = ep.integrate(e, rates, 1 / 30)
    assert abs(np.linalg.norm(e) - 1.0) < 1e-12
    CASES['long integrations'] += 1


def test_record_the_property_cases(reliability):
    assert all(count > 0 for count in CASES.values()), CASES
    reliability('property tests: random joints (some within 1e-6 rad of theta = +-90 deg), '
                'hand rates up to 100 rad/s, limits, Theta', sum(CASES.values()),
                ', '.join(f'{count} {name}' for name, count in CASES.items())
                + ': all finite, limits kept, scaled along the direction of eq. 2, '
                '|e| = 1 to 1e-12 after up to 5,000 steps', 'nothing')


@settings(deadline=None, max_examples=100)
@given(start=JOINTS, commands=st.lists(HAND_RATES, min_size=2, max_size=20),
       accel=st.floats(0.01, 100.0))
def test_limiting_policies_keep_the_acceleration_limit(start, commands, accel):
    dt = 1 / 30
    configuration = PolicySettings(max_joint_accel=accel)
    for name in ('scaled', 'redundant', 'gradient', 'dls'):
        policy = make_policy(name, configuration)
        previous = None
        for hand_rates in commands:
            rates = np.array(policy.step(start, hand_rates, dt).joint_rates)
            assert np.max(np.abs(rates)) <= configuration.max_joint_rate * (1 + 1e-12)
            if previous is not None:
                assert np.max(np.abs(rates - previous)) <= accel * dt * (1 + 1e-9) + 1e-12
            previous = rates


@settings(**SETTINGS)
@given(values=NUMBERS)
def test_all_finite_is_math_isfinite_of_each_without_a_warning(values):
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        assert all_finite(values) == all(math.isfinite(value) for value in values)
        assert all_finite(tuple(values)) == all_finite(values)


@settings(**SETTINGS)
@given(rates=st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=4),
       limit=st.one_of(LIMITS, st.integers(1, 5)), as_array=st.booleans())
def test_one_limit_scales_to_its_peak_rate_or_leaves_the_rates(rates, limit, as_array):
    given_rates = np.array(rates) if as_array else tuple(rates)
    scaled, scale = scale_to_limit(given_rates, limit)
    peak = max(abs(rate) for rate in rates)
    assert all(type(rate) is float for rate in scaled)
    if peak <= limit:
        assert (scaled, scale) == (tuple(rates), 1.0)
    else:
        assert scale == limit / peak
        assert scaled == tuple(rate * scale for rate in rates)
