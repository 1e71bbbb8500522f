"""
Joint position limits: the plant's stops, and the controller keeping clear of them.

On the paper's path, each limit set so that the path needs more than it
allows: the limiting policies halt the wrist on the path at the stop
instead of driving into it, and a fourth joint at its stop hands its share
to the other three.
"""

import math

import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.core.policies import make_policy, PolicySettings
from wrist_singularity.core.position_limits import (braking_rate, limits_in_degrees,
                                                    limits_problem, NO_LIMITS, PositionLimits)
from wrist_singularity.core.simulation import simulate
from wrist_singularity.core.wrist_model import WristModel

LIMIT = math.radians(60)
FREE = (-math.pi, math.pi)


def run(policy, flat, max_joint_accel=0.0):
    """
    Return the ROS-free trajectory and summary with the same stops in plant and policy.

    :param policy: policy name
    :param flat: limits
    :param max_joint_accel: acceleration limit (rad/s^2)
    :returns: ``(trajectory, summary)``
    """
    settings = PolicySettings(joint_position_limits=flat, max_joint_accel=max_joint_accel)
    trajectory = simulate(policy, settings=settings, model=WristModel(position_limits=flat),
                          duration=15.0)
    return trajectory, summarize(trajectory, paper.WAYPOINTS, math.radians(30), 6.0, LIMIT)


def beyond(trajectory, flat):
    """
    Return how far (rad) any joint went past a stop; <= 0 when none did.

    :param trajectory: a Trajectory
    :param flat: limits
    :returns: the largest excess
    """
    lower, upper = np.array(flat[0::2]), np.array(flat[1::2])
    return float(np.max(np.maximum(trajectory.joints - upper, lower - trajectory.joints)))


@pytest.mark.parametrize('flat, reason', [
    ((0.0, 1.0), 'needs 8 numbers'),
    (limits_in_degrees(theta=(10, -10)), 'lower limit of theta below its upper'),
    ((math.nan,) + NO_LIMITS[1:], 'finite'),
])
def test_unusable_limits_say_why(flat, reason):
    assert reason in limits_problem(flat)
    with pytest.raises(ValueError, match=reason):
        PositionLimits(flat)


def test_the_model_stops_a_joint_and_does_not_wrap_it():
    flat = limits_in_degrees(psi=(0, 170))
    model = WristModel(position_limits=flat)
    for _ in range(120):
        model.step((LIMIT, 0.0, 0.0, LIMIT), paper.PERIOD)
    assert model.joints[0] == pytest.approx(math.radians(170))
    assert model.rates[0] == 0.0
    # alpha is continuous: 240 deg on from 0, wrapped to -120 deg
    assert math.degrees(model.joints[3]) == pytest.approx(-120.0)
    assert model.stops > 0
    with pytest.raises(ValueError, match='outside'):
        WristModel(initial_joints=(math.radians(-10), 0, 0, 0), position_limits=flat)


def test_continuous_joints_wrap():
    model = WristModel()
    for _ in range(240):
        model.step((LIMIT, 0.0, 0.0, 0.0), paper.PERIOD)
    assert -math.pi <= model.joints[0] < math.pi
    assert model.stops == 0


@pytest.mark.parametrize('policy', ['scaled', 'redundant', 'gradient'])
@pytest.mark.parametrize('accel', [0.0, 5.0])
def test_a_psi_stop_halts_the_wrist_on_the_path(policy, accel):
    # The paper's corner needs psi to swing 90 deg, to 0 or 180 deg; stops at 60
    # and 150 deg forbid both.
    flat = limits_in_degrees(psi=(60, 150))
    trajectory, summary = run(policy, flat, accel)
    _, free = run(policy, NO_LIMITS, accel)
    assert beyond(trajectory, flat) <= 1e-9
    assert summary.arrival_time is None
    assert min(abs(math.degrees(trajectory.joints[-1, 0]) - stop) for stop in (60, 150)) < 0.5
    # halted where the path is, not pushed off it
    # (with the acceleration limit, braking for the stop costs a little: 0.007 measured)
    assert summary.max_path_error <= free.max_path_error + (1e-3 if accel == 0.0 else 0.01)
    assert np.all(np.abs(trajectory.joint_rate_cmd[-30:, :3]) < 1e-6)


