"""
The three nodes on a whole arm in one process: a UR5e-class arm past its wrist singularity.

The same motion as the core's lock-step loop (``core/arm_motion.run``), through
the topics: the command node follows the line on ``tip_pose``, the controller
answers each ``joint_states`` under ``scaled``, ``dls`` or ``tolerance``, the plant
integrates at 200 Hz in simulated time.
"""

import math

from arm_cases import near_miss
import pytest
from rclpy.parameter import Parameter

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.arm_motion import run
from wrist_singularity.core.policies import make_policy
from wrist_singularity.core.policies.settings import arm_settings
from wrist_singularity.core.robots import robot_description
from wrist_singularity.tools.in_process import InProcessLoop

UR5E = robot_description('ur5e')


TOLERANCE = math.radians(3.0)


def near_miss_loop(context, start, line, policy, *controller, record=False):
    """
    Return the three nodes on the UR5e-class arm at 200 Hz, set to follow the near miss.

    :param context: the test's rclpy context
    :param start: the line's start pose
    :param line: the line
    :param policy: the controller's policy, with the 3 deg tolerance
    :param controller: more of the controller's parameters
    :param record: add the recorder
    :returns: the :class:`InProcessLoop`, started
    """
    robot = [Parameter('robot_description', value=UR5E)]
    return InProcessLoop(context, {
        'plant': robot + [Parameter('initial_positions', value=start.tolist()),
                          Parameter('integration_rate', value=200.0)],
        'controller': robot + [Parameter('policy', value=policy),
                               Parameter('control_rate', value=200.0),
                               Parameter('orientation_tolerance', value=TOLERANCE),
                               *controller],
        'command': [Parameter('arm_motion', value='line'),
                    Parameter('line_offset', value=(line.end - line.start).tolist()),
                    Parameter('line_speed', value=0.1), Parameter('publish_rate', value=200.0)],
    }, autostart=True, simulated_time=True, executor='events', record=record)


@pytest.mark.parametrize('policy', ['scaled', 'dls', 'tolerance'])
def test_the_nodes_take_an_arm_past_its_wrist_singularity_as_the_core_loop_does(
        context, policy):
    arm = Arm(UR5E)
    start, line = near_miss(arm)
    loop = near_miss_loop(context, start, line, policy)
    try:
        assert loop.run_path(timeout=60.0), 'the line did not complete'
        elapsed = loop.command._arm_elapsed
        position_error, orientation_error = loop.command._arm_errors
    finally:
        loop.close()
    core = run(arm, make_policy(policy, arm_settings(arm, orientation_tolerance=TOLERANCE)),
               start, line)
    # the nodes add one period of latency (the command is computed from the pose before)
    assert elapsed == pytest.approx(core.arrival, abs=0.03)
    if policy == 'scaled':
        assert elapsed - line.duration > 0.3, 'the near miss must cost time under scaled'
        assert position_error < 1e-3
        assert math.degrees(orientation_error) < 0.1
    if policy == 'tolerance':
        # on time through the topics too, the tool within the tolerance
        assert elapsed - line.duration <= 0.05 + 0.01
        assert position_error < 1e-3
        assert orientation_error <= TOLERANCE * (1.0 + 1e-3)


def test_the_nodes_keep_an_acceleration_limit_and_the_tolerance_on_the_near_miss(context):
    # the controller's max_joint_accel on an arm: through the topics, every rate change within
    # it, and the near miss on time with the tip on its line, as the core's loop
    arm = Arm(UR5E)
    start, line = near_miss(arm)
    accel = 10.0
    loop = near_miss_loop(context, start, line, 'tolerance',
                          Parameter('max_joint_accel', value=accel), record=True)
    try:
        assert loop.run_path(timeout=60.0), 'the line did not complete'
        elapsed = loop.command._arm_elapsed
        position_error, orientation_error = loop.command._arm_errors
        commands = [message for _, message in loop.recorder.of_topic('joint_rate_cmd')]
    finally:
        loop.close()
    rates = [list(message.velocity) for message in commands]
    assert len(rates) > 300
    changes = [max(abs(b - a) for a, b in zip(before, after))
               for before, after in zip(rates, rates[1:])]
    assert max(changes) <= accel / 200.0 * (1.0 + 1e-6)
    core = run(arm, make_policy('tolerance', arm_settings(
        arm, orientation_tolerance=TOLERANCE, max_joint_accel=accel)), start, line)
    assert elapsed == pytest.approx(core.arrival, abs=0.03)
    assert elapsed - line.duration <= 0.05 + 0.01
    assert position_error < 1e-3 and orientation_error <= TOLERANCE * (1.0 + 1e-3)
