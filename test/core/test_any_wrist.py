"""
The claims made on the paper's wrist, on a roll-pitch-roll (z-y-z) wrist with its tool on z.

Its singular points are the tip straight up and straight down (pitch 0 and
180 deg), where the first and last axes line up.  Three paths from
``(6, 0, 0)`` on each side: one that turns there by 90 deg, as the paper's
corner does; one that passes 2 deg from it; one straight across it, which
needs the pitch joint alone.  The 3-axis policies run on ``zyz``; the
4-axis ones on ``zyzy``, a fourth joint about the hand's y axis.
"""

import math

import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import nominal_duration, summarize
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.policies import POLICIES, PolicySettings
from wrist_singularity.core.simulation import simulate
from wrist_singularity.core.wrist import Wrist
from wrist_singularity.core.wrist_model import WristModel

WRIST = Wrist('zyzy', 'z')
START = (0.0, math.pi / 2, 0.0, 0.0)
PASS = math.radians(2.0)


def paths(side):
    """Return the three paths about the singular point ``(0, 0, 6 side)``."""
    end = math.radians(135.0)
    near = (6 * math.cos(end), 6 * math.sin(end) * math.sin(PASS),
            side * 6 * math.sin(end) * math.cos(PASS))
    return {'turning': [(6.0, 0.0, 0.0), (0.0, 0.0, 6.0 * side), (0.0, 6.0, 0.0)],
            'passing': [(6.0, 0.0, 0.0), near],
            'crossing': [(6.0, 0.0, 0.0), (6 * math.cos(end), 0.0, side * 6 * math.sin(end))]}


CASES = [(kind, side) for side in (1, -1) for kind in ('turning', 'passing', 'crossing')]


def run(policy, kind, side):
    """Return the run's arrival time past nominal, its summary and trajectory."""
    waypoints = paths(side)[kind]
    wrist = WRIST if POLICIES[policy].needs_redundant_joint else WRIST.three_axis
    trajectory = simulate(policy, PolicySettings(chain=wrist), WristModel(START, wrist=wrist),
                          PathFollower(waypoints, paper.HAND_RATE), duration=60.0)
    summary = summarize(trajectory, waypoints, paper.HAND_RATE, 6.0, paper.MAX_JOINT_RATE,
                        wrist=wrist)
    nominal = nominal_duration(waypoints, paper.HAND_RATE)
    late = (None if trajectory.arrival_time is None
            else trajectory.arrival_time - paper.PERIOD - nominal)
    return late, summary, trajectory


def test_the_start_is_on_the_path_and_the_singular_points_are_the_poles():
    np.testing.assert_allclose(WRIST.tip(START, 6.0), (6.0, 0.0, 0.0), atol=1e-12)
    for pitch, pole in ((0.0, 6.0), (math.pi, -6.0)):
        joints = (0.3, pitch, -0.2, 0.0)
        assert abs(WRIST.margin(joints)) < 1e-15
        np.testing.assert_allclose(WRIST.three_axis.tip(joints, 6.0), (0.0, 0.0, pole),
                                   atol=1e-12)


@pytest.mark.parametrize('kind, side', CASES)
def test_scaled_keeps_the_path_within_the_limits_and_reports_the_delay(kind, side):
    late, summary, _ = run('scaled', kind, side)
    assert summary.max_path_error < 0.01 and not summary.limit_exceeded
    if kind == 'crossing':
        assert late < 0.05  # straight across, the pitch joint alone carries the tip
    else:
        assert late > 1.0 and summary.delay > 1.0  # 1.5 s turning, 2.0 s passing measured


@pytest.mark.parametrize('policy', ['gradient', 'pinv', 'nullspace'])
@pytest.mark.parametrize('kind, side', CASES)
def test_the_four_axis_policies_arrive_on_time_within_the_limits(policy, kind, side):
    late, summary, _ = run(policy, kind, side)
    assert late <= paper.PERIOD + 1e-9
    assert not summary.limit_exceeded and summary.max_path_error < 0.01


@pytest.mark.parametrize('kind, side', CASES)
def test_gradient_and_nullspace_keep_further_from_the_singularity_than_pinv(kind, side):
    margins = {policy: run(policy, kind, side)[1].min_cos_theta
               for policy in ('gradient', 'nullspace', 'pinv')}
    # measured: 0.999, 0.992 and 0.707 turning; 0.999, 0.992 and 0.40 passing
    assert margins['gradient'] > margins['pinv'] + 0.2
    assert margins['nullspace'] > margins['pinv'] + 0.2


@pytest.mark.parametrize('kind, side', [c for c in CASES if c[0] != 'crossing'])
def test_dls_arrives_late_and_pays_in_path(kind, side):
    late, summary, _ = run('dls', kind, side)
    scaled = run('scaled', kind, side)[1]
    assert late is not None and late < 10.0
    assert summary.max_path_error > 10 * scaled.max_path_error
    assert not summary.limit_exceeded


def test_redundant_is_refused_on_this_wrist_with_the_reason():
    assert "paper's sign law" in POLICIES['redundant'].unsupported(WRIST)
    assert POLICIES['gradient'].unsupported(WRIST) is None
    assert 'three' in POLICIES['pinv'].unsupported(WRIST.three_axis)
