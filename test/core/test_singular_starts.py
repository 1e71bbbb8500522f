"""
Out of every exactly singular start: every wrist, every policy it runs, every kind of command.

One case per wrist geometry (12 three-axis, 24 four-axis), policy, singular
configuration (the 3-axis one; on a four-axis wrist also its own) and
offset (exactly on it, 1e-9 rad off), each under five constant commands at
30 deg/s (the lost direction, a direction the wrist still has, three seeded
random ones), judged by :func:`~wrist_singularity.tools.singular_starts.judge`:
the hand-rate error under 10 % by 0.5 s for a direction the wrist has and by
2 s for the others, no joint rate reversing step after step, no joint
turning while the hand stands though the wrist could make the command, the
hand moving at the end, no warning.
"""

from dataclasses import replace

import pytest

from wrist_singularity.tools import singular_starts
from wrist_singularity.tools.singular_starts import cases, judge, Run, runs

CASES = cases()


def case_id(case):
    axes, policy, start, offset = case
    return f"{axes}-{policy}-{start}-{'exact' if offset == 0.0 else 'off'}"


def test_the_matrix_covers_every_geometry_policy_and_start():
    geometries = {case[0] for case in CASES}
    assert len(geometries) == 36
    assert {case[2] for case in CASES if len(case[0]) == 4} == {'3-axis', '4-axis'}
    assert {case[3] for case in CASES} == {0.0, 1e-9}
    assert {case[1] for case in CASES if len(case[0]) == 3} == {'raw', 'scaled', 'dls'}
    # every policy that runs on a four-axis wrist is in it (redundant only on the paper's)
    assert {case[1] for case in CASES if case[0] == 'zyxz'} == {
        'raw', 'scaled', 'dls', 'redundant', 'gradient', 'pinv', 'nullspace'}


@pytest.mark.parametrize('case', CASES, ids=case_id)
def test_it_leaves_the_singular_start(case):
    results = runs(*case)
    assert [result.direction for result in results] == ['lost', 'kept', 'random', 'random',
                                                        'random']
    faults = {f'{result.direction} {index}': judge(result)
              for index, result in enumerate(results) if judge(result)}
    assert not faults


def test_the_judge_finds_a_frozen_a_spinning_and_a_chattering_run():
    clean = Run('zyz', 'scaled', '3-axis', 0.0, 'random', settled=0.4, reversals=0, spin=0.0,
                moving=0.9, peak=1.0, warned=False)
    assert judge(clean) == []
    assert judge(replace(clean, settled=None)) and judge(replace(clean, settled=2.1))
    assert judge(replace(clean, direction='kept', settled=0.6))
    assert judge(replace(clean, spin=0.3))
    assert judge(replace(clean, reversals=singular_starts.CHATTER))
    assert not judge(replace(clean, reversals=singular_starts.CHATTER - 1))
    assert judge(replace(clean, moving=0.05))
    assert judge(replace(clean, warned=True))


@pytest.mark.parametrize('axes, policy, seed', [('yzyz', 'gradient', 35), ('xyzx', 'gradient', 34),
                                                ('yzxy', 'gradient', 39)])
def test_other_seeds_leave_without_a_flip_through_the_pole(axes, policy, seed):
    # before: psi and phi reversed three steps in a row (-45, +47, -2 deg/s) as the wrist left
    # or crossed its 3-axis pole, where the line's point swings them through 1/margin
    faults = {f'{result.direction} {index}': judge(result)
              for index, result in enumerate(runs(axes, policy, '3-axis', 0.0, seed))
              if judge(result)}
    assert not faults
