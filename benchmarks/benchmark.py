"""
Benchmarks of the core and the loop, printed side by side as Markdown.

``python -m benchmarks.benchmark [--output FILE] [--quick]``:

1. core policy steps per second (pure Python, no rclpy) against the same
   computation written naively with numpy matrix inversion
   (:mod:`benchmarks.naive`), after checking that both give the same rates;
2. controller latency, joint state in to rate command out, p50 / p99, against
   a bare rclpy relay in the same executor (:func:`benchmarks.measure.latency`);
3. the highest loop rate the three nodes hold with no missed cycle, in one
   process and as three processes, with each executor;
4. the comparison run in simulated time: wall time against simulated time;
5. resident memory per node process;
6. the whole arm: a control step of each arm policy on the 6- and 7-joint test
   robots (Jacobian, policy and limits, and with the controller's messages: the
   JointState read, the two rate messages written), beside the wrist's; the tolerance
   policy's QPs along a near miss, with and without an acceleration limit; the loop rate
   the three nodes hold on each arm in one process, and where that one thread's time goes
   in a 1 kHz cycle, node by node (:func:`benchmarks.measure.cycle_costs`).

A missed cycle is a plant step whose command was not computed from the state
the plant published just before (the plant counts them), or a step the
plant's timer did not make.  Times are wall-clock; nothing here is a test.
"""

import argparse
import math
from pathlib import Path
import sys
import time

from benchmarks.common import (diagnostics_listener, machine_line, plant_counters, resident_mib,
                               spin_for, start_process)
from benchmarks.machine_speed import work_time_us
from benchmarks.measure import (ARM_LOOPS, arm_overrides, cycle_costs, latency,
                                loop_rate_one_process, rate_overrides)
from benchmarks.naive import NAIVE, naive_step
import numpy as np
import rclpy
from rclpy.context import Context

from wrist_singularity.core import paper
from wrist_singularity.core.policies import (make_policy, POLICIES, PolicySettings,
                                             WRIST_POLICIES)
from wrist_singularity.nodes.executors import EXECUTORS, make_executor
from wrist_singularity.tools.compare import run_policy
from wrist_singularity.tools.in_process import InProcessLoop
from wrist_singularity.tools.processes import stop_process_group

LOOP_RATES = (250, 500, 750, 1000)
"""Loop rates tried (Hz), up to the nodes' highest (``parameters.MAX_LOOP_RATE``): they refuse
a faster one."""


class BenchmarkError(RuntimeError):
    """A measurement compared two things that are not the same; the text says which."""


def core_steps(count):
    """
    Measure policy steps per second, ours and naive, on random inputs.

    :param count: steps per measurement
    :returns: list of dicts
    """
    rng = np.random.default_rng(6)
    joints = [tuple(x) for x in rng.uniform(-1.3, 1.3, (count, 4))]
    hand_rates = [tuple(x) for x in rng.uniform(-1.0, 1.0, (count, 3))]
    settings = PolicySettings()
    rows = []
    # the check inputs keep the rates within the limits, where the guard on time stays off
    check = list(zip([tuple(x) for x in rng.uniform(-1.0, 1.0, (20, 4))],
                     [tuple(x) for x in rng.uniform(-0.2, 0.2, (20, 3))]))
    for name in WRIST_POLICIES:
        policy = make_policy(name, settings)
        ours = best_rate(lambda: [policy.step(q, w, paper.PERIOD)
                                  for q, w in zip(joints, hand_rates)], count)
        if name not in NAIVE:
            rows.append({'policy': name, 'ours': ours, 'naive': None})
            continue
        memory = {}
        naive = best_rate(lambda: [naive_step(name, q, w, settings, memory)
                                   for q, w in zip(joints, hand_rates)], count)
        policy.reset()
        memory.clear()
        for q, w in check:
            ours_rates = policy.step(q, w, paper.PERIOD).joint_rates
            naive_rates = naive_step(name, q, w, settings, memory)
            if not np.allclose(ours_rates, naive_rates, rtol=1e-6, atol=1e-9):
                raise BenchmarkError(f'{name}: the core gave {list(ours_rates)} and the naive '
                                     f'version {list(naive_rates)} for joints {q}, hand '
                                     f'rates {w}: they do not compute the same thing')
        rows.append({'policy': name, 'ours': ours, 'naive': naive})
    return rows