def test_a_theta_stop_before_the_singularity_halts_the_scaled_wrist_there():
    flat = limits_in_degrees(theta=(-80, 80))
    trajectory, summary = run('scaled', flat)
    assert beyond(trajectory, flat) <= 1e-9
    assert summary.max_abs_theta_deg == pytest.approx(80.0, abs=1e-6)
    assert summary.max_path_error < 1e-3


@pytest.mark.parametrize('policy', ['redundant', 'gradient'])
def test_a_fourth_joint_at_its_stop_hands_over_to_the_others(policy):
    free_run, free = run(policy, NO_LIMITS)
    flat = limits_in_degrees(alpha=(-90, 90))
    trajectory, summary = run(policy, flat)
    assert math.degrees(np.min(free_run.joints[:, 3])) < -130.0
    assert beyond(trajectory, flat) <= 1e-9
    assert math.degrees(np.min(trajectory.joints[:, 3])) == pytest.approx(-90.0, abs=0.5)
    assert summary.arrival_time is not None
    assert summary.max_path_error < 0.01
    assert not summary.limit_exceeded


def test_limits_in_degrees_name_the_joints():
    flat = limits_in_degrees(psi=(60, 150))
    assert flat[:2] == pytest.approx((math.radians(60), math.radians(150)))
    assert flat[2:] == NO_LIMITS[2:]
    with pytest.raises(ValueError, match='no joints named'):
        limits_in_degrees(elbow=(0, 1))


BEYOND = (1.0, 0.3, 0.0, 0.0)
"""psi at 57 deg, beyond a stop of 30 deg set while it stood there."""


@pytest.mark.parametrize('policy', ['scaled', 'dls', 'redundant', 'gradient', 'pinv',
                                    'nullspace'])
def test_a_joint_already_beyond_its_stop_is_only_moved_back_inside(policy):
    settings = PolicySettings(joint_position_limits=limits_in_degrees(psi=(-30, 30)))
    rng = np.random.default_rng(33)
    inward = 0
    for hand_rates in rng.uniform(-0.5, 0.5, (40, 3)):
        rates = make_policy(policy, settings).step(BEYOND, hand_rates, 1 / 30).joint_rates
        assert rates[0] <= 0.0, (hand_rates, rates)
        inward += rates[0] < 0.0
    assert inward > 0  # back inside is allowed, not only standing still


def test_the_plant_leaves_a_joint_beyond_a_new_stop_where_it_is_and_lets_it_back():
    model = WristModel(initial_joints=BEYOND)
    model.limits = PositionLimits(limits_in_degrees(psi=(-30, 30)))
    model.step((0.5, 0.0, 0.0, 0.0), 1 / 30)
    # before: clamped onto the stop in one step, a jump of 27 deg
    assert model.joints[0] == pytest.approx(1.0) and model.rates[0] == 0.0
    model.step((-0.5, 0.0, 0.0, 0.0), 1 / 30)
    assert model.joints[0] == pytest.approx(1.0 - 0.5 / 30)


@pytest.mark.parametrize('dt, accel', [(0.005, 10.0), (0.001, 7.5), (1 / 30, 5.0), (0.005, 50.0)])
def test_a_joint_braked_from_the_stop_bound_stops_at_the_stop_within_the_limit(dt, accel):
    # the continuous bound sqrt(2 a room) let a KR 6's A4 reach 0.08 rad/s a step before its
    # stop, where the stop took it to 0 in one step: 16 rad/s^2 against 10. From the bound,
    # braked by a dt a step and never faster than the bound, the joint stops at the stop, each
    # step's bound at least the last rate less a dt
    change = accel * dt
    rng = np.random.default_rng(7)
    for room in np.concatenate([rng.uniform(0.0, 0.5, 200), [0.0, 1e-9, change * dt]]):
        rate = float(braking_rate(np.array([room]), dt, accel)[0])
        assert rate <= room / dt + 1e-12
        while rate > 1e-12:
            room -= rate * dt
            assert room >= -1e-12
            bound = float(braking_rate(np.array([max(room, 0.0)]), dt, accel)[0])
            assert bound >= rate - change - 1e-9
            rate = min(rate, bound)
    assert braking_rate(np.array([math.inf]), dt, accel)[0] == math.inf
