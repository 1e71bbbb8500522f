"""
Euler parameters (unit quaternions) for the hand orientation.

Conventions (``docs/conventions.md``); this module owns the quaternion
order and sense:

* Order: ``(eta, q1, q2, q3)``, scalar first, which is the quaternion
  ``(w, x, y, z)``.  geometry_msgs orders them ``x, y, z, w``; the only
  conversion between the two lives in :mod:`wrist_singularity.nodes.conversions`.
* Sense: the quaternion rotates hand coordinates into forearm coordinates,
  the same sense as the rotation matrices of
  :mod:`wrist_singularity.core.kinematics` (paper eq. 3).
* Rates: body rates ``w = (p, q, r)`` in the hand frame (rad/s), paper eq. 4.
* Composition (eq. 5): first ``a``, then ``b`` about the new (body) axes,
  which equals the matrix product ``R(a) R(b)``.
* No singular case: every unit quaternion is a valid orientation; ``e`` and
  ``-e`` are the same orientation.
"""

import math
from typing import Tuple

import numpy as np

from wrist_singularity.core.geometry import cross, norm, normalize, Vector


def identity() -> np.ndarray:
    """
    Return the Euler parameters of no rotation.

    :returns: ``(1, 0, 0, 0)``
    """
    return np.array([1.0, 0.0, 0.0, 0.0])


def to_matrix(e: Vector) -> np.ndarray:
    """
    Return the rotation matrix of the Euler parameters (paper eq. 3).

    ``R = (eta^2 - q.q) I + 2 q q^T + 2 eta [q]x``, hand to forearm.

    :param e: unit Euler parameters ``(eta, q1, q2, q3)``
    :returns: 3x3 rotation matrix
    """
    return np.array(to_rows(e))


def to_rows(e: Vector) -> Tuple[Tuple[float, float, float], ...]:
    """
    Return the rotation matrix of the Euler parameters as three rows of floats.

    The same matrix as :func:`to_matrix`, without numpy: the command node
    turns one pose a step into a matrix.

    :param e: unit Euler parameters ``(eta, q1, q2, q3)``
    :returns: the rows of the 3x3 rotation matrix
    """
    w, x, y, z = float(e[0]), float(e[1]), float(e[2]), float(e[3])
    diagonal = w * w - x * x - y * y - z * z
    return ((diagonal + 2.0 * x * x, 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
            (2.0 * (x * y + w * z), diagonal + 2.0 * y * y, 2.0 * (y * z - w * x)),
            (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), diagonal + 2.0 * z * z))


def rotate(e: Vector, v: Vector) -> np.ndarray:
    """
    Return a vector turned by the rotation of the Euler parameters: ``R(e) v``.

    ``v + 2 eta (q x v) + 2 q x (q x v)``, written out in floats: no matrix
    is built (the plant turns the tool axis this way every step).

    :param e: unit Euler parameters ``(eta, q1, q2, q3)``
    :param v: 3-vector
    :returns: the turned vector
    """
    w, x, y, z = float(e[0]), float(e[1]), float(e[2]), float(e[3])
    vx, vy, vz = float(v[0]), float(v[1]), float(v[2])
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return np.array([vx + w * tx + y * tz - z * ty,
                     vy + w * ty + z * tx - x * tz,
                     vz + w * tz + x * ty - y * tx])