def arm_steps(count):
    """
    Measure the arm policies' control steps on random poses and twists.

    :param count: steps per measurement
    :returns: list of dicts: robot, joints, policy, step (us), jacobian (us), and on the
        random poses messages (us): the step with the controller's messages
    """
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    rows = []
    for robot in ('ur5e', 'iiwa14'):
        arm = Arm(robot_description(robot))
        rng = np.random.default_rng(8)
        poses = rng.uniform(-1.0, 1.0, (count, len(arm.joint_names)))
        twists = rng.uniform(-0.1, 0.1, (count, 6))
        jacobian = 1e6 / best_rate(lambda: [arm.task_jacobian(q) for q in poses], count)
        messages_of = ControllerMessages(arm)
        states = messages_of.states(poses)
        for name, policy in POLICIES.items():
            if policy.unsupported(arm) or name == 'tolerance':
                # tolerance keeps the commanded orientation: a random pose is a jump of the tool
                # away from it, no step it takes; it is measured along the near miss instead
                continue
            stepping = make_policy(name, arm_settings(arm))
            # the best of seven: this host slows down for seconds at a time, and three runs of
            # 0.6 s each were all within one such slow spell in one benchmark of four
            step = 1e6 / best_rate(lambda: [stepping.step(q, w, 0.005)
                                            for q, w in zip(poses, twists)], count, ARM_REPEATS)

            messages = 1e6 / best_rate(lambda: [messages_of.step(stepping, state, twist)
                                                for state, twist in zip(states, twists)],
                                       count, ARM_REPEATS)
            messages_of.check(lambda: make_policy(name, arm_settings(arm)), states,
                              list(zip(poses, twists)), f'{robot} {name}')
            rows.append({'robot': robot, 'joints': len(arm.joint_names), 'policy': name,
                         'step': step, 'messages': messages, 'jacobian': jacobian})
        if robot == 'ur5e':
            rows += tolerance_steps(arm, jacobian)
            rows += accelerated_tolerance_steps(arm, jacobian)
        else:
            rows.append(tolerant_nullspace_steps(arm, jacobian))
    return rows


ARM_REPEATS = 7
"""Timings of each arm policy's steps, of which the best is reported."""

REPLAY_REPEATS = 25
"""Timings of a replayed run's steps, of which the best is reported: a run of about 400 steps
takes 0.1 s, and seven of them fell within one slow spell of the host (the recommended 7-joint
step read 189-271 us in four benchmarks of one hour; of 25, 201-209 us)."""


class ControllerMessages:
    """
    What the controller does around an arm's step, for the timings with its messages.

    The state is read from a ``JointState``, and the rates are written to its two outputs (a
    ``JointState`` and a ``Float64MultiArray`` in the arm's joint order).

    :param arm: the arm
    """

    def __init__(self, arm):
        from wrist_singularity.core.configuration import chain_map
        from wrist_singularity.nodes.conversions import JointReader, RateCommand
        joint_map = chain_map(arm)
        self._names = list(arm.joint_names)
        self._reader = JointReader(joint_map, 'position')
        self._written = RateCommand(joint_map, arm.joint_names)

    def states(self, poses):
        """Return a ``JointState`` of each pose, as the controller receives them."""
        from sensor_msgs.msg import JointState
        return [JointState(name=self._names, position=np.asarray(q, dtype=float).tolist())
                for q in poses]

    def step(self, stepping, state, twist):
        """Step a policy on a received state and write its rates: the array message."""
        rates = stepping.step(self._reader.read(state), twist, 0.005).joint_rates
        self._written.joint_state(STAMP_NS, rates)
        return self._written.array(rates)

    def check(self, make, received, steps, label, count=20):
        """
        Check that a policy stepped through the messages commands its own rates.

        :param make: callable returning a fresh policy (two are made)
        :param received: the ``JointState`` of each step
        :param steps: the ``(joints, twist)`` of each step
        :param label: what the error names
        :param count: steps compared
        :raises BenchmarkError: for the first step whose rates differ
        """
        direct, through = make(), make()
        for state, (joints, twist) in zip(received[:count], steps[:count]):
            rates = direct.step(joints, twist, 0.005).joint_rates
            sent = self.step(through, state, twist)
            if list(sent.data) != list(rates):
                raise BenchmarkError(f'{label}: the rates through the messages, '
                                     f'{list(sent.data)}, are not its own, {list(rates)}')


