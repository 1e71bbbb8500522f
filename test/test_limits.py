"""Joint acceleration limits, and the hand's acceleration at waypoints."""

import math

import numpy as np
import pytest

from wrist_singularity.analysis import summarize
from wrist_singularity.kinematics import rot_z
from wrist_singularity.path import DEFAULT_WAYPOINTS, PathFollower, rotate
from wrist_singularity.policies import PolicySettings
from wrist_singularity.simulation import PAPER_PERIOD, simulate

LIMIT = math.radians(60)


def test_hand_accel_ramps_and_still_lands_on_the_waypoints():
    follower = PathFollower(hand_accel=1.0)
    rotation = rot_z(math.pi / 2)
    tip, applied, speeds = np.array([0.0, 6.0, 0.0]), np.zeros(3), []
    for _ in range(600):
        if follower.done:
            break
        command = follower.command(tip, rotation, PAPER_PERIOD)
        tip = rotate(tip, applied * PAPER_PERIOD)
        applied = rotation @ command.hand_rates
        speeds.append(np.linalg.norm(applied))
    assert follower.done
    # the cross-track correction adds a little to the along-path speed
    assert np.max(np.diff(speeds)) <= 1.0 * PAPER_PERIOD * 1.01
    assert max(speeds) == pytest.approx(math.radians(30), rel=1e-9)


def test_acceleration_limits_kept_and_path_kept_with_a_hand_ramp():
    for policy in ('scaled', 'redundant', 'gradient'):
        trajectory = simulate(policy, settings=PolicySettings(max_joint_accel=5.0),
                              follower=PathFollower(hand_accel=1.0), duration=25.0)
        summary = summarize(trajectory, DEFAULT_WAYPOINTS, math.radians(30), 6.0, LIMIT)
        change = np.max(np.abs(np.diff(trajectory.joint_rate_cmd, axis=0)))
        assert change <= 5.0 * PAPER_PERIOD * (1 + 1e-9), policy
        assert not summary.limit_exceeded, policy
        assert summary.arrival_time is not None, policy
        assert summary.max_path_error < 0.03, policy
        assert summary.max_abs_theta_deg <= 90.0 + 1e-6, policy


def test_without_the_hand_ramp_the_limited_scaled_wrist_flips():
    trajectory = simulate('scaled', settings=PolicySettings(max_joint_accel=5.0), duration=25.0)
    summary = summarize(trajectory, DEFAULT_WAYPOINTS, math.radians(30), 6.0, LIMIT)
    assert summary.max_abs_theta_deg > 170.0
