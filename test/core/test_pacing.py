"""Pacing of event-driven steps by stamps."""

import numpy as np
import pytest

from wrist_singularity.core.pacing import Pacer


def count_taken(pacer, times):
    """
    Return how many of ``times`` the pacer takes.

    :param pacer: a Pacer
    :param times: event times
    :returns: the count
    """
    return sum(pacer.due(t) for t in times)


def test_same_rate_with_jitter_takes_every_event():
    times = [k / 30 + (0.012 if k % 2 else -0.012) for k in range(300)]
    assert count_taken(Pacer(30.0), times) == 300


def test_never_more_than_the_rate_over_any_second():
    times = [k / 2000 for k in range(20000)]
    pacer = Pacer(30.0)
    taken = [t for t in times if pacer.due(t)]
    for start in np.arange(0.0, 9.0, 0.25):
        assert sum(start <= t < start + 1.0 for t in taken) <= 31


@pytest.mark.parametrize('source_rate, expected', [(1000.0, 300), (2000.0, 300), (60.0, 300)])
def test_faster_source_is_thinned_to_the_rate(source_rate, expected):
    times = [k / source_rate for k in range(int(10 * source_rate))]
    assert count_taken(Pacer(30.0), times) == pytest.approx(expected, abs=1)


def test_time_going_back_restarts():
    pacer = Pacer(10.0)
    assert pacer.due(5.0)
    assert not pacer.due(5.01)
    assert pacer.due(0.0)


def test_set_rate():
    pacer = Pacer(10.0)
    pacer.set_rate(100.0)
    assert count_taken(pacer, [k / 1000 for k in range(1000)]) == pytest.approx(100, abs=1)


def test_restart_takes_the_next_event_and_keeps_the_rate():
    pacer = Pacer(10.0)
    assert pacer.due(5.0)
    assert not pacer.due(5.01)
    pacer.restart()
    assert pacer.due(5.02)
    assert pacer.period == 0.1
    later = [5.02 + k / 1000 for k in range(1, 1001)]
    assert count_taken(pacer, later) == pytest.approx(10, abs=1)