STAMP_NS = 1_700_000_000_123_456_789
"""A rate command's stamp (ns), as the controller writes the state's into it."""


def decomposition_costs(count):
    """
    Measure the SVD of the 7-joint arm's 6 x 7 Jacobian alone: numpy's, and the arm's (Eigen's).

    :param count: Jacobians, at random poses
    :returns: ``(numpy's, the arm's)`` in us each, the best of :data:`ARM_REPEATS` timings
    """
    from wrist_singularity.core.arm import Arm, Decomposer
    from wrist_singularity.core.robots import robot_description
    arm = Arm(robot_description('iiwa14'))
    poses = np.random.default_rng(8).uniform(-1.0, 1.0, (count, len(arm.joint_names)))
    jacobians = [np.array(arm.task_jacobian(q)) for q in poses]
    decomposer = Decomposer()
    lapack = 1e6 / best_rate(lambda: [np.linalg.svd(j) for j in jacobians], count, ARM_REPEATS)
    eigen = 1e6 / best_rate(lambda: [decomposer.decomposition(j) for j in jacobians], count,
                            ARM_REPEATS)
    return lapack, eigen


def tolerance_steps(arm, jacobian):
    """
    Measure the tolerance policy's steps along the UR5e-class near miss, and its QP steps.

    The states of one run of the scenario are replayed into a fresh policy, which
    takes the same steps again: the time per step over the passage, and per
    step that solves a QP (the others take the exact inverse).

    :param arm: the UR5e-class arm
    :param jacobian: the Jacobian's cost (us)
    :returns: two rows as :func:`arm_steps`'
    """
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.tools.arm_compare import ORIENTATION_TOLERANCE
    settings = arm_settings(arm, orientation_tolerance=ORIENTATION_TOLERANCE)
    states = run_states(arm, line_near_miss(arm, 'ur5e'), 'tolerance', settings)
    solves = []

    def time_the_qp(policy):
        policy._solve = timing(policy._solve, solves)
    # the best of many short replays: of three, two runs in three of one session read 381 and
    # 474 us a step where the others read 269-286, within a slow spell
    step = 1e6 / best_rate(replayer('tolerance', settings, states, time_the_qp), len(states),
                           REPLAY_REPEATS)
    per_run, solve = per_call(solves)
    common = {'robot': 'ur5e', 'joints': len(arm.joint_names), 'jacobian': jacobian}
    return [dict(common, policy='tolerance, along the near miss', step=step),
            dict(common, policy=f'tolerance, its QP alone ({per_run} of {len(states)} steps)',
                 step=solve)]


ARM_ACCEL = 10.0
"""rad/s^2: the acceleration limit the arm's acceleration tables of ``docs/arm.md`` take."""


def accelerated_tolerance_steps(arm, jacobian):
    """
    Measure the tolerance policy along the UR5e-class near miss under an acceleration limit.

    Where no common factor meets the limit, the step solves a QP of its own for the rates
    nearest the wanted ones (``limits.nearest_within``): the time per step over the passage,
    and per such solve, from replays as in :func:`tolerance_steps`.

    :param arm: the UR5e-class arm
    :param jacobian: the Jacobian's cost (us)
    :returns: two rows as :func:`arm_steps`'
    """
    from wrist_singularity.core.policies import limits
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.tools.arm_compare import ORIENTATION_TOLERANCE
    settings = arm_settings(arm, orientation_tolerance=ORIENTATION_TOLERANCE,
                            max_joint_accel=ARM_ACCEL)
    states = run_states(arm, line_near_miss(arm, 'ur5e'), 'tolerance', settings)
    nearest, solves = limits.nearest_within, []
    limits.nearest_within = timing(nearest, solves)
    try:
        step = 1e6 / best_rate(replayer('tolerance', settings, states), len(states),
                               REPLAY_REPEATS)
    finally:
        limits.nearest_within = nearest
    per_run, solve = per_call(solves)
    common = {'robot': 'ur5e', 'joints': len(arm.joint_names), 'jacobian': jacobian}
    limit = f'max_joint_accel {ARM_ACCEL:g} rad/s^2'
    return [dict(common, policy=f'tolerance, along the near miss, {limit}', step=step),
            dict(common, policy=f'tolerance, {limit}: the nearest rates alone ({per_run} of '
                                f'{len(states)} steps)', step=solve)]


