"""Vectors and arcs on the tip sphere, against values the geometry fixes."""

import math

import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.geometry import (arc_angle, chain_angle, cross, distance_to_arc,
                                             distance_to_arcs, great_circle_points, norm,
                                             normalize, skew)

RNG = np.random.default_rng(11)


def test_cross_and_skew_agree_with_numpy():
    for _ in range(20):
        a, b = RNG.normal(size=3), RNG.normal(size=3)
        np.testing.assert_allclose(cross(a, b), np.cross(a, b), atol=1e-12)
        np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), atol=1e-12)
        assert norm(a) == pytest.approx(np.linalg.norm(a))


def test_normalize_gives_unit_length_and_refuses_zero_and_nan():
    np.testing.assert_allclose(normalize((3.0, 0.0, 4.0)), (0.6, 0.0, 0.8))
    for bad in ((0.0, 0.0, 0.0), (math.nan, 0.0, 1.0), (math.inf, 0.0, 0.0)):
        with pytest.raises(ValueError, match='has no direction'):
            normalize(bad)


def test_arc_angle_of_the_paper_path():
    start, corner, end = paper.WAYPOINTS
    assert arc_angle(start, corner) == pytest.approx(math.pi / 2)
    assert arc_angle(start, start) == 0.0
    assert arc_angle(start, (0.0, -1.0, 0.0)) == pytest.approx(math.pi)
    assert chain_angle(paper.WAYPOINTS) == pytest.approx(math.pi)


def test_distance_to_arc():
    assert distance_to_arc((0, 1, -0.1), (0, 1, 0), (0, 0, -1)) == pytest.approx(0, abs=1e-12)
    assert distance_to_arc((0, 1, 0.1), (0, 1, 0), (0, 0, -1)) == pytest.approx(math.atan(0.1))
    assert distance_to_arc((1, 1, 0), (0, 1, 0), (0, 0, -1)) == pytest.approx(math.pi / 4)
    assert distance_to_arc((0, 0, 1), (0, 1, 0), (0, 0, -1)) == pytest.approx(math.pi / 2)


def test_distance_to_a_chain_is_to_its_nearest_arc():
    # (1, 0, -1) lies on the second arc of the paper path, 45 deg from the first
    assert distance_to_arcs((1.0, 0.0, -1.0), paper.WAYPOINTS) == pytest.approx(0.0, abs=1e-12)
    assert distance_to_arcs((0.0, 6.0, 0.0), [(0.0, 0.0, 6.0)]) == pytest.approx(math.pi / 2)


def test_great_circle_points_lie_on_the_sphere_and_the_arcs():
    points = great_circle_points(paper.WAYPOINTS, paper.PROBE_LENGTH, samples=31)
    assert points.shape == (62, 3)
    np.testing.assert_allclose(np.linalg.norm(points, axis=1), paper.PROBE_LENGTH)
    assert max(distance_to_arcs(p, paper.WAYPOINTS) for p in points) < 1e-12
    np.testing.assert_allclose(points[0], paper.WAYPOINTS[0])
    np.testing.assert_allclose(points[-1], paper.WAYPOINTS[-1], atol=1e-12)
