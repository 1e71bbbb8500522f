"""
Vectors and the tip sphere: lengths, directions, arcs and great circles.

Plain float code for short vectors, which is many times faster than numpy's
general functions on 3-vectors (``numpy.cross`` spends most of its time on
axis handling).  Directions are vectors of any non-zero length; angles are in
rad.  A great-circle arc runs from one direction to another the short way;
one whose ends have no plane (``|start x end| < 1e-12``: equal or opposite)
is measured at its ends.
"""

import math
from typing import Sequence, Tuple

import numpy as np

Vector = Sequence[float]
"""A short vector: a tuple, list or numpy array of floats."""

_INFINITY = math.inf


def all_finite(values: Vector) -> bool:
    """
    Say whether every value is finite: neither NaN nor infinite.

    ``all(map(math.isfinite, values))`` gives the same answer.  The nodes ask it
    of every message, after an idle wait, where builtins run over an iterator
    cost most: called after a 1 ms sleep, that took 8-16 µs here for four
    values, and this loop 4-5.

    :param values: numbers (floats, ints or numpy scalars)
    :returns: True when all are finite, and for no values
    """
    if isinstance(values, np.ndarray):
        values = values.tolist()  # Python floats compare several times faster than numpy's
    for value in values:
        # a NaN compares false with everything; comparing warns of nothing, as numpy's
        # arithmetic on an infinity does
        if not -_INFINITY < value < _INFINITY:
            return False
    return True


def norm(v: Vector) -> float:
    """
    Return the Euclidean length of a short vector.

    :param v: vector
    :returns: its length
    """
    return math.hypot(*v)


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
    :raises ValueError: for a zero or non-finite vector
    """
    return _angle3(unit(a), unit(b))


def unit(v: Vector) -> Tuple[float, float, float]:
    """
    Return ``v`` scaled to unit length, as a tuple of floats.

    :param v: 3-vector of non-zero, finite length
    :returns: unit vector
    :raises ValueError: for a zero or non-finite vector
    """
    x, y, z = float(v[0]), float(v[1]), float(v[2])
    length = math.hypot(x, y, z)
    if not math.isfinite(length) or length == 0.0:
        raise ValueError(f'{[x, y, z]} has no direction (its length is {length})')
    return x / length, y / length, z / length


def cross3(a: Vector, b: Vector) -> Tuple[float, float, float]:
    """
    Return the cross product of two 3-vectors of floats, as a tuple.

    :param a: 3-vector
    :param b: 3-vector
    :returns: ``a x b``
    """
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def dot3(a: Vector, b: Vector) -> float:
    """
    Return the dot product of two 3-vectors.

    :param a: 3-vector
    :param b: 3-vector
    :returns: ``a . b``
    """
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _angle3(a, b):
    c = cross3(a, b)
    return math.atan2(math.sqrt(dot3(c, c)), dot3(a, b))


class ArcChain:
    """
    A chain of great-circle arcs, set up once so that a distance from it costs little.

    Each arc keeps its unit normal ``n`` and the two directions ``n x start``
    and ``end x n``, which point into the arc from its ends: a direction whose
    dot product with both is not negative lies over the arc, at the angle
    ``asin |p . n|`` from it; any other is nearest to an end.  An arc between
    two directions too close (or opposite) to have a normal is measured at its
    ends.  The command node measures its path error with this on every tip
    pose, so it is plain floats.

    :param directions: the chain's directions, first to last; one direction
        is a chain of no length
    :raises ValueError: for no direction, or one with no length
    """

    def __init__(self, directions: Sequence[Vector]):
        self.directions = [unit(d) for d in directions]
        if not self.directions:
            raise ValueError('a chain of arcs needs at least one direction')
        self._arcs = []
        for start, end in zip(self.directions[:-1], self.directions[1:]):
            normal = cross3(start, end)
            length = math.sqrt(dot3(normal, normal))
            if length < 1e-12:
                self._arcs.append((start, end, None, None, None))
                continue
            normal = (normal[0] / length, normal[1] / length, normal[2] / length)
            self._arcs.append((start, end, normal, cross3(normal, start),
                               cross3(end, normal)))

    def distance(self, point: Vector) -> float:
        """
        Return the angle from a direction to the nearest point of the chain.

        :param point: direction to measure
        :returns: angle in ``[0, pi]``
        """
        p = unit(point)
        if not self._arcs:
            return _angle3(p, self.directions[0])
        nearest = math.pi
        for start, end, normal, into_start, into_end in self._arcs:
            if normal is not None:
                off_plane = dot3(p, normal)
                if (abs(off_plane) < 1.0 - 1e-12 and dot3(p, into_start) >= 0.0
                        and dot3(p, into_end) >= 0.0):
                    nearest = min(nearest, math.asin(min(1.0, abs(off_plane))))
                    continue
            nearest = min(nearest, _angle3(p, start), _angle3(p, end))
        return nearest


def distance_to_arc(point: Vector, start: Vector, end: Vector) -> float:
    """
    Return the angular distance of a direction from a great-circle arc.

    :param point: direction to measure
    :param start: the arc's first direction
    :param end: the arc's last direction
    :returns: angle from ``point`` to the nearest point of the arc
    """
    return ArcChain((start, end)).distance(point)


def distance_to_arcs(point: Vector, directions: Sequence[Vector]) -> float:
    """
    Return the angular distance of a direction from a chain of arcs.

    :param point: direction to measure
    :param directions: the chain's directions, first to last; one direction
        is a chain of no length
    :returns: angle from ``point`` to the nearest point of the chain
    """
    return ArcChain(directions).distance(point)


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
