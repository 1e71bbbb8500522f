"""
Vectors and the tip sphere: lengths, directions, arcs and great circles.

Plain float code for short vectors, which is many times faster than numpy's
general functions on 3-vectors (``numpy.cross`` spends most of its time on
axis handling).  Directions are vectors of any non-zero length; angles are in
rad.  A great-circle arc runs from one direction to another the short way.
"""

import math
from typing import Sequence

import numpy as np

Vector = Sequence[float]
"""A short vector: a tuple, list or numpy array of floats."""


def norm(v: Vector) -> float:
    """
    Return the Euclidean length of a short vector.

    :param v: vector
    :returns: its length
    """
    return math.sqrt(sum(float(x) * float(x) for x in v))


def normalize(v: Vector) -> np.ndarray:
    """
    Return ``v`` scaled to unit length.

    :param v: vector of non-zero, finite length
    :returns: unit vector
    :raises ValueError: for a zero or non-finite vector
    """
    v = np.asarray(v, dtype=float)
    length = norm(v)
    if not math.isfinite(length) or length == 0.0:
        raise ValueError(f'{v.tolist()} has no direction (its length is {length})')
    return v / length


def cross(a: Vector, b: Vector) -> np.ndarray:
    """
    Return the cross product of two 3-vectors.

    :param a: 3-vector
    :param b: 3-vector
    :returns: ``a x b``
    """
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def skew(v: Vector) -> np.ndarray:
    """
    Return the cross-product matrix ``[v]x`` with ``[v]x u = v x u``.

    :param v: 3-vector
    :returns: 3x3 skew-symmetric matrix
    """
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def arc_angle(a: Vector, b: Vector) -> float:
    """
    Return the angle between two directions.

    :param a: direction
    :param b: direction
    :returns: angle in ``[0, pi]``
    """
    a, b = normalize(a), normalize(b)
    return math.atan2(norm(cross(a, b)), float(a @ b))


def distance_to_arc(point: Vector, start: Vector, end: Vector) -> float:
    """
    Return the angular distance of a direction from a great-circle arc.

    :param point: direction to measure
    :param start: the arc's first direction
    :param end: the arc's last direction
    :returns: angle from ``point`` to the nearest point of the arc
    """
    point, start, end = normalize(point), normalize(start), normalize(end)
    normal = cross(start, end)
    if norm(normal) < 1e-12:
        return min(arc_angle(point, start), arc_angle(point, end))
    normal = normal / norm(normal)
    in_plane = point - (point @ normal) * normal
    if norm(in_plane) > 1e-12:
        span = arc_angle(start, end)
        if arc_angle(start, in_plane) <= span and arc_angle(in_plane, end) <= span:
            return abs(math.asin(max(-1.0, min(1.0, float(point @ normal)))))
    return min(arc_angle(point, start), arc_angle(point, end))


def distance_to_arcs(point: Vector, directions: Sequence[Vector]) -> float:
    """
    Return the angular distance of a direction from a chain of arcs.

    :param point: direction to measure
    :param directions: the chain's directions, first to last; one direction
        is a chain of no length
    :returns: angle from ``point`` to the nearest point of the chain
    """
    if len(directions) == 1:
        return arc_angle(point, directions[0])
    return min(distance_to_arc(point, a, b) for a, b in zip(directions[:-1], directions[1:]))


def chain_angle(directions: Sequence[Vector]) -> float:
    """
    Return the total angle of a chain of arcs.

    :param directions: the chain's directions, first to last
    :returns: the sum of the arcs' angles
    """
    return sum(arc_angle(a, b) for a, b in zip(directions[:-1], directions[1:]))


def great_circle_points(directions: Sequence[Vector], radius: float = 1.0,
                        samples: int = 60) -> np.ndarray:
    """
    Return points along a chain of arcs on a sphere.

    :param directions: the chain's directions, first to last
    :param radius: the sphere's radius
    :param samples: points per arc, ends included
    :returns: array of shape ``(arcs * samples, 3)``
    """
    points = []
    for a, b in zip(directions[:-1], directions[1:]):
        a, b = normalize(a), normalize(b)
        angle = arc_angle(a, b)
        for s in np.linspace(0.0, 1.0, samples):
            if angle < 1e-12:
                points.append(a)
            else:
                points.append((math.sin((1 - s) * angle) * a + math.sin(s * angle) * b)
                              / math.sin(angle))
    return radius * np.array(points)
