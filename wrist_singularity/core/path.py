"""
The test path: hand rates that carry the probe tip along great circles.

Conventions: waypoints and tip positions are in the forearm frame {F}; only
their directions matter, because the tip stays on the sphere of radius
``probe_length`` about the wrist centre.  Between two waypoints the tip moves
on the great circle through them, so the hand turns about the circle's normal
``n = tip x waypoint``; that rotation, at the commanded angular speed, is
expressed in the hand frame {H} as ``(p, q, r)`` (rad/s).  For the paper's
path ``(0, 6, 0) -> (0, 0, -6) -> (6, 0, 0)`` from ``psi = 90 deg`` this gives
``q = 30 deg/s`` and then ``r = -30 deg/s``.

The follower works from the measured tip, so a hand that was slowed (time
scaling) arrives late instead of leaving the path.  The command it returns
is applied one control step after the tip it was computed from (the loop's
structure, see the nodes), so it predicts the tip one step ahead with its own
previous command, and shortens the last step so that the tip lands on the
waypoint instead of overshooting it.

The correction back to the arc takes off half the cross-track error per
step, at most at the commanded speed, so it stays bounded for any step
length.

With ``corner_blend`` the tip turns for the next waypoint as soon as it is
that angle from an intermediate one, on the great circle from where it is:
the corner is cut, on purpose, and the path error that costs is the price
of not stopping there.

Singular case of the path itself: a waypoint opposite the tip has no unique
great circle; a hand axis across the tip (the z axis on the paper's wrist) is then
used as the turning axis.
"""

from dataclasses import dataclass
import math
from typing import List, Sequence, Tuple

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.geometry import (arc_angle, cross3, distance_to_arc, dot3, norm, unit,
                                             Vector)

DEFAULT_TOLERANCE = 1e-3
"""Angle (rad) at which a waypoint counts as reached."""

RESUME_DISTANCE = 0.05
"""Angle (rad) from the path within which :meth:`PathFollower.resume` continues it."""

CROSS_TRACK_GAIN = 0.5
"""Share of the tip's distance from the arc's plane taken off per step."""


def waypoints_from_flat(values: Sequence[float]) -> List[Tuple[float, float, float]]:
    """
    Return waypoints from the flat list a ROS parameter can hold.

    :param values: ``x0, y0, z0, x1, ...``
    :returns: list of ``(x, y, z)`` tuples
    :raises ValueError: for an empty list or one not a multiple of 3 long
    """
    values = [float(v) for v in values]
    if not values or len(values) % 3:
        raise ValueError('waypoints need 3 numbers each')
    return [tuple(values[i:i + 3]) for i in range(0, len(values), 3)]


def rotate(vector: Vector, rotation_vector: Vector) -> Tuple[float, float, float]:
    """
    Rotate a vector by a rotation vector (axis times angle).

    :param vector: vector to rotate
    :param rotation_vector: axis scaled by angle (rad), in the same frame
    :returns: rotated vector, a tuple of floats
    """
    vx, vy, vz = float(vector[0]), float(vector[1]), float(vector[2])
    angle = norm(rotation_vector)
    if angle == 0.0:
        return vx, vy, vz
    # Rodrigues' formula: v cos + (k x v) sin + k (k . v)(1 - cos), k the unit axis
    kx, ky, kz = (float(c) / angle for c in rotation_vector)
    cos, sin = math.cos(angle), math.sin(angle)
    along = (kx * vx + ky * vy + kz * vz) * (1.0 - cos)
    return (vx * cos + (ky * vz - kz * vy) * sin + kx * along,
            vy * cos + (kz * vx - kx * vz) * sin + ky * along,
            vz * cos + (kx * vy - ky * vx) * sin + kz * along)


def _scaled(factor, v):
    return factor * v[0], factor * v[1], factor * v[2]


def _rows(matrix):
    # a numpy matrix read element by element gives numpy scalars, slower than floats
    return matrix.tolist() if isinstance(matrix, np.ndarray) else matrix


def _transposed_times(rows, v):
    return (rows[0][0] * v[0] + rows[1][0] * v[1] + rows[2][0] * v[2],
            rows[0][1] * v[0] + rows[1][1] * v[1] + rows[2][1] * v[2],
            rows[0][2] * v[0] + rows[1][2] * v[1] + rows[2][2] * v[2])


NO_ROTATION = (0.0, 0.0, 0.0)


@dataclass
class PathCommand:
    """
    What the follower commands for one step.

    :param hand_rates: ``(p, q, r)`` in {H} (rad/s), a tuple of floats
    :param target: index of the waypoint being approached
    :param done: the last waypoint has been reached
    """

    hand_rates: Tuple[float, float, float]
    target: int
    done: bool