def line_near_miss(arm, robot):
    """
    Return a shipped arm's line near miss, the scenario its replayed steps are timed along.

    :param arm: the arm
    :param robot: its shipped name, for its reference pose
    :returns: the scenario
    """
    from wrist_singularity.tools.arm_compare import REFERENCES, scenarios
    return next(found for found in scenarios(arm, REFERENCES[robot]) if found.case == 'line near')


def replayer(name, settings, states, prepare=None):
    """
    Return a callable that replays a run's states into a fresh policy, as one measurement.

    :param name: the policy
    :param settings: its settings
    :param states: ``(joints, twist)`` pairs, from :func:`run_states`
    :param prepare: called with each fresh policy before its steps (to time a part), or None
    :returns: the callable
    """
    def replay():
        policy = make_policy(name, settings)
        if prepare is not None:
            prepare(policy)
        for joints, twist in states:
            policy.step(joints, twist, 0.005)
    return replay


def timing(function, times):
    """
    Return ``function`` wrapped to add each call's wall time (s) to ``times``.

    :param function: the part to time
    :param times: a list the durations are appended to
    :returns: the wrapper
    """
    def timed(*arguments):
        start = time.perf_counter()
        answer = function(*arguments)
        times.append(time.perf_counter() - start)
        return answer
    return timed


def per_call(times):
    """
    Return the calls per replay and their mean (us), the best replay's of :data:`REPLAY_REPEATS`.

    :param times: every call's duration (s), the replays one after the other
    :returns: ``(calls per replay, us per call)``
    """
    per_run = len(times) // REPLAY_REPEATS
    return per_run, 1e6 * min(sum(times[k * per_run:(k + 1) * per_run]) / max(per_run, 1)
                              for k in range(REPLAY_REPEATS))


def run_states(arm, scenario, name, settings):
    """
    Return the states of one run of a scenario, to replay into a fresh policy.

    :param arm: the arm
    :param scenario: the scenario
    :param name: the policy that makes the run
    :param settings: its settings
    :returns: ``(joints, twist)`` pairs, one per step
    """
    from wrist_singularity.core.arm_motion import run
    result = run(arm, make_policy(name, settings), scenario.start, scenario.motion)
    return list(zip(result.joints, result.twist_cmd))


def tolerant_nullspace_steps(arm, jacobian):
    """
    Measure nullspace with the orientation tolerance along the 7-joint arm's line near miss.

    Its steps with the tool off its commanded orientation solve the tolerance's QP, which a
    random pose, a jump away from that orientation, would make every step: the states of one
    run are replayed into a fresh policy, as :func:`tolerance_steps` does.

    :param arm: the iiwa-class arm
    :param jacobian: the Jacobian's cost (us)
    :returns: a row as :func:`arm_steps`'
    """
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.policies.tolerance import TolerancePolicy
    from wrist_singularity.tools.arm_compare import ORIENTATION_TOLERANCE
    scenario = line_near_miss(arm, 'iiwa14')
    rows, solves = [], []
    solve = TolerancePolicy._solve

    def counted(*arguments):
        # the QP the tolerance lends nullspace, counted where it is solved
        solves.append(None)
        return solve(*arguments)
    for tolerance in (0.0, ORIENTATION_TOLERANCE):
        settings = arm_settings(arm, orientation_tolerance=tolerance)
        states = run_states(arm, scenario, 'nullspace', settings)
        TolerancePolicy._solve = counted
        try:
            rows.append(1e6 / best_rate(replayer('nullspace', settings, states), len(states),
                                        REPLAY_REPEATS))
        finally:
            TolerancePolicy._solve = solve
    per_run = len(solves) // REPLAY_REPEATS
    # the recommended setting's step with the controller's messages, as the goal counts it
    messages_of = ControllerMessages(arm)
    received = messages_of.states([joints for joints, _ in states])

    def replay_through_messages():
        policy = make_policy('nullspace', settings)
        for state, (_, twist) in zip(received, states):
            messages_of.step(policy, state, twist)
    messages = 1e6 / best_rate(replay_through_messages, len(states), REPLAY_REPEATS)
    messages_of.check(lambda: make_policy('nullspace', settings), received, states,
                      'iiwa14 nullspace with the tolerance')
    return {'robot': 'iiwa14', 'joints': len(arm.joint_names), 'jacobian': jacobian,
            'policy': f'nullspace, along the line near miss, orientation_tolerance '
                      f'{math.degrees(ORIENTATION_TOLERANCE):.0f} deg ({per_run} of '
                      f'{len(states)} steps a QP; with none: {rows[0]:.0f} us)',
            'step': rows[1], 'messages': messages}


