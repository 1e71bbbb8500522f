"""The benchmarks measure what they say: the same computations, answered steps, both trees."""

import math

from benchmarks import benchmark, jog_floor, machine_speed, measure, relays, side_by_side
import pytest
from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import JOINT_NAMES


def test_the_naive_and_the_real_policies_compute_the_same_rates():
    # core_steps raises BenchmarkError where a naive version and the core disagree
    rows = benchmark.core_steps(200)
    assert [row['policy'] for row in rows] == ['raw', 'scaled', 'redundant', 'gradient', 'pinv',
                                               'nullspace', 'dls']
    assert [row['policy'] for row in rows if row['naive'] is None] == ['nullspace']


def test_a_naive_version_that_disagrees_is_caught(monkeypatch):
    real = benchmark.naive_step
    monkeypatch.setattr(benchmark, 'naive_step',
                        lambda name, *args: real(name, *args) * (1.001 if name == 'dls' else 1))
    with pytest.raises(benchmark.BenchmarkError, match='dls'):
        benchmark.core_steps(20)


def test_the_latency_ping_pong_answers_the_controller_and_the_relay():
    measured = measure.latency('events', 20)
    assert sorted(measured) == ['controller', 'relay']
    assert all(0 < p50 <= p99 for p50, p99 in measured.values())


def test_no_loop_rate_tried_is_one_the_nodes_refuse():
    from wrist_singularity.nodes.parameters import MAX_LOOP_RATE
    assert max(benchmark.LOOP_RATES) == MAX_LOOP_RATE


def test_highest_rate_stops_after_two_failures():
    results = {250: (250.0, 0), 500: (400.0, 3), 750: (500.0, 9), 1000: (1000.0, 0)}
    rows, held = benchmark.highest_rate(lambda rate: results[rate], [250, 500, 750, 1000])
    assert held == 250
    assert [row[0] for row in rows] == [250, 500, 750]


def test_a_relay_plant_counts_each_step_whose_state_was_not_answered(loop):
    plant = loop.add(relays.RelayPlant(context=loop.context))
    plant.destroy_timer(plant._timer)
    states = []
    plant._state_publisher.publish = states.append
    plant._step()
    plant._step()
    assert [state.header.stamp.sec for state in states] == [2, 2]  # one message, refilled
    assert list(states[0].name) == list(JOINT_NAMES)
    assert all(math.isclose(a, b) for a, b in zip(states[0].position, paper.START))
    assert plant.missed_commands == 1
    answer = relays.RelayController(context=loop.context)
    try:
        answered = []
        answer._publisher.publish = answered.append
        answer._on_state(states[0])
        plant._on_command(answered[0])
        plant._step()
        assert plant.missed_commands == 1
        plant._step()
        assert plant.missed_commands == 2
    finally:
        answer.destroy_node()


def test_a_cycle_is_split_among_the_three_nodes_and_the_executor():
    costs = measure.cycle_costs(100, 1.0)
    # each plant step: the plant's joint state and tip pose, the controller's rate command,
    # the command node's hand rates
    assert costs['publications'] == pytest.approx(4.0, abs=0.1)
    assert 90 <= costs['achieved'] <= 110
    assert all(costs[name] > 0.0
               for name in ('plant', 'controller', 'command', 'publishing', 'executor'))
    assert costs['publishing'] < costs['plant'] + costs['controller'] + costs['command']
    assert costs['executor'] == pytest.approx(
        costs['thread'] - costs['plant'] - costs['controller'] - costs['command'])


def test_the_fleet_counts_the_plants_steps_and_misses():
    figures = measure.fleet_one_process(2, 2.0, wrist=relays.RELAY_WRIST)
    assert figures['steps'] > 0 and 0 <= figures['missed'] <= figures['steps']
    assert figures['due'] > figures['steps'] / 2
    assert figures['cpu'] > 0.0


def test_a_measurement_runs_on_the_tree_it_is_given():
    # the machinery of the before-and-after table: a process that imports the named tree
    result = side_by_side.measure_in(side_by_side.ROOT, 'latency',
                                     {'executor_name': 'events', 'samples': 5})
    assert sorted(result) == ['controller', 'relay']
    row, = (line for line in side_by_side.rows('latency', result, result)
            if '| before |' in line)
    assert 'of the relay at p50' in row


def test_the_fixed_work_is_the_same_every_time():
    assert machine_speed.fixed_work() == machine_speed.fixed_work() == 999500.0
    assert machine_speed.work_time_us(0.05) > 0.0


