"""The arm's random paths: drawn from the seed, through and near the wrist singularity."""

import math

import numpy as np
from wrist_singularity.core.arm import Arm
from wrist_singularity.core.robots import robot_description
from wrist_singularity.tools.arm_random_paths import (main, MISS, random_paths, REFERENCES,
                                                      run_set, table)


def test_the_paths_are_the_seeds_and_pass_within_the_miss_of_the_singular_set():
    arm = Arm(robot_description('ur5e'))
    first = random_paths(arm, REFERENCES['ur5e'], 5, 4)
    again = random_paths(arm, REFERENCES['ur5e'], 5, 4)
    assert [path.case for path in first] == [path.case for path in again]
    assert all(np.array_equal(a.start, b.start) for a, b in zip(first, again))
    assert [path.case.split()[0] for path in first] == ['line', 'rotation'] * 2
    for path in first:
        miss = float(path.case.split('(')[1].split()[0])
        assert 0.0 <= math.radians(miss) <= MISS + 1e-9


def test_the_recommended_policy_is_on_time_where_scaled_is_late(tmp_path):
    scaled, tolerance = run_set('kr6', [1], count=2, servo=False)
    assert scaled.rule == 'scaled' and tolerance.rule.startswith('tolerance')
    assert tolerance.on_time == tolerance.paths == 2
    assert scaled.on_time < tolerance.on_time
    assert tolerance.tool <= 3.0 + 1e-3 and tolerance.tip < 1.0
    assert '| 6 joints, spherical wrist (KUKA KR) | scaled |' in table([scaled, tolerance])
    assert main(['--robots', 'ur5e_torch', '--seed', '2', '--count', '1', '--no-servo',
                 '--output', str(tmp_path)]) == 0
    assert 'pinv, free_axes rz | 1 of 1' in (tmp_path / 'arm_random_paths.md').read_text()