def best_rate(work, count, repeats=3):
    """
    Return the best of several timings of ``work`` as items per second.

    :param work: callable doing ``count`` items
    :param count: items per call
    :param repeats: timings taken
    :returns: items per second
    """
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        best = min(best, time.perf_counter() - start)
    return count / best


def loop_rate_three_processes(executor_name, rate, seconds):
    """
    Run the three executables as processes at a loop rate and count misses.

    :param executor_name: executor name
    :param rate: Hz
    :param seconds: measured wall seconds (at least 2; the plant reports at 1 Hz)
    :returns: ``(achieved steps per second, missed commands, {node: RSS MiB})``
    """
    overrides = rate_overrides(rate)
    processes = {name: start_process(f'{name}_node', executor_name,
                                     *[arg for p in overrides[name]
                                       for arg in ('-p', f'{p.name}:={p.value}')])
                 for name in ('plant', 'controller', 'command')}
    context = Context()
    rclpy.init(context=context, args=[])
    listener, statuses = diagnostics_listener(context, 'benchmark_listener')
    executor = make_executor('single', context)
    executor.add_node(listener)
    try:
        spin_for(executor, 3.0)
        first = len(plant_counters(statuses))
        spin_for(executor, seconds + 1.0)
        counters = [counter[1:] for counter in plant_counters(statuses)[first:]]
        memory = {name: resident_mib(p.pid) for name, p in processes.items()}
        if len(counters) < 2:
            return 0.0, None, memory
        (t0, steps0, missed0), (t1, steps1, missed1) = counters[0], counters[-1]
        return (steps1 - steps0) / (t1 - t0), missed1 - missed0, memory
    finally:
        executor.shutdown()
        listener.destroy_node()
        rclpy.try_shutdown(context=context)
        for process in processes.values():
            stop_process_group(process)


def one_process_memory(executor_name):
    """
    Return the resident memory of the single-process layout (``wrist_loop``).

    :param executor_name: executor name
    :returns: MiB
    """
    process = start_process('wrist_loop', executor_name)
    try:
        time.sleep(4.0)
        return resident_mib(process.pid)
    finally:
        stop_process_group(process)


def real_time_factor(executor_name):
    """
    Run the comparison (all policies) in simulated time and time it.

    :param executor_name: executor name
    :returns: ``(simulated seconds, wall seconds)``
    """
    context = Context()
    rclpy.init(context=context, args=[])
    loop = InProcessLoop(context, autostart=False, simulated_time=True, executor=executor_name)
    try:
        start = time.monotonic()
        covered = 0.0
        for policy in WRIST_POLICIES:
            messages = run_policy(loop, policy, 60.0, lambda line: None)
            covered += (messages[-1].time_ns - messages[0].time_ns) * 1e-9
        return covered, time.monotonic() - start
    finally:
        loop.close()
        rclpy.try_shutdown(context=context)


def highest_rate(measure, rates):
    """
    Try rising loop rates until two fail; return the rows and the highest held.

    :param measure: callable(rate) returning ``(achieved, missed, ...)``
    :param rates: rates to try, rising
    :returns: ``(rows, highest rate held or None)``
    """
    rows, held, failures = [], None, 0
    for rate in rates:
        result = measure(rate)
        achieved, missed = result[0], result[1]
        ok = missed == 0 and achieved >= 0.98 * rate
        rows.append((rate, achieved, missed, ok) + tuple(result[2:]))
        if ok:
            held, failures = rate, 0
        else:
            failures += 1
            if failures == 2:
                break
    return rows, held


def held_text(held):
    """
    Return the highest rate held, in words.

    :param held: the rate (Hz), or None when no rate tried was held
    :returns: text
    """
    return 'none of the rates tried' if held is None else f'{held} Hz'


