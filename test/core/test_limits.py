"""Joint acceleration limits, with and without the hand's ramp at waypoints."""

import math

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.policies import PolicySettings
from wrist_singularity.core.simulation import simulate

LIMIT = math.radians(60)


def test_acceleration_limits_kept_and_path_kept_with_a_hand_ramp():
    for policy in ('scaled', 'redundant', 'gradient'):
        trajectory = simulate(policy, settings=PolicySettings(max_joint_accel=5.0),
                              follower=PathFollower(hand_accel=1.0), duration=25.0)
        summary = summarize(trajectory, paper.WAYPOINTS, math.radians(30), 6.0, LIMIT)
        change = np.max(np.abs(np.diff(trajectory.joint_rate_cmd, axis=0)))
        assert change <= 5.0 * paper.PERIOD * (1 + 1e-9), policy
        assert not summary.limit_exceeded, policy
        assert summary.arrival_time is not None, policy
        assert summary.max_path_error < 0.03, policy
        assert summary.max_abs_theta_deg <= 90.0 + 1e-6, policy


def test_without_the_hand_ramp_the_limited_scaled_wrist_flips():
    trajectory = simulate('scaled', settings=PolicySettings(max_joint_accel=5.0), duration=25.0)
    summary = summarize(trajectory, paper.WAYPOINTS, math.radians(30), 6.0, LIMIT)
    assert summary.max_abs_theta_deg > 170.0


def test_each_joint_reaches_its_last_rates_size_plus_the_change_allowed_within_its_limit():
    from wrist_singularity.core.policies.limits import Limits
    settings = PolicySettings(max_joint_accel=5.0, joint_rate_limits=(1.0, 1.0, 0.5, 1.0))
    limits = Limits(settings, ('psi', 'theta', 'phi', 'alpha'), (0, 1, 2))
    assert limits.reachable(0.01) == (0.05, 0.05, 0.05, 0.05)  # from rest: the change alone
    limits.previous = (0.3, -0.99, 0.48, 0.0)
    assert np.allclose(limits.reachable(0.01), (0.35, 1.0, 0.5, 0.05))
    unlimited = Limits(PolicySettings(joint_rate_limits=(1.0, 1.0, 0.5, 1.0)),
                       ('psi', 'theta', 'phi', 'alpha'), (0, 1, 2))
    unlimited.previous = (0.3, -0.99, 0.48, 0.0)
    assert unlimited.reachable(0.01) == unlimited.caps == (1.0, 1.0, 0.5, 1.0)


def test_the_rates_nearest_the_wanted_task_rates_keep_within_their_box_and_beat_the_brake():
    from wrist_singularity.core.policies.limits import nearest_within, TIP_WEIGHT
    rng = np.random.default_rng(7)
    for _ in range(20):
        jacobian = rng.normal(size=(6, 6))
        previous, wanted = rng.normal(size=6), rng.normal(size=6)
        low, high = previous - 0.05, previous + 0.05
        found = np.array(nearest_within(jacobian, wanted, low, high))
        assert np.all(found >= low) and np.all(found <= high)
        weights = np.array([TIP_WEIGHT] * 3 + [1.0] * 3)
        brake = previous * (1.0 - 0.05 / np.max(np.abs(previous)))
        found_error, brake_error = (np.linalg.norm(weights * (jacobian @ (rates - wanted)))
                                    for rates in (found, brake))
        assert found_error <= brake_error + 1e-9
