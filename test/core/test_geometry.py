"""Vectors and arcs on the tip sphere, against values the geometry fixes."""

import math

import numpy as np
import pytest

from wrist_singularity.core import paper
from wrist_singularity.core.geometry import (arc_angle, ArcChain, chain_angle, cross,
                                             distance_to_arc,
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
    # the length is not a sum of squares, which would underflow to zero here
    assert normalize((1e-200, 0.0, 0.0)).tolist() == [1.0, 0.0, 0.0]
    assert norm((1e200, 1e200, 0.0)) == pytest.approx(math.sqrt(2.0) * 1e200)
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


def sampled_distance(point, start, end, samples=20001):
    """Return the distance from the nearest of many points along the arc: start turned on."""
    start, end = np.asarray(normalize(start)), np.asarray(normalize(end))
    normal = np.cross(start, end)
    normal /= np.linalg.norm(normal)
    turned = np.linspace(0.0, arc_angle(start, end), samples)[:, np.newaxis]
    along = np.cos(turned) * start + np.sin(turned) * np.cross(normal, start)
    return float(np.min(np.arccos(np.clip(along @ normalize(point), -1.0, 1.0))))


def test_distance_to_an_arc_longer_than_120_degrees_is_not_to_its_great_circle():
    # 150 deg from (1, 0, 0) to (cos 150, sin 150, 0); the point at -60 deg lies before the
    # start, on the circle but not on the arc: 60 deg from it (it was measured as 0)
    end = (math.cos(math.radians(150.0)), math.sin(math.radians(150.0)), 0.0)
    before = (math.cos(math.radians(-60.0)), math.sin(math.radians(-60.0)), 0.0)
    assert distance_to_arc(before, (1.0, 0.0, 0.0), end) == pytest.approx(math.pi / 3)
    # any arc, any point: the nearest of 20001 points along the arc, to their spacing
    for _ in range(300):
        start, stop, point = RNG.normal(size=(3, 3))
        spacing = arc_angle(start, stop) / 20000
        assert distance_to_arc(point, start, stop) == pytest.approx(
            sampled_distance(point, start, stop), abs=spacing)


def test_a_chain_of_arcs_measures_like_its_arcs_and_refuses_nothing_to_measure():
    chain = ArcChain(paper.WAYPOINTS)
    for point in RNG.normal(size=(50, 3)):
        assert chain.distance(point) == min(distance_to_arc(point, *arc) for arc in
                                            zip(paper.WAYPOINTS[:-1], paper.WAYPOINTS[1:]))
    # an arc too short to have a plane is measured at its ends
    assert ArcChain([(0.0, 1.0, 0.0), (0.0, 1.0, 1e-14)]).distance((1.0, 1.0, 0.0)) == \
        pytest.approx(math.pi / 4)
    with pytest.raises(ValueError, match='at least one direction'):
        ArcChain([])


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
