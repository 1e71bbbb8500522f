"""
How fast this machine runs now: one fixed piece of work, timed over and over.

On a shared virtual machine the host can slow every core for a while without
taking any of them away, so ``/proc/stat`` shows no steal time, and the
hosts this machine lands on differ several times in speed.
:func:`work_time_us` is the median time of the same few hundred microseconds
of arithmetic over a second: the benchmarks print it beside their results,
so that figures are compared only between runs on hosts of about the same
speed.

Usage::

    python -m benchmarks.machine_speed
"""

import statistics
import sys
import time

PERIOD = 0.01
"""Seconds from one timing of the work to the next."""

WORK_STEPS = 2000
"""Additions in one piece of work: 0.1 to 0.4 ms on the hosts seen so far."""


def fixed_work(steps=WORK_STEPS):
    """
    Do the same arithmetic every time.

    :param steps: how many additions
    :returns: their sum, so that nothing is left out
    """
    total = 0.0
    for step in range(steps):
        total += step * 0.5
    return total


def sample(seconds, period=PERIOD):
    """
    Time :func:`fixed_work` every ``period`` seconds for ``seconds``.

    :param seconds: how long
    :param period: seconds between timings
    :returns: list of nanoseconds each took
    """
    durations = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        time.sleep(period)
        start = time.perf_counter_ns()
        fixed_work()
        durations.append(time.perf_counter_ns() - start)
    return durations


def work_time_us(seconds=1.0):
    """
    Return the fixed work's median time over a while: how fast the host is now.

    :param seconds: how long to sample
    :returns: microseconds
    """
    return statistics.median(sample(seconds)) * 1e-3


def main(args=None):
    """
    Print the fixed work's median time.

    :param args: unused
    :returns: exit status
    """
    print(f'the fixed work took {work_time_us():.0f} us (median over a second)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
