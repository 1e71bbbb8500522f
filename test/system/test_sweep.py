"""The Theta sweep, and the ROS run agreeing with it away from the default."""

import math

import pytest
from rclpy.parameter import Parameter

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.tools.in_process import InProcessLoop
from wrist_singularity.tools.recorder import trajectory_from_recording
from wrist_singularity.tools.sweep import DEFAULT_THETAS_DEG, safe_range, sweep, write_sweep


@pytest.fixture(scope='module')
def rows():
    """
    Return the default sweep, by Theta.

    :returns: dict of Theta (deg/s) to row
    """
    return {row['redundancy_rate_deg']: row for row in sweep()}


def test_theta_zero_is_carried_through_by_the_guard_on_time(rows):
    # eq. 7 with Theta = 0 is the 3-axis wrist, which loses 1.5 s; the guard takes another
    # exact solution instead, and within singular_band the one nearest the minimum-norm point:
    # the fourth joint turns the hand about the lost direction at the hand's 30 deg/s (before
    # the band's blend it took the rate limit, 60 deg/s, and flipped theta through 90 deg)
    assert rows[0.0]['max_abs_theta_deg'] == pytest.approx(90.0, abs=0.1)
    assert abs(rows[0.0]['delay']) <= paper.PERIOD + 1e-9
    assert rows[0.0]['peak_joint_rate_deg'] == pytest.approx(30.0)


def test_default_reproduces_the_paper(rows):
    assert 40.0 <= rows[22.5]['max_abs_theta_deg'] <= 50.0
    assert rows[22.5]['min_scale'] == 1.0


def test_safe_band(rows):
    safe = safe_range(list(rows.values()))
    assert 22.5 in safe and 30.0 in safe
    assert 10.0 not in safe and 50.0 not in safe
    assert min(rows[t]['max_abs_theta_deg'] for t in safe) < 35.0


def test_write_sweep(tmp_path):
    _, text = write_sweep(tmp_path, DEFAULT_THETAS_DEG[:3])
    assert text.count('\n') >= 5
    assert (tmp_path / 'theta_sweep.png').stat().st_size > 0


def test_ros_run_agrees_with_the_sweep_at_30_deg_per_s(context, rows):
    loop = InProcessLoop(context, {'controller': [
        Parameter('policy', value='redundant'),
        Parameter('redundancy_rate', value=math.radians(30.0))]}, simulated_time=True)
    try:
        assert loop.run_path(timeout=20.0)
        trajectory = trajectory_from_recording('redundant', loop.recorder.messages)
    finally:
        loop.close()
    summary = summarize(trajectory, paper.WAYPOINTS, math.radians(30), 6.0, math.radians(60))
    assert summary.max_abs_theta_deg == pytest.approx(rows[30.0]['max_abs_theta_deg'], abs=1.0)
    assert summary.peak_joint_rate_deg == pytest.approx(rows[30.0]['peak_joint_rate_deg'],
                                                        abs=1.5)
