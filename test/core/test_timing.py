"""Fresh inputs, trustworthy stamps and measured steps, on clocks the test sets."""

import pytest

from wrist_singularity.core.timing import (Freshness, RateWatch, STAMP_TOLERANCE, StampCheck,
                                           step_length, StepGrid, whole_ns)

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
