"""
A wrist parked exactly on its singularity, the path leaving in the lost direction.

theta = 90 deg, phi = 0, psi = 90 deg: the tip at the singular point
``(0, 0, -6)``, the path to ``(6, 0, 0)``, a quarter circle about the lost
direction ``(0, -1, 0)``: 3.0 s at 30 deg/s.  The fourth joint turns the
hand about the lost direction by itself, so the 4-axis policies can leave
on time; the 3-axis ones cannot.
"""

import math

import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import nominal_duration, summarize
from wrist_singularity.core.kinematics import lost_direction
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.policies import PolicySettings
from wrist_singularity.core.simulation import simulate
from wrist_singularity.core.wrist_model import WristModel

PARKED = (math.pi / 2, math.pi / 2, 0.0, 0.0)
LEG = [(0.0, 0.0, -6.0), (6.0, 0.0, 0.0)]


def parked_run(policy):
    """Return the trajectory and summary of a policy leaving the parked pose."""
    trajectory = simulate(policy, PolicySettings(), WristModel(PARKED),
                          PathFollower(LEG, paper.HAND_RATE), duration=20.0)
    return trajectory, summarize(trajectory, LEG, paper.HAND_RATE, 6.0, paper.MAX_JOINT_RATE)


def test_the_leg_leaves_in_the_lost_direction():
    axis = np.cross(LEG[0], LEG[1])
    np.testing.assert_allclose(axis / np.linalg.norm(axis), lost_direction(PARKED), atol=1e-12)
    assert nominal_duration(LEG, paper.HAND_RATE) == pytest.approx(3.0)


@pytest.mark.parametrize('policy', ['redundant', 'gradient', 'pinv', 'nullspace'])
def test_the_four_axis_policies_leave_on_time(policy):
    trajectory, summary = parked_run(policy)
    # before: 4.53 s, 1.5 s late, as the 3-axis scaled policy
    assert trajectory.arrival_time <= 3.0 + paper.PERIOD + 1e-9
    assert not summary.limit_exceeded
    assert summary.max_path_error < 0.01


def test_scaled_pays_in_time():
    trajectory, summary = parked_run('scaled')
    assert 1.3 < trajectory.arrival_time - 3.0 < 1.8
    assert summary.max_path_error < 0.01 and not summary.limit_exceeded


def test_dls_leaves_with_a_bounded_delay_and_pays_in_path():
    trajectory, summary = parked_run('dls')
    # before: it never moved (peak joint rate 0, never arrived)
    assert trajectory.arrival_time is not None
    assert trajectory.arrival_time - 3.0 < 2.0
    assert np.max(np.abs(trajectory.joint_rate_cmd)) > 0.5
    assert summary.max_path_error > 0.05 and not summary.limit_exceeded