def test_servo_rule_halts_before_a_ur5e_wrist_singularity_and_at_a_singular_start():
    import math

    import numpy as np
    from benchmarks.servo_rule import HALT_FOR_SINGULARITY, ServoRule
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.robots import robot_description
    arm = Arm(robot_description('ur5e'))
    rule = ServoRule(arm, arm.velocity_limits)
    toward = np.array([0.3, -1.3, 1.6, -1.9, math.radians(5.0), 0.4])
    twist = arm.task_jacobian(toward) @ np.array([0, 0, 0, 0, -0.1, 0])
    # condition number 76 at 5 deg of wrist 2: past the hard stop of 30
    assert rule.step(toward, twist, 0.005).joint_rates == (0.0,) * 6
    assert rule.status == HALT_FOR_SINGULARITY
    free = ServoRule(arm, arm.velocity_limits)
    far = np.array([0.3, -1.3, 1.6, -1.9, math.radians(40.0), 0.4])
    step = free.step(far, arm.task_jacobian(far) @ np.full(6, 0.1), 0.005)
    assert step.scale == 1.0 and free.status == ''
    assert ServoRule(arm, arm.velocity_limits).step(np.zeros(6), twist, 0.005).scale == 0.0


def test_the_benchmark_times_both_decompositions_of_the_7_joint_jacobian():
    from benchmarks.benchmark import decomposition_costs
    lapack, eigen = decomposition_costs(20)
    assert lapack > 0.0 and eigen > 0.0


def test_the_arm_steps_run_every_policy_each_arm_can_run():
    from benchmarks.benchmark import arm_steps
    rows = arm_steps(20)
    ran = {(row['robot'], row['policy']) for row in rows}
    tolerance = {policy for robot, policy in ran if policy.startswith('tolerance')}
    along = {policy for robot, policy in ran if policy.startswith('nullspace, along')}
    assert ran - {('ur5e', policy) for policy in tolerance} - {
        ('iiwa14', policy) for policy in along} == {
        ('ur5e', 'raw'), ('ur5e', 'scaled'), ('ur5e', 'dls'), ('iiwa14', 'raw'),
        ('iiwa14', 'scaled'), ('iiwa14', 'pinv'), ('iiwa14', 'nullspace'), ('iiwa14', 'dls')}
    # the tolerance policy along the near miss, and its QP alone on the steps that solve one,
    # with no acceleration limit and with one (the rates nearest the wanted ones alone, there);
    # nullspace with the tolerance along the 7-joint arm's near miss, beside it with none
    assert len(tolerance) == 4 and 'tolerance, along the near miss' in tolerance
    assert 'tolerance, along the near miss, max_joint_accel 10 rad/s^2' in tolerance
    nearest = next(policy for policy in tolerance if 'the nearest rates alone (' in policy)
    assert int(nearest.split('(')[1].split()[0]) > 0, 'no step found the nearest rates'
    assert len(along) == 1 and 'orientation_tolerance 3 deg (' in next(iter(along))
    assert 'steps a QP; with none: ' in next(iter(along))
    alone = ('tolerance, its QP', 'tolerance, max_joint_accel')
    assert all(row['step'] > row['jacobian'] > 0.0 for row in rows
               if not row['policy'].startswith(alone))
    # the random poses' steps are timed with the controller's messages too, and so is the
    # 7-joint recommendation along its near miss (each checks that the rates written are the
    # step's own)
    assert all(row['messages'] > 0.0 for row in rows if not row['policy'].startswith('tol'))


def test_the_jog_floor_search_lowers_the_tool_error_within_the_tip_bound():
    # the UR5e-class wrist lost jog: tolerance at 3 deg keeps the tip within 1.26 mm and the
    # tool within 2.34 deg; a few linear programmes over the whole second, the tip allowed
    # 5 mm, bring the tool under the goal's 2 deg (the linearisation's signs wrong, or its
    # steps' poses, and no step is taken)
    problem, twist = jog_floor.jog('ur5e', 'wrist lost')
    start = jog_floor.policy_rates(problem, twist, 'tolerance', math.radians(3.0))
    tip, tool = jog_floor.worst(problem, start)
    assert math.degrees(tool) > 2.3 and tip < 1.3e-3
    found = jog_floor.improve(problem, start, 'tool', 5e-3, 8)
    tip, tool = jog_floor.worst(problem, found)
    assert tip <= 5e-3 and math.degrees(tool) < 2.0
    assert (abs(found) <= problem.arm.velocity_limits).all()
