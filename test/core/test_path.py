"""The path follower and the ROS-free loop on the paper's path."""

import math

import numpy as np
import pytest

from wrist_singularity.core import euler_parameters as ep
from wrist_singularity.core import paper
from wrist_singularity.core.analysis import nominal_duration, path_error, summarize
from wrist_singularity.core.geometry import arc_angle
from wrist_singularity.core.kinematics import hand_rotation, rot_z, tip_position
from wrist_singularity.core.path import PathFollower, rotate, waypoints_from_flat
from wrist_singularity.core.simulation import simulate
from wrist_singularity.core.singular import DEFAULT_BAND

DEG = math.radians(1)
LIMIT = math.radians(60)


def test_rotate_turns_like_the_euler_parameters_of_the_same_rotation():
    rng = np.random.default_rng(3)
    for vector, axis in rng.normal(size=(200, 2, 3)):
        angle = float(np.linalg.norm(axis))
        expected = ep.to_matrix(ep.from_axis_angle(axis, angle)) @ vector
        np.testing.assert_allclose(rotate(vector, axis), expected, atol=1e-12)
    assert rotate((1.0, 2.0, 3.0), (0.0, 0.0, 0.0)) == (1.0, 2.0, 3.0)


def test_paper_command_q_then_r():
    follower = PathFollower()
    start = (math.pi / 2, 0.0, 0.0, 0.0)
    command = follower.command(tip_position(start, 6), hand_rotation(start), paper.PERIOD)
    np.testing.assert_allclose(command.hand_rates, [0, 30 * DEG, 0], atol=1e-12)
    follower.target = 1
    follower._segment_start = np.array([0.0, 0.0, -1.0])
    corner = (math.pi / 2, math.pi / 2, 0.0, 0.0)
    follower._last_rotation_rate = np.zeros(3)
    command = follower.command(tip_position(corner, 6), hand_rotation(corner), paper.PERIOD)
    np.testing.assert_allclose(command.hand_rates, [0, 0, -30 * DEG], atol=1e-9)


def test_ideal_hand_lands_on_each_waypoint_without_overshoot():
    follower = PathFollower()
    rotation = rot_z(math.pi / 2)
    tip = np.array([0.0, 6.0, 0.0])
    applied = np.zeros(3)
    steps = 0
    while not follower.done and steps < 400:
        command = follower.command(tip, rotation, paper.PERIOD)
        tip = rotate(tip, applied * paper.PERIOD)
        assert path_error(tip, paper.WAYPOINTS) < 1e-9
        applied = rotation @ command.hand_rates
        steps += 1
    assert follower.done
    assert arc_angle(tip, paper.WAYPOINTS[-1]) < 1e-9
    assert steps * paper.PERIOD == pytest.approx(6.0 + 2 * paper.PERIOD, abs=1e-9)


def test_off_path_tip_is_steered_back():
    follower = PathFollower()
    rotation = rot_z(math.pi / 2)
    tip = 6 * np.array([0.05, 1.0, 0.0]) / np.linalg.norm([0.05, 1.0, 0.0])
    errors = []
    for _ in range(10):
        errors.append(path_error(tip, paper.WAYPOINTS))
        command = follower.command(tip, rotation, paper.PERIOD)
        tip = rotate(tip, rotation @ command.hand_rates * paper.PERIOD)
        follower._last_rotation_rate = np.zeros(3)
    assert errors[-1] < 0.01 * errors[0]


def test_opposite_waypoint_still_moves():
    follower = PathFollower(waypoints=((0, -6, 0),))
    rotation = rot_z(math.pi / 2)
    command = follower.command(np.array([0.0, 6.0, 0.0]), rotation, paper.PERIOD)
    assert np.linalg.norm(command.hand_rates) == pytest.approx(30 * DEG)


def test_restart_runs_again():
    follower = PathFollower(waypoints=((0, 6, 0),))
    follower.command(np.array([0.0, 6.0, 0.0]), np.eye(3), paper.PERIOD)
    assert follower.done
    follower.restart()
    assert not follower.done and follower.target == 0


def test_nominal_duration_of_the_paper_path():
    assert nominal_duration(paper.WAYPOINTS, 30 * DEG) == pytest.approx(6.0)


