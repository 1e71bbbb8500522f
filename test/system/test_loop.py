"""
The whole loop, three nodes in one executor, on the paper's path.

Asserts the paper's results (NOTES.md, "Results the paper reports") on the
ROS run, and that it agrees with the ROS-free simulation of the same core.
The runs use simulated time (lock step) unless a test says otherwise.
"""

import math

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
import pytest
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import first_commanded, summarize
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.policies import PolicySettings
from wrist_singularity.core.simulation import simulate
from wrist_singularity.core.wrist import Wrist
from wrist_singularity.core.wrist_model import WristModel
from wrist_singularity.tools.in_process import InProcessLoop
from wrist_singularity.tools.recorder import trajectory_from_recording

LIMIT = math.radians(60)
HAND_RATE = math.radians(30)


def run_paper_path(context, policy, simulated_time=True, executor='single'):
    """
    Run the default path under a policy and return its trajectory.

    :param context: rclpy context
    :param policy: policy name
    :param simulated_time: lock-step simulated time, or the wall clock
    :param executor: executor name
    :returns: ``(trajectory, summary, diagnostic statuses)``
    """
    # A lock-step plant steps without its command after step_timeout of wall time (a
    # missed command); under CI load 0.1 s was seen to pass, 5e-6 rad off the ROS-free run.
    # The comparisons here need strict lock step, so the plant waits up to 2 s.
    overrides = {'controller': [Parameter('policy', value=policy)],
                 'plant': [Parameter('step_timeout', value=2.0)]}
    loop = InProcessLoop(context, overrides, simulated_time=simulated_time, executor=executor,
                         autostart=False)
    try:
        # started once each input has its one writer: in CI a writer of another participant
        # stayed on hand_rates and joint_rate_cmd for 8.6 s, the plant and the controller
        # held the wrist still as they should, and simulated time ran on 300 s meanwhile
        assert loop.spin_until(lambda: loop.command.count_publishers('hand_rates') == 1
                               and loop.plant.count_publishers('joint_rate_cmd') == 1, 30.0), (
            "another writer stayed on the loop's topics")
        # on the wall clock the command node may not have the tip's first pose yet
        assert loop.spin_until(lambda: loop.start_path().success, 10.0), 'the path did not start'
        assert loop.run_path(timeout=20.0), 'the path did not complete'
        assert loop.plant.missed_commands == 0 or not simulated_time
        trajectory = trajectory_from_recording(policy, loop.recorder.messages)
        statuses = [status for _, array in loop.recorder.of_topic('/diagnostics')
                    for status in array.status if status.name.startswith('/controller:')]
    finally:
        loop.close()
    return (trajectory, summarize(trajectory, paper.WAYPOINTS, HAND_RATE, 6.0, LIMIT),
            statuses)


def diagnostic_values(status):
    """
    Return a diagnostic status's key-value pairs as a dict.

    :param status: a DiagnosticStatus
    :returns: dict of str to str
    """
    return {pair.key: pair.value for pair in status.values}


def simulated(policy):
    """
    Return the ROS-free summary of the same run.

    :param policy: policy name
    :returns: a Summary
    """
    return summarize(simulate(policy), paper.WAYPOINTS, HAND_RATE, 6.0, LIMIT)


def test_raw_blows_up_near_three_seconds_and_stays_finite(context):
    trajectory, summary, statuses = run_paper_path(context, 'raw')
    assert np.all(np.isfinite(trajectory.joint_rate_cmd))
    assert np.all(np.isfinite(trajectory.joints))
    rates = np.max(np.abs(trajectory.joint_rate_cmd), axis=1)
    start = trajectory.time[np.argmax(np.any(trajectory.hand_rate_cmd != 0, axis=1))]
    first_over = trajectory.time[np.argmax(rates > LIMIT)] - start
    assert 2.8 <= first_over <= 3.4  # at the corner: eq. 2 filtered within singular_band
    # inside singular_band the filter bounds eq. 2 by |w| / band: 35x the limit measured
    assert summary.peak_joint_rate_deg > 10 * 60
    assert summary.limit_exceeded
    errors = [s for s in statuses
              if s.level == DiagnosticStatus.ERROR and 'beyond its limit' in s.message]
    assert errors
    assert float(diagnostic_values(errors[0])['peak_joint_rate']) > 10 * LIMIT


