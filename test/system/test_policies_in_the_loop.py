"""
The 4-axis, damped and position-limited policies through the three nodes.

Each run goes through the real parameter and service interfaces in
simulated time, and is compared with the ROS-free simulation of the same
core (``test/core`` holds the claims on the core alone).
"""

import math

import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.position_limits import limits_in_degrees
from wrist_singularity.core.simulation import simulate
from wrist_singularity.nodes.parameters import ParameterError
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.tools.in_process import InProcessLoop
from wrist_singularity.tools.recorder import diagnostic_reports, trajectory_from_recording

LIMIT = math.radians(60)
HAND_RATE = math.radians(30)


def summary_of(trajectory, waypoints=paper.WAYPOINTS):
    """
    Return the figures of merit of a run on the paper's wrist.

    :param trajectory: a Trajectory
    :param waypoints: its path
    :returns: a Summary
    """
    return summarize(trajectory, waypoints, HAND_RATE, paper.PROBE_LENGTH, LIMIT)


def test_gradient_ros_loop_agrees_on_the_paper_path(context):
    loop = InProcessLoop(context, {'controller': [Parameter('policy', value='gradient')]},
                         simulated_time=True)
    try:
        assert loop.run_path(timeout=30.0)
        trajectory = trajectory_from_recording('gradient', loop.recorder.messages)
        reported = diagnostic_reports(loop.recorder.of_topic('/diagnostics'))
        path_error = loop.command.run_path_error
    finally:
        loop.close()
    errors = [float(values['hand_rate_error']) for name, values in reported
              if name.startswith('/controller:')]
    assert errors and max(errors) < 1e-12
    assert path_error < 0.001
    summary = summary_of(trajectory)
    reference = summary_of(simulate('gradient'))
    # The command node rebuilds the hand rotation from the published quaternion
    # (1e-16 apart from the simulation's matrix); the policy's high gain turns
    # that into 2e-4 in min cos(theta).
    assert abs(summary.min_cos_theta - reference.min_cos_theta) < 1e-3
    assert abs(summary.delay - reference.delay) < 1e-6


def test_dls_ros_loop_is_the_ros_free_run_and_reports_its_price(context):
    loop = InProcessLoop(context, {'controller': [Parameter('policy', value='dls')]},
                         simulated_time=True)
    try:
        bad, = loop.set_controller_parameters(max_damping=-0.1)
        assert not bad.successful
        assert loop.run_path(timeout=60.0)
        trajectory = trajectory_from_recording('dls', loop.recorder.messages)
        reported = diagnostic_reports(loop.recorder.of_topic('/diagnostics'))
        path_error = loop.command.run_path_error
    finally:
        loop.close()
    summary = summary_of(trajectory)
    reference = summary_of(simulate('dls', duration=80.0))
    assert abs(summary.delay - reference.delay) < 0.1
    assert abs(summary.max_path_error - reference.max_path_error) < 0.01
    # The price is reported: the command node's path error (an angle) is the
    # summary's distance over the probe length; at the corner the controller
    # drops the whole commanded r = -30 deg/s.
    assert abs(path_error - reference.max_path_error / paper.PROBE_LENGTH) < 0.002
    errors = [float(values['hand_rate_error']) for name, values in reported
              if name.startswith('/controller:')]
    assert max(errors) > 0.9 * math.radians(30)
    delays = [float(values['elapsed']) - float(values['nominal_duration'])
              for name, values in reported if name.startswith('/command:')]
    # before: 38.5 s late, stalled at the corner; now 1.5 s, as the ROS-free run
    assert max(delays) == pytest.approx(reference.delay, abs=0.1)


def test_dls_with_a_blended_corner_in_the_ros_loop(context):
    blend = 0.2
    overrides = {'controller': [Parameter('policy', value='dls')],
                 'command': [Parameter('corner_blend', value=blend)]}
    loop = InProcessLoop(context, overrides, simulated_time=True)
    try:
        assert loop.run_path(timeout=20.0)
        ros = trajectory_from_recording('dls', loop.recorder.messages)
    finally:
        loop.close()
    ros_summary = summary_of(ros)
    reference = summary_of(simulate('dls', follower=PathFollower(corner_blend=blend)))
    assert ros_summary.delay < 0.1
    assert ros_summary.max_path_error < blend * paper.PROBE_LENGTH
    assert abs(ros_summary.max_path_error - reference.max_path_error) < 0.01


def test_plant_refuses_initial_joints_outside_its_stops(context):
    stops = Parameter('joint_position_limits', value=list(limits_in_degrees(psi=(0, 80))))
    with pytest.raises(ParameterError, match='initial_positions puts psi outside'):
        PlantNode(context=context, parameter_overrides=[stops])


def test_limits_through_the_parameter_services_and_the_ros_loop(context):
    # gradient may start either way (its tie at the start goes by the sign of phi,
    # which round-off sets): stops on both sides
    flat = list(limits_in_degrees(psi=(60, 150)))
    stops = [Parameter('joint_position_limits', value=flat),
             Parameter('policy', value='gradient')]
    loop = InProcessLoop(context, {'plant': stops[:1], 'controller': stops},
                         simulated_time=True)
    try:
        bad, = loop.set_controller_parameters(joint_position_limits=flat[:6])
        assert not bad.successful and 'needs 8 numbers' in bad.reason
        plant = AsyncParameterClient(loop.client, 'plant')
        assert plant.wait_for_services(timeout_sec=5.0)
        clash = plant.set_parameters([Parameter('initial_positions', value=[3.0, 0.0, 0.0, 0.0])])
        assert loop.spin_until(clash.done, timeout=5.0)
        assert 'outside joint_position_limits' in clash.result().results[0].reason
        assert not loop.run_path(timeout=6.0)
        trajectory = trajectory_from_recording('gradient', loop.recorder.messages)
        # the last report on /diagnostics: a report asked for now may cover a period the
        # last publish has just begun, with no step in it yet
        status = [status for _, array in loop.recorder.of_topic('/diagnostics')
                  for status in array.status
                  if any(kv.key == 'position_limited_joint' for kv in status.values)][-1]
    finally:
        loop.close()
    psi = np.degrees(trajectory.joints[:, 0])
    assert min(abs(psi[-1] - 60.0), abs(psi[-1] - 150.0)) < 0.5
    assert 60.0 - 1e-7 <= np.min(psi) and np.max(psi) <= 150.0 + 1e-7
    values = {kv.key: kv.value for kv in status.values}
    assert values['position_limited_joint'] == 'psi'
    assert "psi's position limit" in status.message