def from_matrix(matrix: np.ndarray) -> np.ndarray:
    """
    Return the Euler parameters of a rotation matrix, with ``eta >= 0``.

    Uses the largest of the four squared components for accuracy
    (Shepperd's method), so no branch divides by a small number.

    :param matrix: 3x3 rotation matrix, hand to forearm
    :returns: unit Euler parameters
    """
    m = np.asarray(matrix, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    squares = np.array([1.0 + trace,
                        1.0 + 2.0 * m[0, 0] - trace,
                        1.0 + 2.0 * m[1, 1] - trace,
                        1.0 + 2.0 * m[2, 2] - trace])
    largest = int(np.argmax(squares))
    e = np.empty(4)
    e[largest] = 0.5 * math.sqrt(squares[largest])
    four_e = 4.0 * e[largest]
    if largest == 0:
        e[1] = (m[2, 1] - m[1, 2]) / four_e
        e[2] = (m[0, 2] - m[2, 0]) / four_e
        e[3] = (m[1, 0] - m[0, 1]) / four_e
    elif largest == 1:
        e[0] = (m[2, 1] - m[1, 2]) / four_e
        e[2] = (m[0, 1] + m[1, 0]) / four_e
        e[3] = (m[0, 2] + m[2, 0]) / four_e
    elif largest == 2:
        e[0] = (m[0, 2] - m[2, 0]) / four_e
        e[1] = (m[0, 1] + m[1, 0]) / four_e
        e[3] = (m[1, 2] + m[2, 1]) / four_e
    else:
        e[0] = (m[1, 0] - m[0, 1]) / four_e
        e[1] = (m[0, 2] + m[2, 0]) / four_e
        e[2] = (m[1, 2] + m[2, 1]) / four_e
    if e[0] < 0.0:
        e = -e
    return normalize(e)


def compose(a: Vector, b: Vector) -> np.ndarray:
    """
    Return the rotation ``a`` followed by ``b`` about the new axes (eq. 5).

    :param a: first rotation, Euler parameters
    :param b: second rotation, Euler parameters, in the axes ``a`` left
    :returns: Euler parameters of ``R(a) R(b)``
    """
    eta1, q1 = a[0], np.asarray(a[1:4], dtype=float)
    eta2, q2 = b[0], np.asarray(b[1:4], dtype=float)
    eta = eta1 * eta2 - q1 @ q2
    q = eta1 * q2 + eta2 * q1 + cross(q1, q2)
    return np.concatenate(([eta], q))


def conjugate(e: Vector) -> np.ndarray:
    """
    Return the inverse rotation of unit Euler parameters.

    :param e: unit Euler parameters
    :returns: ``(eta, -q1, -q2, -q3)``
    """
    return np.array([e[0], -e[1], -e[2], -e[3]])


def derivative(e: Vector, body_rates: Vector) -> np.ndarray:
    """
    Return the time derivative of the Euler parameters (paper eq. 4).

    ``eta_dot = -1/2 q.w``, ``q_dot = 1/2 (eta w + q x w)``.

    :param e: Euler parameters
    :param body_rates: ``(p, q, r)`` in the hand frame (rad/s)
    :returns: ``d e / d t``
    """
    eta, q = e[0], np.asarray(e[1:4], dtype=float)
    w = np.asarray(body_rates, dtype=float)
    return np.concatenate(([-0.5 * (q @ w)], 0.5 * (eta * w + cross(q, w))))


def from_axis_angle(axis: Vector, angle: float) -> np.ndarray:
    """
    Return the Euler parameters of a rotation about an axis.

    :param axis: rotation axis (need not be unit length; zero means none)
    :param angle: rotation angle (rad)
    :returns: unit Euler parameters
    """
    axis = np.asarray(axis, dtype=float)
    length = norm(axis)
    if length == 0.0:
        return identity()
    half = 0.5 * angle
    return np.concatenate(([math.cos(half)], math.sin(half) * axis / length))


def integrate(e: Vector, body_rates: Vector, dt: float, steps: int = 1) -> np.ndarray:
    """
    Advance the Euler parameters under constant body rates for ``dt``.

    Each of ``steps`` sub-steps applies eq. 4 by a classical Runge-Kutta step
    and renormalises, so the result stays a unit quaternion over long runs.

    :param e: unit Euler parameters
    :param body_rates: ``(p, q, r)`` in the hand frame (rad/s)
    :param dt: duration (s)
    :param steps: number of sub-steps
    :returns: unit Euler parameters after ``dt``
    """
    e = np.asarray(e, dtype=float)
    h = dt / steps
    for _ in range(steps):
        k1 = derivative(e, body_rates)
        k2 = derivative(e + 0.5 * h * k1, body_rates)
        k3 = derivative(e + 0.5 * h * k2, body_rates)
        k4 = derivative(e + h * k3, body_rates)
        e = normalize(e + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4))
    return e


def angle_between(a: Vector, b: Vector) -> float:
    """
    Return the angle of the rotation that takes orientation ``a`` to ``b``.

    :param a: unit Euler parameters
    :param b: unit Euler parameters
    :returns: angle in ``[0, pi]`` (rad)
    """
    dot = min(1.0, abs(float(np.dot(a, b))))
    return 2.0 * math.acos(dot)