def test_scaled_keeps_the_limit_and_arrives_about_1_4_s_late(context):
    trajectory, summary, statuses = run_paper_path(context, 'scaled')
    assert not summary.limit_exceeded
    assert summary.final_tip_error < 0.02
    assert 1.3 <= summary.delay <= 1.8
    assert summary.max_path_error < 0.05
    assert abs(summary.delay - simulated('scaled').delay) <= 2 * paper.PERIOD + 0.01
    assert all('beyond its limit' not in s.message for s in statuses)
    # a passage the policy controls is a warning, never an error (nobody needs to act)
    assert all(s.level != DiagnosticStatus.ERROR for s in statuses)
    at = [s for s in statuses if s.message.startswith('at the singularity')]
    assert at and all(s.level == DiagnosticStatus.WARN for s in at)
    slowed = [diagnostic_values(s) for s in at]
    assert min(float(v['scale_factor']) for v in slowed) < 0.1
    assert all(v['policy'] == 'scaled' for v in slowed)
    assert {v['limiting_joint'] for v in slowed} - {''} <= {'psi', 'phi'}
    assert any(v['limiting_joint'] for v in slowed)
    final = diagnostic_values(statuses[-1])
    assert float(final['accumulated_delay']) == pytest.approx(summary.delay, abs=0.1)


def test_redundant_stays_away_and_arrives_on_time(context):
    trajectory, summary, statuses = run_paper_path(context, 'redundant')
    assert not summary.limit_exceeded
    assert summary.max_abs_theta_deg < 50
    assert summary.min_cos_theta > 0.6
    assert summary.final_tip_error < 0.02
    assert abs(summary.delay) <= 2 * paper.PERIOD + 0.01
    reference = simulated('redundant')
    assert abs(summary.max_abs_theta_deg - reference.max_abs_theta_deg) < 1.0
    # STALE: a report from before the first joint state (the plant's first step waits)
    statuses = [s for s in statuses if s.level != DiagnosticStatus.STALE]
    assert statuses and all(s.level == DiagnosticStatus.OK for s in statuses)
    margins = [float(diagnostic_values(s)['singularity_margin']) for s in statuses]
    assert min(margins) == pytest.approx(summary.min_cos_theta, abs=0.01)


def test_reset_and_start_run_the_path_again(context):
    loop = InProcessLoop(context, {'controller': [Parameter('policy', value='redundant')]},
                         simulated_time=True)
    try:
        assert loop.run_path(timeout=20.0)
        assert np.linalg.norm(loop.plant.model.tip() - [6, 0, 0]) < 0.02
        response = loop.reset_plant()
        assert response.success and 'psi=90.0 deg' in response.message
        np.testing.assert_allclose(loop.plant.model.joints, [math.pi / 2, 0, 0, 0])
        loop.spin_until(lambda: False, 0.3)
        response = loop.start_path()
        assert response.success and '3 waypoints' in response.message
        loop.recorder.clear()
        assert loop.run_path(timeout=20.0)
        trajectory = trajectory_from_recording('redundant', loop.recorder.messages)
        again = summarize(trajectory, paper.WAYPOINTS, HAND_RATE, 6.0, LIMIT)
        assert abs(again.delay) <= 2 * paper.PERIOD + 0.01
        assert again.final_tip_error < 0.02
    finally:
        loop.close()


def test_a_simulated_run_is_recorded_from_the_plants_first_state(context):
    # the plant publishes its first state, at simulated time 0, as it starts: a recorder made
    # after it began wherever discovery let it, and the comparison's last digits changed
    loop = InProcessLoop(context, simulated_time=True, autostart=False)
    try:
        assert loop.spin_until(lambda: len(loop.recorder.of_topic('joint_states')) >= 3, 10.0)
        stamps = [msg.header.stamp for _, msg in loop.recorder.of_topic('joint_states')]
    finally:
        loop.close()
    assert [(stamp.sec, stamp.nanosec) for stamp in stamps[:2]] == [(0, 0), (0, 33333333)]


def test_a_run_from_its_path_start_does_not_depend_on_the_idle_steps_before_it(context):
    # the comparison records from a moment set by a service's wall-clock round trip, so the
    # idle steps before the path vary from run to run; its table and figures must not
    overrides = {'plant': [Parameter('step_timeout', value=2.0)]}
    loop = InProcessLoop(context, overrides, simulated_time=True, autostart=False)
    try:
        assert loop.spin_until(lambda: loop.plant.steps >= 10, 10.0)
        loop.start_path()
        assert loop.run_path(timeout=20.0), 'the path did not complete'
        messages = list(loop.recorder.messages)
    finally:
        loop.close()
    states = [k for k, record in enumerate(messages) if record.topic == 'joint_states']
    whole, later = (trajectory_from_recording('scaled', recording, from_path_start=True)
                    for recording in (messages, messages[states[4]:]))
    np.testing.assert_array_equal(whole.time, later.time)
    np.testing.assert_array_equal(whole.joints, later.joints)
    assert whole.time[0] == 0.0 and not np.any(whole.hand_rate_cmd[0])
    assert np.any(whole.hand_rate_cmd[1])
    assert (summarize(whole, paper.WAYPOINTS, HAND_RATE, 6.0, LIMIT)
            == summarize(later, paper.WAYPOINTS, HAND_RATE, 6.0, LIMIT))


