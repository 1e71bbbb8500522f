"""
The recommended 4-axis policy against the generic answer, on the shipped seeded set.

``nullspace`` against ``pinv`` (the minimum-norm pseudo-inverse of the
4-joint Jacobian): on time at least as often, a median peak joint rate no
higher, and a larger worst distance from the 4-axis wrist's own singularity
(the smallest singular value of the 4-joint Jacobian), at 30 and 45 deg/s,
on both sides of the singularity; no worse on the paper's path and a parked
start.
"""

import math
import statistics

import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.geometry import arc_angle, distance_to_arc
from wrist_singularity.tools.random_paths import (COUNT, random_paths, RandomPath, run_path,
                                                  SEED)

PATHS = random_paths()


def test_the_set_is_seeded_and_covers_every_kind_on_both_sides():
    assert random_paths(SEED, COUNT) == PATHS and len(PATHS) == COUNT
    assert random_paths(SEED + 1, 3) != PATHS[:3]
    for kind in ('through', 'near', 'turning'):
        for side in (1, -1):
            assert sum(p.kind == kind and p.side == side for p in PATHS) >= 12
    for path in PATHS:
        singular = np.array([0.0, 0.0, -6.0 * path.side])
        start = np.array(path.waypoints[0])
        if path.kind == 'turning':
            np.testing.assert_allclose(path.waypoints[1], singular, atol=1e-12)
        else:
            miss = math.degrees(distance_to_arc(singular, start, np.array(path.waypoints[1])))
            assert miss < 1e-9 if path.kind == 'through' else 1.0 - 1e-9 < miss < 10.0 + 1e-9
        # the wrist starts with the tip on the first waypoint
        tip = 6.0 * np.array([math.cos(path.start[0]) * math.cos(path.start[1]),
                              math.sin(path.start[0]) * math.cos(path.start[1]),
                              -math.sin(path.start[1])])
        assert arc_angle(tip, start) < 1e-9


def runs_of(paths):
    """
    Return every run of pinv and nullspace on paths, by policy and hand rate.

    :param paths: the set
    :returns: dict of lists of results
    """
    return {(policy, rate): [run_path(policy, path, math.radians(rate)) for path in paths]
            for policy in ('pinv', 'nullspace') for rate in (30.0, 45.0)}


@pytest.fixture(scope='module')
def results():
    """Return every run of pinv and nullspace on the set, by policy and hand rate."""
    return runs_of(PATHS)


@pytest.mark.parametrize('rate', [30.0, 45.0])
def test_nullspace_beats_pinv_on_time_peak_and_distance_from_the_singularity(results, rate):
    ours, theirs = results['nullspace', rate], results['pinv', rate]
    # measured: 79 and 77 of 80 at 30 deg/s, 78 and 67 at 45
    assert sum(r.on_time for r in ours) >= sum(r.on_time for r in theirs)
    assert (statistics.median(r.peak_rate_deg for r in ours)
            <= statistics.median(r.peak_rate_deg for r in theirs))
    assert max(r.peak_rate_deg for r in ours) <= math.degrees(paper.MAX_JOINT_RATE) + 1e-6
    # measured: 0.184 against 0.044 at 30 deg/s, 0.16 against 0.045 at 45
    assert (min(r.min_singular_value for r in ours)
            > 2.0 * min(r.min_singular_value for r in theirs))


@pytest.mark.parametrize('rate', [30.0, 45.0])
@pytest.mark.parametrize('side', [1, -1])
def test_the_claims_hold_on_each_side_of_the_singularity(results, rate, side):
    chosen = [k for k, path in enumerate(PATHS) if path.side == side]
    ours = [results['nullspace', rate][k] for k in chosen]
    theirs = [results['pinv', rate][k] for k in chosen]
    assert sum(r.on_time for r in ours) >= sum(r.on_time for r in theirs)
    assert (min(r.min_singular_value for r in ours)
            >= min(r.min_singular_value for r in theirs))


PAPER_CASES = {
    'paper path': RandomPath('turning', 1, list(paper.WAYPOINTS), paper.START),
    'mirrored path': RandomPath('turning', -1, list(paper.MIRRORED_WAYPOINTS), paper.START),
    'parked start': RandomPath('through', 1, [(0.0, 0.0, -6.0), (6.0, 0.0, 0.0)],
                               (math.pi / 2, math.pi / 2, 0.0, 0.0)),
}


@pytest.mark.parametrize('case', PAPER_CASES)
@pytest.mark.parametrize('rate', [30.0, 45.0])
def test_on_the_papers_path_and_a_parked_start_it_is_no_worse(case, rate):
    ours = run_path('nullspace', PAPER_CASES[case], math.radians(rate))
    theirs = run_path('pinv', PAPER_CASES[case], math.radians(rate))
    assert ours.on_time and theirs.on_time
    assert ours.peak_rate_deg <= theirs.peak_rate_deg + 1e-9
    assert ours.min_singular_value >= theirs.min_singular_value - 1e-9


FRESH_SEED = 6
"""A seed no policy was tuned on, and not in the docs' table of fresh seeds (1 to 5)."""


@pytest.fixture(scope='module')
def fresh_results():
    """Return the runs of pinv and nullspace on a fresh seed's set, by policy and hand rate."""
    return runs_of(random_paths(FRESH_SEED, COUNT))


@pytest.mark.parametrize('rate', [30.0, 45.0])
def test_the_recommendation_holds_on_a_seed_nobody_tuned_for(fresh_results, rate):
    ours, theirs = fresh_results['nullspace', rate], fresh_results['pinv', rate]
    # seeds 1-5 measured: 400 against 384 of 400 on time at 30 deg/s, 385 against 332 at 45
    # seed 6: 80 against 72 at 30 deg/s, 77 against 65 at 45, though its worst delay is the
    # longer one there (0.42 s against 0.33 s), so the worst delay is not claimed
    assert sum(r.on_time for r in ours) >= sum(r.on_time for r in theirs)
    assert all(r.delay is not None for r in ours)
    assert (min(r.min_singular_value for r in ours)
            >= min(r.min_singular_value for r in theirs))
