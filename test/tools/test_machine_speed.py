"""The machine-speed probe: its ratios follow from the samples, and it runs as a process."""

import math

from wrist_singularity.tools import machine_speed


def test_a_window_twice_as_slow_as_the_run_reads_two():
    # three windows of two samples each: 10, 10 | 20, 20 | 10, 10 (ns); run median 10
    samples = [(0, 10), (1, 10), (10, 20), (11, 20), (20, 10), (21, 10)]
    assert machine_speed.slowdowns(samples, [(0, 10), (10, 20), (20, 30)]) == [1.0, 2.0, 1.0]


def test_a_window_without_samples_has_no_ratio():
    assert machine_speed.slowdowns([(5, 10)], [(0, 10), (10, 20)]) == [1.0, None]
    assert machine_speed.slowdowns([], [(0, 10)]) == [None]


def test_the_fixed_work_is_the_same_every_time():
    assert machine_speed.fixed_work(4) == 0.5 * (0 + 1 + 2 + 3)
    assert machine_speed.fixed_work() == machine_speed.fixed_work()


def test_the_probe_samples_every_period_in_a_process_of_its_own():
    with machine_speed.SpeedProbe(0.5) as probe:
        samples = probe.samples()
    # one sample per period at most, and most of them
    assert 10 <= len(samples) <= math.ceil(0.5 / machine_speed.PERIOD)
    starts = [start for start, _ in samples]
    assert starts == sorted(starts)
    assert all(duration > 0 for _, duration in samples)


def test_the_work_time_is_the_median_sample_in_microseconds(monkeypatch):
    asked = []

    def three_samples(seconds):
        asked.append(seconds)
        return [(0, 1_000), (10, 3_000), (20, 2_000)]

    monkeypatch.setattr(machine_speed, 'sample', three_samples)
    assert machine_speed.work_time_us(0.5) == 2.0
    assert asked == [0.5]


def test_the_work_time_of_this_machine_is_measured_in_microseconds():
    # 2000 additions take a hundred microseconds or so: far from 1 us and from 0.1 s
    assert 1.0 < machine_speed.work_time_us(0.2) < 100_000.0