@pytest.mark.parametrize('executor', ['single', 'events'])
@pytest.mark.parametrize('policy', ['raw', 'scaled', 'redundant'])
def test_simulated_time_ros_run_is_the_ros_free_run(context, policy, executor):
    trajectory, _, _ = run_paper_path(context, policy, executor=executor)
    reference = simulate(policy)
    start = int(np.argmax(np.any(trajectory.hand_rate_cmd != 0, axis=1)))
    ros = trajectory.joints[start - 1:start - 1 + len(reference.time)]
    # the plant's period is 1/30 s rounded to whole nanoseconds: 1e-7 rad over the run
    np.testing.assert_allclose(ros, reference.joints[:len(ros)], atol=1e-6)
    assert len(ros) == len(reference.time)


def test_wall_clock_run_agrees_with_simulated_time(context):
    trajectory, real_time, _ = run_paper_path(context, 'scaled', simulated_time=False)
    reference = simulated('scaled')
    # on the wall clock two things the host's load decides shift the arrival by whole periods
    # (in CI the path once arrived 3 periods late): a plant tick too late is skipped, a period
    # of the path not integrated; and the delay counts from the first state after the test's
    # recorder heard hand rates, while the controller may hear them a state or more later.
    # Each period of either is allowed, read from the recorded stamps and rates
    span = float(trajectory.time[-1] - trajectory.time[0])
    skipped = max(0, round(span / paper.PERIOD) - (len(trajectory.time) - 1))
    commanded = first_commanded(trajectory.hand_rate_cmd)
    moving = int(np.argmax(np.any(trajectory.joint_rate_cmd != 0, axis=1)))
    heard_late = max(0, moving - commanded)
    allowed = (2 + skipped + heard_late) * paper.PERIOD + 0.01
    assert abs(real_time.delay - reference.delay) <= allowed, (skipped, heard_late)
    assert abs(real_time.max_path_error - reference.max_path_error) < 0.01
    assert not real_time.limit_exceeded


def test_status_changes_are_logged_once_each(context):
    loop = InProcessLoop(context, {'controller': [Parameter('policy', value='scaled')]},
                         simulated_time=True)
    logs = []
    loop.client.create_subscription(Log, '/rosout', logs.append, 100)
    try:
        assert loop.run_path(timeout=30.0)
    finally:
        loop.close()
    changes = [log.msg.split(' (')[0] for log in logs
               if log.name == 'controller' and log.msg.startswith('singularity status')]
    assert changes == ['singularity status: approaching', 'singularity status: at singularity',
                       'singularity status: approaching', 'singularity status: ok']


def test_the_path_runs_the_same_with_stamped_hand_rates(context):
    stamped = [Parameter('hand_rates_type', value='twist_stamped')]
    overrides = {'controller': stamped, 'command': stamped,
                 'plant': [Parameter('step_timeout', value=2.0)]}
    loop = InProcessLoop(context, overrides, simulated_time=True, record=False)
    try:
        # before: the command node sent only Twist, which a stamped controller cannot take
        assert loop.run_path(timeout=20.0), 'the path did not complete'
        assert loop.plant.missed_commands == 0
        arrival = loop.command.monitor.elapsed
        tip = loop.plant.model.tip()
    finally:
        loop.close()
    reference = simulated('scaled')
    assert abs(arrival - reference.arrival_time) <= 2 * paper.PERIOD
    assert np.linalg.norm(tip - np.array(paper.WAYPOINTS[-1])) < 0.02


@pytest.mark.parametrize('policy', ['scaled', 'nullspace'])
def test_a_roll_pitch_roll_wrist_through_the_three_nodes_is_the_ros_free_run(context, policy):
    wrist = Wrist('zyzy', 'z')
    start = [0.0, math.pi / 2, 0.0, 0.0]
    waypoints = [(6.0, 0.0, 0.0), (0.0, 0.0, 6.0), (0.0, 6.0, 0.0)]
    geometry = [Parameter('wrist_axes', value='zyzy')]
    overrides = {'controller': geometry + [Parameter('policy', value=policy)],
                 'plant': geometry + [Parameter('tool_axis', value='z'),
                                      Parameter('initial_positions', value=start),
                                      Parameter('step_timeout', value=2.0)],
                 'command': [Parameter('waypoints', value=[c for w in waypoints for c in w])]}
    loop = InProcessLoop(context, overrides, simulated_time=True)
    try:
        assert loop.run_path(timeout=20.0), 'the path did not complete'
        assert loop.plant.missed_commands == 0
        trajectory = trajectory_from_recording(policy, loop.recorder.messages, wrist)
    finally:
        loop.close()
    reference = simulate(policy, PolicySettings(chain=wrist), WristModel(start, wrist=wrist),
                         PathFollower(waypoints, HAND_RATE))
    first = int(np.argmax(np.any(trajectory.hand_rate_cmd != 0, axis=1)))
    ros = trajectory.joints[first - 1:first - 1 + len(reference.time)]
    np.testing.assert_allclose(ros, reference.joints[:len(ros)], atol=1e-6)
    assert len(ros) == len(reference.time)
