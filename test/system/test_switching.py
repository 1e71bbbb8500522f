"""Switching the policy mid-path through the parameter service."""

import math

import numpy as np
from rclpy.parameter import Parameter

from wrist_singularity.core.kinematics import tip_position
from wrist_singularity.nodes.conversions import seconds
from wrist_singularity.tools.in_process import InProcessLoop

LIMIT = math.radians(60)


def command_rates_by_stamp(recorder):
    """
    Return the recorded rate commands as ``(stamp, peak |rate|)`` pairs.

    :param recorder: the RecorderNode
    :returns: list of tuples, in arrival order
    """
    return [(seconds(msg.header.stamp), float(np.max(np.abs(msg.velocity))))
            for _, msg in recorder.of_topic('joint_rate_cmd')]


def latest_state_stamp(recorder):
    """
    Return the stamp of the last joint state the recorder received.

    :param recorder: the RecorderNode
    :returns: seconds
    """
    return seconds(recorder.of_topic('joint_states')[-1][1].header.stamp)


def test_switch_from_scaled_to_raw_in_the_singular_passage(context):
    loop = InProcessLoop(context, {'controller': [Parameter('policy', value='scaled')]},
                         simulated_time=True)
    try:
        assert loop.spin_until(lambda: loop.command.follower.target == 2
                               and loop.plant.model.joints[1] > math.radians(89.9), 10.0)
        later = loop.plant.now_ns() + 300_000_000
        loop.spin_until(lambda: loop.plant.now_ns() > later, 5.0)
        result = loop.set_controller_parameters(policy='raw')[0]
        assert result.successful
        switched_at = latest_state_stamp(loop.recorder)
        assert loop.run_path(timeout=20.0)
        commands = command_rates_by_stamp(loop.recorder)
        before = [peak for stamp, peak in commands if stamp < switched_at]
        after = [peak for stamp, peak in commands if stamp > switched_at]
        assert max(before) <= LIMIT + 1e-9
        # raw from the next step: within singular_band its singular values are filtered (the
        # first step, 1 rad/s), and one step out its rates are 16 times the limit
        assert after[0] > 0.5 * LIMIT and after[1] > 10 * LIMIT
        assert all(math.isfinite(peak) for _, peak in commands)
    finally:
        loop.close()


def test_switch_from_raw_to_redundant_limits_from_the_next_step(context):
    loop = InProcessLoop(context, {'controller': [Parameter('policy', value='raw')]},
                         simulated_time=True)
    try:
        assert loop.spin_until(lambda: loop.plant.model.joints[1] > math.radians(20), 10.0)
        result = loop.set_controller_parameters(policy='redundant')[0]
        assert result.successful
        switched_at = latest_state_stamp(loop.recorder)
        assert loop.run_path(timeout=20.0)
        after = [(stamp, peak) for stamp, peak in command_rates_by_stamp(loop.recorder)
                 if stamp > switched_at]
        assert max(peak for _, peak in after) <= LIMIT + 1e-9
        alpha_rates = [msg.velocity[3] for _, msg in loop.recorder.of_topic('joint_rate_cmd')
                       if seconds(msg.header.stamp) > switched_at]
        assert alpha_rates[0] != 0.0
        assert abs(loop.plant.model.joints[1]) < math.radians(80)
    finally:
        loop.close()


def test_a_wrist_parked_under_scaled_is_freed_by_switching_to_nullspace(context):
    parked = [math.pi / 2, math.pi / 2, 0.0, 0.0]
    leg = [0.0, 0.0, -6.0, 6.0, 0.0, 0.0]
    loop = InProcessLoop(context, {'controller': [Parameter('policy', value='scaled')],
                                   'plant': [Parameter('initial_positions', value=parked)],
                                   'command': [Parameter('waypoints', value=leg)]},
                         simulated_time=True)
    try:
        corner = np.array([0.0, 0.0, -6.0])
        assert loop.spin_until(lambda: loop.command.running, 5.0)
        stuck_until = loop.plant.now_ns() + 500_000_000
        loop.spin_until(lambda: loop.plant.now_ns() > stuck_until, 10.0)
        # scaled cannot turn the hand about the lost direction: the tip has hardly moved
        assert np.linalg.norm(loop.plant.model.tip() - corner) < 0.01
        assert loop.set_controller_parameters(policy='nullspace')[0].successful
        switched_at = latest_state_stamp(loop.recorder)
        assert loop.run_path(timeout=20.0)
        end = np.array([6.0, 0.0, 0.0])
        arrived_at = min(seconds(msg.header.stamp)
                         for _, msg in loop.recorder.of_topic('joint_states')
                         if np.linalg.norm(tip_position(msg.position, 6.0) - end) < 0.01)
        after = [peak for stamp, peak in command_rates_by_stamp(loop.recorder)
                 if stamp > switched_at]
    finally:
        loop.close()
    # the leg is 3 s at 30 deg/s; alpha, about the hand's z axis, turns the hand about the
    # lost direction by itself, so from the switch the wrist is on time
    assert arrived_at - switched_at < 3.0 + 0.2
    assert max(after) <= LIMIT + 1e-9