class PathFollower:
    """
    Follow waypoints on the tip sphere at a constant hand angular speed.

    :param waypoints: sequence of tip positions in {F}
    :param hand_rate: angular speed of the hand along the path (rad/s)
    :param tolerance: angle (rad) at which a waypoint counts as reached
    :param hand_accel: the hand's angular acceleration for starting and
        stopping at each waypoint (rad/s^2); 0: none, full speed at once
    :param corner_blend: angle (rad) from an intermediate waypoint at which
        the tip turns for the next one, cutting the corner on the great
        circle from where it is; 0: through every waypoint
    """

    def __init__(self, waypoints: Sequence[Vector] = paper.WAYPOINTS,
                 hand_rate: float = paper.HAND_RATE, tolerance: float = DEFAULT_TOLERANCE,
                 hand_accel: float = 0.0, corner_blend: float = 0.0):
        self.directions = [unit(w) for w in waypoints]
        if not self.directions:
            raise ValueError('a path needs at least one waypoint')
        self.hand_rate = float(hand_rate)
        self.tolerance = float(tolerance)
        self.hand_accel = float(hand_accel)
        self.corner_blend = float(corner_blend)
        self.restart()

    def restart(self) -> None:
        """Run the path again from the first waypoint, from wherever the tip is."""
        self.target = 0
        self.done = False
        self._segment_start = None
        self._last_rotation_rate = NO_ROTATION

    def resume(self, tip: Vector) -> None:
        """
        Continue the path from the nearest point of it, if the tip is near it.

        A restarted command node uses this, so it carries on instead of going
        back to the first waypoint.  A tip farther than
        :data:`RESUME_DISTANCE` from every arc starts the path from the
        beginning, as :meth:`restart` does.

        :param tip: measured tip position in {F}
        """
        self.restart()
        if len(self.directions) < 2:
            return
        distances = [distance_to_arc(tip, a, b)
                     for a, b in zip(self.directions[:-1], self.directions[1:])]
        nearest = int(np.argmin(distances))
        if distances[nearest] <= RESUME_DISTANCE:
            self.target = nearest + 1
            self._segment_start = self.directions[nearest]

    def command(self, tip: Vector, rotation: Sequence[Vector], dt: float) -> PathCommand:
        """
        Return the hand rates for the next step.

        Plain floats throughout: the command node calls this on every tip
        pose, and numpy's calls on 3-vectors cost more than the arithmetic.

        :param tip: measured tip position in {F}
        :param rotation: measured hand orientation, 3x3 (rows, or a numpy
            array), hand to forearm
        :param dt: step period (s)
        :returns: a :class:`PathCommand`
        """
        rows = _rows(rotation)
        measured = unit(tip)
        if self._segment_start is None:
            self._segment_start = measured
        predicted = rotate(measured, _scaled(dt, self._last_rotation_rate))
        rotation_rate = NO_ROTATION
        while not self.done:
            goal = self.directions[self.target]
            last = self.target + 1 == len(self.directions)
            reach = self.tolerance if last else max(self.tolerance, self.corner_blend)
            remaining = arc_angle(predicted, goal)
            if remaining > reach:
                speed = min(self.hand_rate, remaining / dt)
                if self.hand_accel > 0.0:
                    last = norm(self._last_rotation_rate)
                    speed = min(speed, last + self.hand_accel * dt,
                                math.sqrt(2.0 * self.hand_accel * remaining))
                rotation_rate = self._rotation_towards(predicted, goal, speed, rows, dt)
                break
            self._segment_start = goal if reach == self.tolerance else predicted
            if not last:
                self.target += 1
            else:
                self.done = arc_angle(measured, goal) <= self.tolerance
                break
        self._last_rotation_rate = rotation_rate
        return PathCommand(_transposed_times(rows, rotation_rate), self.target, self.done)

    def _rotation_towards(self, tip, goal, speed, rows, dt):
        """
        Return the angular velocity in {F} that moves the tip along the arc.

        On the arc from the segment's start to ``goal`` this is a turn about
        the arc's normal; off it, the tip is also steered back to the arc's
        plane, taking off half the cross-track error per step.
        """
        normal = cross3(self._segment_start, goal)
        if norm(normal) < 1e-9:
            normal = cross3(tip, goal)
            if norm(normal) < 1e-9:
                # turn about a hand axis across the tip (the hand's z if it is), whatever
                # axis the tool lies along
                across = [abs(c) for c in _transposed_times(rows, tip)]
                column = 2 - min(range(3), key=across[::-1].__getitem__)
                return _scaled(speed, unit([row[column] for row in rows]))
        normal = unit(normal)
        along = cross3(normal, tip)
        if norm(along) < 1e-9:
            return _scaled(speed, unit(cross3(tip, goal)))
        if dot3(cross3(tip, goal), normal) < 0.0:
            # past the goal (an overshoot): back along the arc, not on round the circle
            along = _scaled(-1.0, along)
        off_plane = dot3(tip, normal)
        gain = -CROSS_TRACK_GAIN / dt * off_plane
        back = tuple(gain * (n - off_plane * t) for n, t in zip(normal, tip))
        back_speed = norm(back)
        if back_speed > speed:
            # bounded for any step length: a short step must not turn into a fast correction
            back = _scaled(speed / back_speed, back)
        forward = unit(along)
        velocity = tuple(speed * f + b for f, b in zip(forward, back))
        return cross3(tip, velocity)