def summary(policy, **kwargs):
    """
    Return the summary of a ROS-free run on the paper's path.

    :param policy: policy name
    :param kwargs: passed to :func:`simulate`
    :returns: a Summary
    """
    return summarize(simulate(policy, **kwargs), paper.WAYPOINTS, 30 * DEG, 6.0, LIMIT)


def test_simulated_raw_blows_up_at_three_seconds():
    trajectory = simulate('raw')
    rates = np.max(np.abs(trajectory.joint_rate_cmd), axis=1)
    first_over = trajectory.time[np.argmax(rates > LIMIT)]
    assert 2.9 <= first_over <= 3.2
    # eq. 2, filtered only within singular_band (0.01) of the set: 35 times the limit
    assert np.max(rates) > 0.5 * 0.5 / DEFAULT_BAND
    assert np.all(np.isfinite(trajectory.joint_rate_cmd))


def test_simulated_scaled_is_about_1_4_s_late_and_keeps_the_path():
    result = summary('scaled')
    assert not result.limit_exceeded
    assert 1.3 <= result.delay <= 1.7
    assert result.max_path_error < 0.01
    assert result.final_tip_error < 0.02


def test_simulated_redundant_stays_away_and_is_on_time():
    result = summary('redundant')
    assert not result.limit_exceeded
    assert 40 <= result.max_abs_theta_deg <= 50
    assert abs(result.delay) <= paper.PERIOD + 1e-9
    assert result.max_path_error < 0.02


def test_resume_continues_from_the_nearest_arc():
    follower = PathFollower()
    follower.resume(np.array([0.0, 6 * math.cos(0.5), -6 * math.sin(0.5)]))
    assert follower.target == 1
    follower.resume(np.array([6 * math.sin(0.5), 0.0, -6 * math.cos(0.5)]))
    assert follower.target == 2
    follower.resume(np.array([0.0, 6.0, 0.0]))
    assert follower.target == 1
    follower.resume(np.array([-6.0, 0.0, 0.0]))
    assert follower.target == 0


def test_waypoints_from_flat():
    assert waypoints_from_flat([0, 6, 0, 1, 2, 3]) == [(0.0, 6.0, 0.0), (1.0, 2.0, 3.0)]
    with pytest.raises(ValueError):
        waypoints_from_flat([0, 6])
    with pytest.raises(ValueError):
        waypoints_from_flat([])


def follow_with_an_ideal_hand(follower, steps=600):
    """
    Run a follower on a hand that turns exactly as commanded, one step late.

    :param follower: a PathFollower from the paper's start
    :param steps: the most steps
    :returns: ``(tip, applied)`` after each step: the tip, and the angular
        velocity in {F} applied during that step
    """
    rotation = rot_z(math.pi / 2)
    tip, applied, visited = np.array([0.0, 6.0, 0.0]), np.zeros(3), []
    for _ in range(steps):
        if follower.done:
            break
        command = follower.command(tip, rotation, paper.PERIOD)
        tip = rotate(tip, applied * paper.PERIOD)
        applied = rotation @ command.hand_rates
        visited.append((tip, applied))
    return visited


def test_hand_accel_ramps_and_still_lands_on_the_waypoints():
    follower = PathFollower(hand_accel=1.0)
    speeds = [np.linalg.norm(applied) for _, applied in follow_with_an_ideal_hand(follower)]
    assert follower.done
    # the cross-track correction adds a little to the along-path speed
    assert np.max(np.diff(speeds)) <= 1.0 * paper.PERIOD * 1.01
    assert max(speeds) == pytest.approx(math.radians(30), rel=1e-9)


def test_corner_blend_cuts_the_corner_and_still_lands_on_the_last_waypoint():
    blend = 0.2
    follower = PathFollower(corner_blend=blend)
    tips = [tip for tip, _ in follow_with_an_ideal_hand(follower)]
    closest = min(arc_angle(tip, (0.0, 0.0, -6.0)) for tip in tips)
    assert follower.done
    assert arc_angle(tips[-1], (6.0, 0.0, 0.0)) <= 1e-3
    # The cut is the great circle from 0.2 rad before the corner to the end, 90 deg
    # from the corner: it leaves the first arc at a right angle, so the tip comes
    # no nearer the corner than the blend.
    assert closest == pytest.approx(blend, abs=0.01)
