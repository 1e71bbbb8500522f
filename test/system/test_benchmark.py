"""The benchmark's measurements run and measure the same computation (no timing asserts)."""

import os
import time

import pytest

from wrist_singularity.tools import benchmark


def test_core_steps_compare_equal_computations():
    rows = benchmark.core_steps(200)
    assert [row['policy'] for row in rows] == ['raw', 'scaled', 'redundant', 'gradient', 'pinv',
                                               'nullspace', 'dls']
    assert all(row['ours'] > 0 for row in rows)
    assert all(row['naive'] > 0 for row in rows if row['policy'] != 'nullspace')
    assert [row['naive'] for row in rows if row['policy'] == 'nullspace'] == [None]


def test_latency_measures_every_path():
    measured = benchmark.latency('events', 20)
    assert sorted(measured) == ['controller', 'policy_relay', 'raw_relay', 'relay']
    for name in measured:
        p50, p99 = measured[name]
        assert 0 < p50 <= p99


def test_the_controller_and_the_policy_relay_are_pinged_after_a_bare_relay(monkeypatch):
    from rclpy.publisher import Publisher
    pinged = []
    publish = Publisher.publish

    def record(publisher, msg):
        if publisher.topic_name in ('/joint_states', '/relay_in', '/raw_relay_in',
                                    '/policy_relay_in'):
            pinged.append(publisher.topic_name)
        publish(publisher, msg)

    monkeypatch.setattr(Publisher, 'publish', record)
    benchmark.latency('events', 3)
    for target in ('/joint_states', '/policy_relay_in'):
        before = [pinged[k - 1] for k in range(1, len(pinged)) if pinged[k] == target]
        assert len(before) >= 102  # 103 rounds; the controller's first ping has none before it
        # the bare relays run rclpy's code only: none of the reader, the policy or the writer
        assert set(before) <= {'/relay_in', '/raw_relay_in'}, target


def test_the_policy_relay_answers_a_state_with_the_policy_s_rates(context):
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState
    from wrist_singularity.core.policies import make_policy, PolicySettings
    joints = (1.5, 0.3, 0.2, 0.0)
    relay = benchmark.PolicyRelay(make_policy('scaled', PolicySettings(max_joint_rate=0.4)),
                                  context=context)
    try:
        answers = []
        relay._publish = answers.append
        state = JointState(name=['psi', 'theta', 'phi', 'alpha'], position=list(joints))
        state.header.stamp.sec, state.header.stamp.nanosec = 3, 7
        next(iter(relay.subscriptions)).callback(serialize_message(state))
        answer = deserialize_message(answers[0], JointState)
    finally:
        relay.destroy_node()
    expected = make_policy('scaled', PolicySettings(max_joint_rate=0.4)).step(
        joints, benchmark.PING_HAND_RATES, 1.0 / benchmark.CONTROL_RATE)
    assert expected.scale < 1.0  # the policy's own limit acted
    assert tuple(answer.velocity) == expected.joint_rates
    assert (answer.header.stamp.sec, answer.header.stamp.nanosec) == (3, 7)


def test_no_loop_rate_tried_is_one_the_nodes_refuse():
    from wrist_singularity.nodes.parameters import MAX_LOOP_RATE
    assert max(benchmark.LOOP_RATES) == MAX_LOOP_RATE


def test_highest_rate_stops_after_two_failures():
    results = {250: (250.0, 0), 500: (400.0, 3), 750: (500.0, 9), 1000: (1000.0, 0)}
    rows, held = benchmark.highest_rate(lambda rate: results[rate], [250, 500, 750, 1000])
    assert held == 250
    assert [row[0] for row in rows] == [250, 500, 750]


