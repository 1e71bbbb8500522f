"""
The gradient policy against eq. 7's redundant policy.

On the paper's path, on its mirror towards theta = -90 deg, and with a
roll rate p != 0 commanded open loop; in the ROS-free loop and, on the
paper's path, in the ROS loop in simulated time.
"""

import math

import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import summarize
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.policies import GradientPolicy, make_policy, PolicySettings
from wrist_singularity.core.simulation import simulate
from wrist_singularity.core.wrist_model import WristModel

LIMIT = math.radians(60)
MIRROR = paper.MIRRORED_WAYPOINTS


def run(policy, waypoints=paper.WAYPOINTS):
    """
    Return the ROS-free trajectory and summary of a policy on a path.

    :param policy: policy name
    :param waypoints: the path
    :returns: ``(trajectory, summary)``
    """
    trajectory = simulate(policy, follower=PathFollower(waypoints))
    return trajectory, summarize(trajectory, waypoints, math.radians(30), 6.0, LIMIT)


def sign_changes(values):
    """
    Count sign changes of the non-zero values.

    :param values: sequence of numbers
    :returns: count
    """
    signs = np.sign([v for v in values if abs(v) > 1e-12])
    return int(np.sum(signs[1:] != signs[:-1]))


def largest_alpha_accel(trajectory):
    """
    Return the largest change of alpha_dot per second while the hand moves.

    :param trajectory: a Trajectory that ends on arrival
    :returns: rad/s^2
    """
    moving = np.any(trajectory.hand_rate_cmd != 0.0, axis=1)
    alpha_rates = trajectory.joint_rate_cmd[moving, 3]
    return float(np.max(np.abs(np.diff(alpha_rates)))) / paper.PERIOD


def test_gradient_beats_eq7_on_the_paper_path():
    gradient, g = run('gradient')
    redundant, r = run('redundant')
    assert g.min_cos_theta > r.min_cos_theta + 0.1
    assert g.peak_joint_rate_deg < r.peak_joint_rate_deg - 1.0
    assert abs(g.delay) <= paper.PERIOD + 1e-9
    assert not g.limit_exceeded
    assert sign_changes(gradient.joint_rate_cmd[:, 3]) == 0
    assert largest_alpha_accel(gradient) <= GradientPolicy.MAX_ALPHA_ACCEL * (1 + 1e-9)
    assert np.min(gradient.scale) == 1.0


def test_gradient_passes_the_mirrored_path_where_eq7_fails():
    gradient, g = run('gradient', MIRROR)
    redundant, r = run('redundant', MIRROR)
    assert g.arrival_time is not None and abs(g.delay) <= paper.PERIOD + 1e-9
    assert g.min_cos_theta > 0.8
    assert g.peak_joint_rate_deg < r.peak_joint_rate_deg - 1.0
    assert sign_changes(gradient.joint_rate_cmd[:, 3]) == 0
    assert largest_alpha_accel(gradient) <= GradientPolicy.MAX_ALPHA_ACCEL * (1 + 1e-9)
    # eq. 7 chatters into the singularity; only the guard on time gets it through, at the limit
    assert r.min_cos_theta < 0.01
    assert r.peak_joint_rate_deg == pytest.approx(60.0)
    # eq. 7's sign, held until phi is 5 deg past 0 (redundant.SIGN_HYSTERESIS), changes 9 times
    # on the way in; read afresh each step it changed 71 times in 180 steps
    assert 0 < sign_changes(redundant.joint_rate_cmd[:, 3]) < 20


def test_gradient_with_a_roll_rate():
    results = {}
    for name in ('redundant', 'gradient'):
        policy, model = make_policy(name, PolicySettings()), WristModel()
        hand_rates = (math.radians(20), math.radians(30), 0.0)
        margins, peaks = [], []
        for _ in range(150):
            step = policy.step(model.joints, hand_rates, paper.PERIOD)
            model.step(step.joint_rates, paper.PERIOD)
            margins.append(math.cos(model.joints[1]))
            peaks.append(np.max(np.abs(step.joint_rates)))
        results[name] = (min(margins), max(peaks))
    assert results['gradient'][0] > results['redundant'][0]
    assert results['gradient'][1] <= LIMIT


def test_a_tiny_roll_at_the_start_flips_eq7_but_not_the_gradient():
    # eq. 7 takes the sign of sin(phi): phi = -1e-9 rad sends alpha the wrong way.
    # Any disturbance can give such a phi (suspected in a three-process run under
    # load that did not finish with redundant); the gradient policy does not care.
    tilted = WristModel(initial_joints=(math.pi / 2, 0.0, -1e-9, 0.0))
    redundant = summarize(simulate('redundant', model=tilted, duration=20.0),
                          paper.WAYPOINTS, math.radians(30), 6.0, LIMIT)
    tilted = WristModel(initial_joints=(math.pi / 2, 0.0, -1e-9, 0.0))
    gradient = summarize(simulate('gradient', model=tilted),
                         paper.WAYPOINTS, math.radians(30), 6.0, LIMIT)
    # eq. 7 turns alpha the wrong way into the singularity: only the guard on time gets it
    # through, at the rate limit
    assert redundant.min_cos_theta < 0.05 and redundant.peak_joint_rate_deg == pytest.approx(60)
    assert abs(gradient.delay) <= paper.PERIOD + 1e-9 and gradient.min_cos_theta > 0.8
