"""The nodes' reports, kept without ROS: levels, messages and values a step fixes."""

import math

import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import joint_rates, tip_position
from wrist_singularity.core.monitor import (ControlMonitor, LEVEL_ERROR, LEVEL_OK, LEVEL_STALE,
                                            LEVEL_WARN, PathMonitor)
from wrist_singularity.core.policies import make_policy, PolicySettings, PolicyStep

DT = paper.PERIOD


def test_no_step_yet_is_stale():
    report = ControlMonitor().report('scaled', paper.MAX_JOINT_RATE)
    assert report.level == LEVEL_STALE
    assert report.values['singularity_margin'] is None


def test_lost_states_are_an_error_with_the_reason():
    report = ControlMonitor().report('scaled', paper.MAX_JOINT_RATE, 'no joint states for 0.5 s')
    assert (report.level, report.message) == (LEVEL_ERROR, 'no joint states for 0.5 s')


def test_a_clear_step_is_ok_and_its_values_are_the_step():
    monitor = ControlMonitor()
    joints, hand = (1.0, 0.3, 0.2, 0.0), (0.0, 0.5, 0.0)
    rates = joint_rates(joints, hand)
    assert monitor.record(joints, rates, PolicyStep(rates), hand, DT) == []
    report = monitor.report('raw', paper.MAX_JOINT_RATE)
    assert report.level == LEVEL_OK and report.message == 'clear of the singularity'
    assert report.values['singularity_margin'] == pytest.approx(math.cos(0.3))
    assert report.values['peak_joint_rate'] == pytest.approx(np.max(np.abs(rates)))
    assert report.values['hand_rate_error'] == pytest.approx(0.0, abs=1e-12)


def test_a_rate_beyond_the_limit_is_an_error_naming_the_joint():
    monitor = ControlMonitor()
    joints, hand = (1.0, math.radians(89.9), 0.0, 0.0), (0.0, 0.0, -0.5)
    rates = joint_rates(joints, hand)
    monitor.record(joints, rates, PolicyStep(rates), hand, DT)
    report = monitor.report('raw', paper.MAX_JOINT_RATE)
    assert report.level == LEVEL_ERROR
    assert 'beyond its limit' in report.message
    assert report.values['peak_joint'] in ('psi', 'phi')


def test_scaled_near_the_singularity_is_a_warning_with_its_slow_down_and_delay():
    monitor = ControlMonitor()
    policy = make_policy('scaled', PolicySettings())
    joints, hand = (1.0, math.radians(89.0), 0.0, 0.0), (0.0, 0.0, -0.5)
    step = policy.step(joints, hand, DT)
    lines = monitor.record(joints, step.joint_rates, step, hand, DT)
    report = monitor.report('scaled', paper.MAX_JOINT_RATE)
    assert [line.text.split(' (')[0] for line in lines] == ['singularity status: at singularity']
    assert report.level == LEVEL_WARN and report.message.startswith('at the singularity')
    assert f'slowed to {step.scale:.3g}' in report.message
    assert report.values['accumulated_delay'] == pytest.approx((1 - step.scale) * DT)
    # a new period starts from the running level, not from OK
    monitor.start_period()
    assert monitor.report('scaled', paper.MAX_JOINT_RATE).level == LEVEL_STALE
    assert monitor.worst_level == monitor.status.level


def test_a_damped_step_reports_the_hand_rate_it_drops():
    monitor = ControlMonitor()
    policy = make_policy('dls', PolicySettings())
    joints, hand = (1.0, math.pi / 2, 0.0, 0.0), (0.0, 0.0, -0.5)
    step = policy.step(joints, hand, DT)
    monitor.record(joints, step.joint_rates, step, hand, DT)
    # the lost 0.5 rad/s is dropped, and theta's turn away at its rate limit turns the hand
    # across it
    assert monitor.report('dls', paper.MAX_JOINT_RATE).values['hand_rate_error'] == \
        pytest.approx(math.hypot(0.5, paper.MAX_JOINT_RATE), rel=1e-9)


def test_a_stop_is_logged_once_as_it_comes_and_goes():
    monitor = ControlMonitor()
    joints, rates = (1.0, 0.3, 0.2, 0.0), np.zeros(4)
    stopped = PolicyStep(rates, 0.5, True, 'psi')
    first = monitor.record(joints, rates, stopped, (0, 0, 0), DT)
    again = monitor.record(joints, rates, stopped, (0, 0, 0), DT)
    cleared = monitor.record(joints, rates, PolicyStep(rates), (0, 0, 0), DT)
    assert [line.severity for line in first] == ['warning'] and again == []
    assert cleared[0].text == 'psi clear of its position limit'
    report = monitor.report('scaled', paper.MAX_JOINT_RATE)
    assert "psi's position limit" in report.message
    assert report.level == LEVEL_OK


def test_path_monitor_on_the_paper_path():
    monitor = PathMonitor()
    monitor.start(paper.WAYPOINTS[0], paper.WAYPOINTS[1:], paper.HAND_RATE)
    assert monitor.nominal == pytest.approx(6.0)
    on_path = tip_position((math.pi / 2, 0.5, 0.0, 0.0), paper.PROBE_LENGTH)
    monitor.measure(on_path, 10_000_000_000)
    off_path = tip_position((math.pi / 2 + 0.1, 0.5, 0.0, 0.0), paper.PROBE_LENGTH)
    monitor.measure(off_path, 12_500_000_000)
    report = monitor.report('heading for waypoint 1', 1, True, max_path_error=0.05)
    assert monitor.elapsed == pytest.approx(2.5)
    assert report.level == LEVEL_WARN and 'rad off the path' in report.message
    # 0.1 rad of psi at theta = 0.5 rad moves the tip 0.1 cos(0.5) rad off the arc's plane
    assert report.values['path_error'] == pytest.approx(math.asin(math.sin(0.1) * math.cos(0.5)))
    follow_up = monitor.report('heading for waypoint 1', 1, True, max_path_error=0.05)
    assert follow_up.values['path_error'] is None
    assert follow_up.values['path_error_since_start'] == report.values['path_error']


def test_a_joint_beyond_its_own_limit_is_an_error_though_under_the_largest():
    monitor = ControlMonitor()
    limits = (1.0, 0.2, 1.0, 1.0)
    rates = np.array([0.1, 0.5, 0.1, 0.0])
    monitor.record((0.0, 0.3, 0.0, 0.0), rates, PolicyStep(rates), (0.1, 0.1, 0.1), 1 / 30)
    report = monitor.report('scaled', limits)
    assert report.level == LEVEL_ERROR
    assert report.message.startswith('theta commanded at 29 deg/s, beyond its limit of 11')
    assert monitor.report('scaled', 1.0).level != LEVEL_ERROR