def test_the_fleet_runs_wrists_in_one_process_and_counts_their_misses():
    from wrist_singularity.tools import fleet
    timeline, callbacks = [], fleet.CallbackTimes()
    figures = fleet.one_process(2, 2.0, timeline=timeline, callbacks=callbacks)
    # two plants at 30 Hz for 2 s
    assert 100 <= figures['steps'] <= 140
    assert figures['missed'] >= 0 and figures['cpu'] > 0.0
    # the second wrist may fit in pages the first left free: its growth can be 0
    assert 0.0 <= figures['per_extra_wrist'] < 50.0
    assert 0.0 <= figures['stolen'] <= os.cpu_count()
    # a line per second, which add up to the whole
    assert len(timeline) == 2
    assert 0.9 < timeline[0].end < timeline[1].end
    assert sum(second.missed for second in timeline) == figures['missed']
    assert all(second.cores > 0.0 for second in timeline)
    # the probe timed its work in each second, about as fast as over the whole run
    assert all(0.2 < second.slowdown < 5.0 for second in timeline)
    # the timed callbacks' mean, second by second, and how the two wrists interleave: between
    # two callbacks of one wrist, at most the other wrist's four of a step (plant timer, state,
    # pose, command) and its hand rates while on the path, at the median
    assert all(1.0 < second.callback_us < 20_000.0 for second in timeline)
    assert all(0 <= second.interleaving <= 5 for second in timeline)
    # every joint state of both plants reached its controller through the timed callback
    states, plant_steps = (callbacks.totals['controller <- joint_states'][1],
                           callbacks.totals[f'plant timer, {1 / 30:g} s'][1])
    assert abs(states - figures['steps']) <= 4 and abs(plant_steps - figures['steps']) <= 4
    # the table's rates cover the measurement only, not the teardown after it
    plant_row = next(line for line in callbacks.table() if line.startswith('| plant timer, 0.03'))
    assert 50 <= float(plant_row.split('|')[2]) <= 70


def test_the_callback_order_times_every_call_in_both_orders():
    from wrist_singularity.tools import fleet
    in_a_row, in_turn = fleet.callback_order(wrists=2, repeats=2, rounds=1, gap=0.0)
    assert 1.0 < in_a_row < 20_000.0 and 1.0 < in_turn < 20_000.0


def test_the_callback_order_spins_its_busy_gaps_and_sleeps_the_others():
    from wrist_singularity.tools import fleet
    calls, gap = 2 * 2 * 2, 0.05  # two orders of two wrists called twice each
    used = {}
    for busy in (True, False):
        start = time.process_time()
        fleet.callback_order(wrists=2, repeats=2, rounds=1, gap=gap, busy=busy)
        used[busy] = time.process_time() - start
    # spun, the gaps alone take calls * gap of CPU; slept, next to none (the nodes take some).
    # A busy host takes some of the spun gaps' wall time for itself (steal), hence the half
    assert used[True] - used[False] >= 0.5 * calls * gap, used


def test_thread_seconds_put_the_main_threads_time_under_main():
    from wrist_singularity.tools import fleet
    pid = os.getpid()
    before = fleet.thread_seconds([pid])
    end = time.process_time() + 0.3
    while time.process_time() < end:
        pass
    after = fleet.thread_seconds([pid, 2 ** 22 + 1])  # a pid that is not there is skipped
    assert after['main'] - before['main'] >= 0.2
    # threads that ended no longer count, so the threads add up to at most the process
    assert sum(after.values()) <= fleet.cpu_seconds(pid) + 0.05


def test_the_summary_sets_the_windows_with_misses_against_the_others():
    from wrist_singularity.tools import fleet
    timeline = [fleet.Second(1.0, 0, 0.5, 1.0, 100.0, 1),
                fleet.Second(2.0, 40, 1.0, 1.2, 150.0, 14),
                fleet.Second(3.0, 0, 0.5, 0.8, 80.0, 0)]
    assert fleet.slowdown_summary(timeline) == (
        'on average, in the 1 windows with misses: the machine 1.20 times slower, a callback '
        '150 us, 14.0 callbacks of other wrists between two of one wrist (the median of a '
        'window); in the 2 windows without: the machine 0.90 times slower, a callback 90 us, '
        '0.5 callbacks of other wrists between two of one wrist (the median of a window)')
    # untimed callbacks and no misses: only what was measured
    assert fleet.slowdown_summary([fleet.Second(1.0, 0, 0.5, 1.0, None, None)]) == (
        'on average, in the 1 windows without: the machine 1.00 times slower')


def test_the_callback_order_refuses_no_wrists_with_a_reason(capsys):
    from wrist_singularity.tools import fleet
    try:
        fleet.main(['--order', '--wrists', '0'])
    except SystemExit as stop:
        assert stop.code == 2
    else:
        raise AssertionError('--order --wrists 0 was not refused')
    assert '--wrists must be at least 1' in capsys.readouterr().err


def test_the_fleet_table_gives_each_row_every_column_and_the_machine_speed(tmp_path):
    from wrist_singularity.tools import fleet
    output = tmp_path / 'fleet.md'
    assert fleet.main(['--wrists', '1', '--seconds', '2', '--layouts', 'one', '--warm-up', '0',
                       '--output', str(output)]) == 0
    header, rule, only_row = output.read_text().splitlines()
    cells = [cell.strip() for cell in only_row.strip('|').split('|')]
    assert len(cells) == header.count('|') - 1 == rule.count('---')
    assert cells[:2] == ['one', '1']
    # one plant at 30 Hz for 2 s: its steps against the 60 due
    assert 90.0 <= float(cells[3]) <= 110.0
    assert float(cells[3]) == pytest.approx(100 * int(cells[2]) / 60, abs=5.0)
    assert header.rstrip(' |').endswith('fixed work before it (us)')
    assert 1.0 < float(cells[-1]) < 100_000.0


