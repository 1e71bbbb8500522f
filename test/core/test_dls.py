"""
The damped least-squares policy: its damping law, its bound, and its price on the paths.

Far from the singularity it is eq. 2; near it the damping bounds every joint
rate by ``|w| / (2 lambda)``; at a waypoint on the singularity (the paper's
corner, and its mirror) the commanded rate lies in the lost direction and
the wrist stalls there, within every limit, for about 33 s, until it creeps
out and cuts the corner.
"""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.core.kinematics import hand_rates_from_joint_rates, joint_rate_tuple
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.policies import DampedLeastSquaresPolicy, make_policy, PolicySettings
from wrist_singularity.core.simulation import simulate
from wrist_singularity.core.singular import MIN_TASK_RATE

LIMIT = math.radians(60)
MIRROR = paper.MIRRORED_WAYPOINTS
UNLIMITED = PolicySettings(max_joint_rate=1e9)


def test_damping_rises_smoothly_from_zero_to_its_maximum():
    policy = DampedLeastSquaresPolicy(PolicySettings(max_damping=0.3, damping_margin=0.2))
    margins = np.linspace(0.0, 0.3, 301)
    damping = np.array([policy.damping(m) for m in margins])
    assert damping[0] == 0.3
    assert np.all(damping[margins >= 0.2] == 0.0)
    assert np.all(np.diff(damping) <= 0.0)
    assert np.max(np.abs(np.diff(damping))) < 0.03


@settings(deadline=None, max_examples=200)
@given(joints=st.tuples(st.floats(-3.0, 3.0), st.floats(-1.5, 1.5), st.floats(-3.0, 3.0),
                        st.floats(-3.0, 3.0)),
       hand_rates=st.tuples(st.floats(-2.0, 2.0), st.floats(-2.0, 2.0), st.floats(-2.0, 2.0)))
def test_eq2_away_from_the_singularity_and_damped_no_more_than_the_limits_need(joints,
                                                                               hand_rates):
    policy = make_policy('dls', PolicySettings())
    rates = policy.step(joints, hand_rates, 1 / 30).joint_rates
    assert rates[3] == 0.0
    margin = abs(math.cos(joints[1]))
    exact = joint_rate_tuple(joints, hand_rates, 0.0)
    if np.linalg.norm(hand_rates) < MIN_TASK_RATE:
        assert rates == (0.0, 0.0, 0.0, 0.0)  # a command below the threshold is none
    elif margin >= policy.settings.damping_margin or max(map(abs, exact)) <= LIMIT:
        # eq. 2 exactly, time-scaled to the limit, wherever it needs no damping
        ratio = max(1.0, max(map(abs, exact)) / LIMIT)
        np.testing.assert_allclose(rates, np.array(exact) / ratio, rtol=1e-9, atol=1e-12)
    else:
        # damped: never beyond the limit, and the damped inverse, at most lambda_m, amplifies
        # the command by at least 1 / (2 lambda_m) less than... its bound
        assert max(map(abs, rates)) <= LIMIT * (1 + 1e-9)
        lambda_m = policy.damping(margin)
        assert math.hypot(rates[0], rates[2]) <= max(
            LIMIT * math.sqrt(2.0), np.linalg.norm(hand_rates) / (2.0 * lambda_m)) * (1 + 1e-9)


def test_the_lost_direction_is_dropped_at_the_singularity_and_turns_the_wrist_away():
    joints, lost = (0.3, math.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.5)
    policy = make_policy('dls', PolicySettings())
    rates = policy.step(joints, lost, 1 / 30).joint_rates
    produced = hand_rates_from_joint_rates(joints, rates)
    assert abs(produced @ np.array(lost)) < 1e-12  # nothing of the lost direction
    # all of it was dropped: theta turns back from 90 deg at its rate limit, nothing else moves
    assert rates[1] == pytest.approx(-LIMIT)
    np.testing.assert_allclose((rates[0], rates[2]), 0.0, atol=1e-12)
    # a direction the wrist still has (singular value 1) needs no damping within the limits
    kept = policy.step(joints, (0.0, 0.5, 0.0), 1 / 30).joint_rates
    np.testing.assert_allclose(hand_rates_from_joint_rates(joints, kept), (0.0, 0.5, 0.0),
                               atol=1e-12)


def stall(waypoints):
    """
    Return the ROS-free run of dls on a path, its summary, and seconds spent at the corner.

    :param waypoints: the path; its second waypoint is on the singularity
    :returns: ``(trajectory, summary, seconds)``
    """
    trajectory = simulate('dls', follower=PathFollower(waypoints), duration=80.0)
    summary = summarize(trajectory, waypoints, math.radians(30), 6.0, LIMIT)
    near_corner = np.linalg.norm(trajectory.tip - np.array(waypoints[1]), axis=1) < 0.06
    return trajectory, summary, np.sum(near_corner) * (1 / 30)


def test_it_no_longer_stalls_at_a_waypoint_on_the_singularity():
    for waypoints in (paper.WAYPOINTS, MIRROR):
        trajectory, summary, at_corner = stall(waypoints)
        assert np.all(np.isfinite(trajectory.joint_rate_cmd))
        assert not summary.limit_exceeded
        assert summary.max_abs_theta_deg > 89.9
        # before: stuck within 0.6 deg of the corner for more than 30 s, 38.5 s late
        assert at_corner < 1.0
        assert 0.5 < summary.delay < 2.5
        # the price in path, bounded: about 8 deg of the probe's arc (0.33 before, stalled)
        assert 0.3 < summary.max_path_error < 1.0


def test_a_blended_corner_lets_it_through_on_time_at_a_bounded_path_error():
    blend = 0.2
    for waypoints in (paper.WAYPOINTS, MIRROR):
        trajectory = simulate('dls', follower=PathFollower(waypoints, corner_blend=blend))
        summary = summarize(trajectory, waypoints, math.radians(30), 6.0, LIMIT)
        assert summary.delay < 0.1
        assert not summary.limit_exceeded
        # the cut passes inside the corner by less than the blend angle
        assert 0.5 < summary.max_path_error < blend * 6.0
