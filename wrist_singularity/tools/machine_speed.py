"""
How fast this machine runs from moment to moment: one fixed piece of work, timed over and over.

On a shared virtual machine the host can slow every core for a second or so
without taking any of them away, so ``/proc/stat`` shows no steal time.  A
process of its own (so on the core the measured one leaves free) times the
same few hundred microseconds of arithmetic every :data:`PERIOD`.
:func:`slowdowns` divides the median of each window by the median of the
whole run: 1.3 for a window in which the machine ran 1.3 times slower.  The
probe keeps its core busy about a twentieth of the time.

:func:`work_time_us` is the same work's median time over a second: a figure
of how fast the host is, which the benchmarks print beside their results,
since the hosts this VM lands on differ several times in speed.

Usage::

    python -m wrist_singularity.tools.machine_speed --seconds 30 --output speed.txt
"""

import argparse
from pathlib import Path
import statistics
import subprocess
import sys
import tempfile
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
    :returns: list of ``(monotonic ns at the start, ns it took)``
    """
    samples = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        time.sleep(period)
        start = time.monotonic_ns()
        fixed_work()
        samples.append((start, time.monotonic_ns() - start))
    return samples


def work_time_us(seconds=1.0):
    """
    Return how long the fixed work takes on this machine now.

    :param seconds: how long to sample it (:func:`sample`)
    :returns: the median time of one piece of work (us)
    """
    return statistics.median(duration for _, duration in sample(seconds)) * 1e-3


def slowdowns(samples, windows):
    """
    Return how much slower the work ran in each window than over the whole run.

    :param samples: ``(start ns, duration ns)`` pairs from :func:`sample`
    :param windows: ``(start ns, end ns)`` pairs on the monotonic clock
    :returns: one ratio of medians per window, or None for a window with no sample
    """
    if not samples:
        return [None] * len(windows)
    overall = statistics.median(duration for _, duration in samples)
    ratios = []
    for start, end in windows:
        inside = [duration for at, duration in samples if start <= at < end]
        ratios.append(statistics.median(inside) / overall if inside else None)
    return ratios


class SpeedProbe:
    """
    :func:`sample` in a process of its own while a measurement runs.

    Use as a context manager; :meth:`samples` reads what it timed once it has ended.

    :param seconds: how long the probe runs
    """

    def __init__(self, seconds):
        self._folder = tempfile.TemporaryDirectory(prefix='machine_speed_')
        self._output = Path(self._folder.name) / 'samples.txt'
        self._process = subprocess.Popen(
            [sys.executable, '-m', 'wrist_singularity.tools.machine_speed',
             '--seconds', f'{seconds:g}', '--output', str(self._output)])

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    def samples(self, timeout=10.0):
        """
        Wait for the probe to end and return its samples.

        :param timeout: seconds to wait past its end
        :returns: ``(start ns, duration ns)`` pairs; empty if it failed
        """
        try:
            self._process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self._process.kill()
            return []
        if self._process.returncode or not self._output.exists():
            return []
        return [tuple(int(field) for field in line.split())
                for line in self._output.read_text().splitlines()]

    def close(self):
        """End the probe if it still runs and remove its file."""
        if self._process.poll() is None:
            self._process.kill()
            self._process.wait()
        self._folder.cleanup()


def main(args=None):
    """
    Time the fixed work and write ``start_ns duration_ns`` lines.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--seconds', type=float, required=True)
    parser.add_argument('--output', type=Path, required=True)
    options = parser.parse_args(args)
    if options.seconds <= 0.0:
        parser.error('--seconds must be positive')
    samples = sample(options.seconds)
    options.output.write_text(''.join(f'{start} {duration}\n' for start, duration in samples))
    return 0


if __name__ == '__main__':
    sys.exit(main())