def test_the_package_runs_before_its_floor_whatever_order_the_layouts_are_given_in(tmp_path):
    from wrist_singularity.tools import fleet
    output = tmp_path / 'fleet.md'
    assert fleet.main(['--wrists', '1', '--seconds', '2', '--layouts', 'relays', 'one',
                       '--warm-up', '0', '--output', str(output)]) == 0
    header, _, *rows = output.read_text().splitlines()
    cells = [[cell.strip() for cell in row.strip('|').split('|')] for row in rows]
    assert [row[0] for row in cells] == ['one', 'relays']
    # a wrist of relays answers its plant: 30 Hz for 2 s
    assert 50 <= int(cells[1][2].replace(',', '')) <= 70
    # every column, but none of the memory the package's wrist left in the process
    assert len(cells[1]) == header.count('|') - 1
    assert cells[1][7:10] == ['', '', ''] and float(cells[0][7]) > 0.0


def test_a_process_each_gives_the_steps_due_from_the_plants_own_clocks():
    from wrist_singularity.tools import fleet
    figures = fleet.processes(1, 2.0)
    assert figures['reporting'] == 1
    # the counts come from reports about a second apart: what lies between two of them
    assert 30.0 <= figures['due'] <= 120.0
    assert figures['steps'] == pytest.approx(figures['due'], abs=2.0)


def test_a_loop_too_late_to_step_at_30_hz_shows_in_the_table_with_no_command_missed():
    from wrist_singularity.tools import fleet
    # 160 wrists on the 2026-12-21 host: every step had its answer, but the steps came late
    figures = {'steps': 88_469, 'due': 96_000.0, 'missed': 0, 'cpu': 0.98,
               'per_extra_wrist': 4.6, 'memory': 800.0, 'stolen': 0.0, 'work_us': 140.0}
    cells = [cell.strip() for cell in fleet.row('one', 160, figures).strip('|').split('|')]
    assert cells[2:5] == ['88,469', '92.2', '0']


def plant_status(namespace, steps, missed):
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    return DiagnosticStatus(name=f'{namespace}/plant: wrist model', values=[
        KeyValue(key='steps', value=str(steps)),
        KeyValue(key='missed_commands', value=str(missed)), KeyValue(key='time', value='0.0')])


def test_misses_are_noted_per_plant_when_they_come_and_not_for_a_plant_seen_late(loop):
    from rclpy.node import Node
    from wrist_singularity.tools import fleet
    statuses = [plant_status('/w0', 10, 3)]
    reports = iter([[plant_status('/w0', 20, 3)],
                    [plant_status('/w0', 30, 5), plant_status('/w1', 30, 7)],
                    [plant_status('/w0', 40, 5), plant_status('/w1', 40, 7)]])
    node = loop.add(Node('reports', context=loop.context))
    node.create_timer(0.3, lambda: statuses.extend(next(reports, [])))
    misses, since = [], time.monotonic()
    fleet.spin_noting_misses(loop.executor, statuses, 2.0, misses, since)
    # /w0 missed 2 between the first and second report (0.6 s in); /w1's 7 came before it was seen
    assert [(namespace, missed) for _, namespace, missed in misses] == [('/w0', 2)]
    assert 0.6 <= misses[0][0] <= 2.0 + fleet.MISS_STEP


def test_every_timed_controller_callback_is_a_step_that_follows_the_hand_command(monkeypatch):
    published = []

    class Recording(benchmark.ControllerNode):
        def _publish_rates(self, sec, nanosec, rates):
            published.append(rates)
            super()._publish_rates(sec, nanosec, rates)

    monkeypatch.setattr(benchmark, 'ControllerNode', Recording)
    # a command sent once goes stale within the run: 30 calls each way take 0.25 s
    monkeypatch.setattr(benchmark, 'PING_COMMAND_TIMEOUT', 0.05, raising=False)
    benchmark.callback_cost(30)
    assert len(published) == 60
    assert all(rates == published[0] for rates in published)
    assert abs(published[0][1]) > 0.1  # theta follows the commanded q of 0.5 rad/s
