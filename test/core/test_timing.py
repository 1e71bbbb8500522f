"""Fresh inputs, trustworthy stamps and measured steps, on clocks the test sets."""

from hypothesis import given, settings, strategies as st
import pytest

from wrist_singularity.core.pacing import Pacer
from wrist_singularity.core.timing import (Freshness, RateWatch, STAMP_TOLERANCE, StampCheck,
                                           StateSteps, step_length, StepGrid, whole_ns)

S = 1_000_000_000


def test_an_input_is_stale_when_either_clock_says_so():
    freshness = Freshness(0.5)
    assert not freshness.fresh(0, 0) and not freshness.ever
    freshness.arrived(10 * S, 100 * S)
    assert freshness.fresh(10 * S + S // 4, 100 * S + S // 4)
    # a frozen node clock: the monotonic clock still ages the input
    assert not freshness.fresh(11 * S, 100 * S)
    # a simulated clock running fast: the node clock ages it
    assert not freshness.fresh(10 * S, 101 * S)


def test_the_time_an_input_stays_fresh_is_set_by_the_older_clock():
    freshness = Freshness(0.5)
    assert freshness.remaining(0, 0) == float('inf')
    freshness.arrived(10 * S, 100 * S)
    assert freshness.remaining(10 * S + S // 10, 100 * S) == pytest.approx(0.4)
    assert freshness.remaining(10 * S, 100 * S + S // 5) == pytest.approx(0.3)
    assert freshness.remaining(11 * S, 100 * S) == 0.0
    # the node clock went back: stale at once
    assert freshness.remaining(10 * S, 99 * S) == 0.0


def test_a_clock_that_went_back_makes_every_input_stale():
    freshness = Freshness(0.5)
    freshness.arrived(10 * S, 110 * S)
    assert freshness.age(10 * S, 0) == float('inf')
    freshness.forget()
    assert not freshness.ever


@pytest.mark.parametrize('stamp, taken, words', [
    (0, 50 * S, 'stamped 0'),
    (50 * S + int((STAMP_TOLERANCE + 0.1) * S), None, 'ahead of'),
    (50 * S - 2 * S, None, 'older than'),
    (50 * S - S // 10, 50 * S - S // 10, None),
])
def test_stamps_are_judged_against_the_node_clock(stamp, taken, words):
    time_ns, problem = StampCheck(1.0, 'joint_states').judge(stamp, 50 * S)
    assert time_ns == taken
    assert (problem is None) if words is None else (words in problem)


def test_a_stamp_not_after_the_last_one_taken_is_dropped():
    check = StampCheck(1.0, 'joint_states')
    assert check.judge(50 * S, 50 * S) == (50 * S, None)
    time_ns, problem = check.judge(50 * S, 50 * S)
    assert time_ns is None and 'before the last one' in problem
    check.forget()
    assert check.judge(50 * S - S // 2, 50 * S) == (50 * S - S // 2, None)


def test_a_step_is_the_measured_time_between_states_bounded():
    assert step_length(10 * S, None, 1 / 30, 0.5) == pytest.approx(1 / 30)
    assert step_length(10 * S, 10 * S - S // 10, 1 / 30, 0.5) == pytest.approx(0.1)
    assert step_length(10 * S, 10 * S - 1000, 1 / 30, 0.5) == pytest.approx(1 / 30)
    assert step_length(10 * S, 0, 1 / 30, 0.5) == 0.5


def test_a_rate_far_from_the_configured_one_is_said():
    watch = RateWatch(30.0)
    assert all(watch.interval(1 / 30) is None for _ in range(50))
    warnings = [watch.interval(0.2) for _ in range(50)]
    assert warnings[0] is None and 'arrive at 5.0' in warnings[-1]


MS = 1_000_000


def test_steps_on_a_late_timer_are_stamped_on_the_grid_and_in_order():
    grid = StepGrid(0.010)
    # a tick 5.1 ms late rounds up to 20 ms; the catch-up tick at 16 ms must come after it
    # (it was stamped 16 ms, before the last state, and the controller dropped it)
    ticks = [0, 10 * MS + 200_000, 15_100_000, 16 * MS, 30 * MS + 300_000, 40 * MS]
    stamps = [grid.stamp(now) for now in ticks]
    assert stamps == [0, 10 * MS, 20 * MS, 30 * MS, 40 * MS, 50 * MS]
    assert all(later > earlier for earlier, later in zip(stamps, stamps[1:]))
    # once the ticks are on time again, the stamps are the nearest whole periods
    assert [grid.stamp(now) for now in (70 * MS + 400_000, 80 * MS)] == [70 * MS, 80 * MS]


def test_a_clock_set_back_starts_the_grid_again_and_a_new_period_keeps_the_order():
    grid = StepGrid(0.010)
    grid.stamp(100 * S)
    assert grid.stamp(100 * S + 10 * MS) == 100 * S + 10 * MS
    assert grid.stamp(50 * S + 3) == 50 * S + 3
    assert grid.stamp(50 * S + 10 * MS) == 50 * S + 10 * MS + 3
    grid.set_period(0.004)
    assert grid.stamp(50 * S + 11 * MS) == 50 * S + 14 * MS + 3
    assert grid.stamp(50 * S + 18 * MS + 3) == 50 * S + 18 * MS + 3


def test_bounds_in_whole_nanoseconds_keep_the_verdicts_of_seconds():
    # 3.5 ns: rounding to the nearest (4) would take an input 4 ns old, which is older
    assert whole_ns(3.5e-9) == 3
    assert StampCheck(3.5e-9, 'x').judge(100, 104)[0] is None
    assert StampCheck(3.5e-9, 'x').judge(100, 103) == (100, None)
    freshness = Freshness(3.5e-9)
    freshness.arrived(0, 0)
    assert freshness.fresh(3, 3) and not freshness.fresh(4, 4)


class ComposedSteps:
    """What a node did with each state before StateSteps: the four parts called one by one."""

    def __init__(self, max_age, timeout, rate):
        self.stamps = StampCheck(max_age, 'joint_states')
        self.freshness = Freshness(timeout)
        self.pacer = Pacer(rate)
        self.last_step_ns = None

    def take(self, stamp_ns, monotonic_ns, node_ns):
        time_ns, problem = self.stamps.judge(stamp_ns, node_ns)
        if time_ns is None:
            return None, None, problem
        self.freshness.arrived(monotonic_ns, node_ns)
        if not self.pacer.due(time_ns * 1e-9):
            return time_ns, None, problem
        dt = step_length(time_ns, self.last_step_ns, self.pacer.period, self.freshness.timeout)
        self.last_step_ns = time_ns
        return time_ns, dt, problem


# stamps around the clock (ahead, just within the age, just past it) and around the last one
STAMP_OFFSETS = st.sampled_from([0, 1, -1, 2_000_000, -5_000_000, -10_000_000, -10_000_001,
                                 int(STAMP_TOLERANCE * S), int(STAMP_TOLERANCE * S) + 1, 3 * S])
# the clock standing still or moving by parts of the 3.3 ms period
ADVANCES = st.sampled_from([0, 1, 1_000_000, 1_700_000, 3_300_000, 8_000_000, S])
KINDS = st.sampled_from(['stamped', 'stamped', 'repeated', 'before the last', 'after the last',
                         'zero', 'negative', 'restart', 'forget'])


@settings(deadline=None, max_examples=300)
@given(start=st.sampled_from([1_000 * S, 1_000_000]),  # a simulated clock starts near zero
       events=st.lists(st.tuples(ADVANCES, STAMP_OFFSETS, KINDS), max_size=40),
       # a timeout shorter than the period too: the step is then always the timeout
       timeout=st.sampled_from([0.5, 0.002]))
def test_state_steps_take_each_state_as_its_four_parts_do(start, events, timeout):
    steps = StateSteps(0.01, timeout, 300.0, 'joint_states')
    parts = ComposedSteps(0.01, timeout, 300.0)
    now = last = start
    for advance, offset, kind in events:
        now += advance
        if kind == 'restart':  # standing still: the next step is a first step
            steps.restart()
            parts.last_step_ns = None
            continue
        if kind == 'forget':  # a clock jump
            steps.forget()
            parts = ComposedSteps(0.01, timeout, 300.0)
            continue
        stamp = {'stamped': now + offset, 'repeated': last, 'before the last': last - 1,
                 'after the last': last + 1, 'zero': 0, 'negative': -S}[kind]
        taken = steps.take(stamp, now // 7, now)
        assert taken == parts.take(stamp, now // 7, now)
        assert steps.fresh(now // 7, now) == parts.freshness.fresh(now // 7, now)
        assert steps.last_step_ns == parts.last_step_ns
        last = taken[0] if taken[0] is not None else last


@settings(deadline=None, max_examples=300)
@given(arrived=st.tuples(st.integers(0, 10 * S), st.integers(0, 10 * S)),
       ages=st.tuples(st.integers(-S, S), st.integers(-S, S)),
       timeout=st.sampled_from([0.1, 3.5e-9, 0.25]))
def test_an_input_is_fresh_while_its_age_on_both_clocks_is_within_the_timeout(arrived, ages,
                                                                              timeout):
    freshness = Freshness(timeout)
    freshness.arrived(*arrived)
    monotonic_ns, node_ns = arrived[0] + ages[0], arrived[1] + ages[1]
    # a node clock that went back leaves the input stale; the monotonic one never goes back
    expected = ages[1] >= 0 and max(ages) <= whole_ns(timeout)
    assert freshness.fresh(monotonic_ns, node_ns) == expected


def test_state_steps_measure_the_time_between_steps():
    steps = StateSteps(1.0, 0.5, 100.0, 'joint_states')
    assert steps.take(100 * S, 0, 100 * S) == (100 * S, 0.01, None)
    assert steps.interval_ns is None
    assert steps.take(100 * S + S // 20, 0, 100 * S + S // 20) == (100 * S + S // 20, 0.05, None)
    assert steps.interval_ns == S // 20
    steps.timeout = 0.02  # the longest step follows the timeout
    assert steps.take(100 * S + S // 10, 0, 100 * S + S // 10)[1] == 0.02