def hop_cells(hop):
    """Return a hop's ``p50 / p99`` table cell (us)."""
    return f'{hop[0]:.0f} / {hop[1]:.0f}'


def main(args=None):
    """
    Run the benchmarks and print (and optionally write) the report.

    :param args: command-line arguments (see ``--help``), or None
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--output', type=Path, help='also write the report to this file')
    parser.add_argument('--quick', action='store_true',
                        help='fewer samples and shorter loop runs (about a minute)')
    parser.add_argument('--arm', action='store_true', help='the arm section (6) alone')
    options = parser.parse_args(args)
    seconds = 2.0 if options.quick else 3.0
    lines = [machine_line(work_time_us()), '']

    def emit(line=''):
        print(line, flush=True)
        lines.append(line)

    if options.arm:
        arm_section(options, seconds, emit)
        return finish(options, lines)
    emit('### 1. Core policy steps (pure Python, no rclpy)')
    emit()
    emit('| policy | ours (steps/s) | naive numpy inv (steps/s) | ratio |')
    emit('|---|---|---|---|')
    for row in core_steps(5000 if options.quick else 20000):
        if row['naive'] is None:
            emit(f"| {row['policy']} | {row['ours']:,.0f} | no naive version | |")
        else:
            emit(f"| {row['policy']} | {row['ours']:,.0f} | {row['naive']:,.0f} | "
                 f"{row['ours'] / row['naive']:.1f}x |")
    emit()
    emit('### 2. Controller latency, joint state in to rate command out (ping-pong)')
    emit()
    emit('| executor | controller p50 / p99 (us) | bare relay p50 / p99 (us) | ratio p50 / p99 |')
    emit('|---|---|---|---|')
    samples = 500 if options.quick else 2000
    for executor_name in EXECUTORS:
        measured = latency(executor_name, samples)
        controller, relay = measured['controller'], measured['relay']
        emit(f'| {executor_name} | {hop_cells(controller)} | {hop_cells(relay)} | '
             f'{controller[0] / relay[0]:.2f} / {controller[1] / relay[1]:.2f} |')
    emit()
    emit('### 3. Loop rate held with no missed cycle (three nodes, wall clock)')
    emit()
    emit('| layout | executor | rate tried (Hz) | steps/s achieved | missed commands | held |')
    emit('|---|---|---|---|---|---|')
    memory = {}
    summary = []
    for executor_name in EXECUTORS:
        rows, held = highest_rate(
            lambda rate: loop_rate_one_process(executor_name, rate, seconds), LOOP_RATES)
        for rate, achieved, missed, ok, *_ in rows:
            emit(f'| one process | {executor_name} | {rate} | {achieved:.0f} | {missed} | '
                 f"{'yes' if ok else 'no'} |")
        summary.append(f'one process, {executor_name}: {held_text(held)}')
    for executor_name in EXECUTORS:
        rows, held = highest_rate(
            lambda rate: loop_rate_three_processes(executor_name, rate, seconds), LOOP_RATES)
        for rate, achieved, missed, ok, rss in rows:
            emit(f'| three processes | {executor_name} | {rate} | {achieved:.0f} | {missed} | '
                 f"{'yes' if ok else 'no'} |")
            memory[executor_name] = rss
        summary.append(f'three processes, {executor_name}: {held_text(held)}')
    emit()
    emit('Highest rate held: ' + '; '.join(summary) + '.')
    emit()
    emit('### 4. Comparison run (all policies) in simulated time')
    emit()
    emit('| executor | simulated (s) | wall (s) | real-time factor |')
    emit('|---|---|---|---|')
    for executor_name in EXECUTORS:
        covered, wall = real_time_factor(executor_name)
        emit(f'| {executor_name} | {covered:.1f} | {wall:.2f} | {covered / wall:.1f} |')
    emit()
    emit('### 5. Resident memory')
    emit()
    emit('| process | single (MiB) | events (MiB) |')
    emit('|---|---|---|')
    for name in ('plant', 'controller', 'command'):
        values = [memory.get(e, {}).get(name) for e in EXECUTORS]
        emit(f'| {name}_node | ' + ' | '.join('n/a' if v is None else f'{v:.0f}'
                                              for v in values) + ' |')
    emit('| wrist_loop (all three) | ' + ' | '.join(
        f'{one_process_memory(e):.0f}' for e in EXECUTORS) + ' |')
    emit()
    emit(f'Limit used by the policies: {math.degrees(paper.MAX_JOINT_RATE):.0f} deg/s.')
    arm_section(options, seconds, emit)
    return finish(options, lines)


def finish(options, lines):
    """
    Write the report where asked.

    :param options: the parsed arguments
    :param lines: the report's lines
    :returns: exit status 0
    """
    if options.output:
        options.output.write_text('\n'.join(lines) + '\n')
    return 0


def arm_section(options, seconds, emit):
    """
    Emit section 6: the arm's control steps beside the wrist's, and its loop rate.

    :param options: the parsed arguments
    :param seconds: measured seconds per loop rate
    :param emit: callable taking a line
    """
    emit()
    emit('### 6. The whole arm')
    emit()
    wrist = {row['policy']: 1e6 / row['ours']
             for row in core_steps(2000 if options.quick else 5000)}
    emit('| robot | joints | policy | control step (us) | with its messages (us) | '
         "of it the Jacobian (us) | the wrist's step (us) |")
    emit('|---|---|---|---|---|---|---|')
    for row in arm_steps(1000 if options.quick else 3000):
        same = wrist.get(row['policy'])
        messages = row.get('messages')
        emit(f"| {row['robot']} | {row['joints']} | {row['policy']} | {row['step']:.0f} | "
             f"{'—' if messages is None else f'{messages:.0f}'} | {row['jacobian']:.0f} | "
             f"{'—' if same is None else f'{same:.0f}'} |")
    emit()
    lapack, eigen = decomposition_costs(1000 if options.quick else 3000)
    emit(f"The 7-joint arm's 6 x 7 Jacobian decomposed alone, in a loop of its own: numpy's SVD "
         f"{lapack:.0f} us, the arm's (Eigen's Jacobi SVD) {eigen:.0f} us.")
    emit()
    emit('| layout | executor | rate tried (Hz) | steps/s achieved | missed commands | held |')
    emit('|---|---|---|---|---|---|')
    highest = []
    for layout, robot, policy in ARM_LOOPS:
        rows, held = highest_rate(
            lambda rate: loop_rate_one_process(
                'events', rate, seconds, overrides=arm_overrides(rate, robot, policy)),
            LOOP_RATES)
        for rate, achieved, missed, ok, *_ in rows:
            emit(f'| {layout}, one process | events | {rate} | {achieved:.0f} | {missed} | '
                 f"{'yes' if ok else 'no'} |")
        highest.append(f'{held_text(held)} ({layout})')
    emit()
    emit(f"Highest rate held on the arm: {'; '.join(highest)}.")
    emit()
    cycle_section(seconds, emit)


CYCLE_LOOPS = (('the wrist, redundant', None),
               *((layout, (robot, policy)) for layout, robot, policy in ARM_LOOPS))
"""The 1 kHz loops whose cycle is split: the wrist's, which section 3 runs, then the arms'."""


def cycle_section(seconds, emit):
    """
    Emit where the one thread's time goes in a cycle of each loop at 1 kHz.

    :param seconds: measured seconds per loop
    :param emit: callable taking a line
    """
    rate = max(LOOP_RATES)
    emit(f"Where one thread's time goes at {rate} Hz, per plant step (us of CPU; each node's "
         'callbacks hold its publications; the rest is the executor taking each message, '
         'making its Python object, running timers):')
    emit()
    emit('| loop | the thread | plant | controller | command | of them publishing '
         '(messages) | the rest | steps/s | missed commands |')
    emit('|---|---|---|---|---|---|---|---|---|')
    for layout, arm in CYCLE_LOOPS:
        overrides = None if arm is None else arm_overrides(rate, *arm)
        costs = cycle_costs(rate, seconds, overrides)
        emit(f"| {layout} | {costs['thread']:.0f} | {costs['plant']:.0f} | "
             f"{costs['controller']:.0f} | {costs['command']:.0f} | "
             f"{costs['publishing']:.0f} ({costs['publications']:.1f}) | "
             f"{costs['executor']:.0f} | {costs['achieved']:.0f} | {costs['missed']} |")


if __name__ == '__main__':
    sys.exit(main())
