"""
Kinematics of the 3-axis and 4-axis Z-Y-X robot wrist.

Conventions, fixed for the whole package (``docs/conventions.md``); this
module owns the frames, the joints and the singular case:

* Frames: {F} is the fixed forearm frame, {H} the hand frame.  A rotation
  matrix ``R`` maps hand coordinates to forearm coordinates (``v_F = R v_H``).
* Joints: the Euler angles of a Z-Y-X sequence, yaw ``psi``, pitch ``theta``,
  roll ``phi``, plus the redundant fourth joint ``alpha`` about the hand's
  z axis (``alpha = 0`` for the 3-axis wrist)::

      R = Rz(psi) Ry(theta) Rx(phi) Rz(alpha)

  Joint vectors are ordered ``(psi, theta, phi, alpha)``, see
  :data:`JOINT_NAMES`.
* Hand rates: the hand's angular velocity expressed in {H},
  ``(p, q, r) = (wx, wy, wz)``.
* Units: radians, radians per second, lengths in the probe's unit.
* Singular case: ``det J = cos(theta)``.  At ``theta = +-90 deg`` joint 1 and
  joint 3 are aligned and a hand rate about the axis normal to both cannot be
  produced.  :func:`joint_rates` then divides by a tiny ``cos(theta)`` and
  its result is huge; the division is bounded by :data:`MIN_COS_THETA` so
  that it stays finite even exactly at the singularity.

The probe tip sits on the hand's x axis at distance ``probe_length``.
"""

import math
from typing import Tuple

import numpy as np

from wrist_singularity.core.geometry import Vector

JOINT_NAMES = ('psi', 'theta', 'phi', 'alpha')
"""Joint names, in the order of every joint vector of this package."""

MIN_COS_THETA = 1e-12
"""Smallest ``|cos(theta)|`` divided by; keeps raw joint rates finite."""


def rot_x(angle: float) -> np.ndarray:
    """
    Return the rotation matrix about the x axis.

    :param angle: rotation angle (rad)
    :returns: 3x3 numpy array
    """
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """
    Return the rotation matrix about the y axis.

    :param angle: rotation angle (rad)
    :returns: 3x3 numpy array
    """
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """
    Return the rotation matrix about the z axis.

    :param angle: rotation angle (rad)
    :returns: 3x3 numpy array
    """
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def hand_rotation(joints: Vector) -> np.ndarray:
    """
    Return the hand orientation ``R = Rz(psi) Ry(theta) Rx(phi) Rz(alpha)``.

    :param joints: ``(psi, theta, phi)`` or ``(psi, theta, phi, alpha)`` (rad)
    :returns: 3x3 rotation matrix, hand to forearm
    """
    psi, theta, phi = joints[0], joints[1], joints[2]
    alpha = joints[3] if len(joints) > 3 else 0.0
    return rot_z(psi) @ rot_y(theta) @ rot_x(phi) @ rot_z(alpha)


def hand_quaternion(joints: Vector) -> Tuple[float, float, float, float]:
    """
    Return the hand orientation as Euler parameters ``(eta, q1, q2, q3)``.

    The product of the four joint rotations' Euler parameters (eq. 5),
    written out in floats; the same rotation as :func:`hand_rotation`.

    :param joints: ``(psi, theta, phi[, alpha])`` (rad)
    :returns: tuple ``(w, x, y, z)``, unit length, ``w`` of either sign
    """
    psi, theta, phi = float(joints[0]), float(joints[1]), float(joints[2])
    alpha = float(joints[3]) if len(joints) > 3 else 0.0
    cz, sz = math.cos(0.5 * psi), math.sin(0.5 * psi)
    cy, sy = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cx, sx = math.cos(0.5 * phi), math.sin(0.5 * phi)
    # Rz(psi) Ry(theta) Rx(phi): the Z-Y-X Euler angles' quaternion
    w = cz * cy * cx + sz * sy * sx
    x = cz * cy * sx - sz * sy * cx
    y = cz * sy * cx + sz * cy * sx
    z = sz * cy * cx - cz * sy * sx
    ca, sa = math.cos(0.5 * alpha), math.sin(0.5 * alpha)
    # then Rz(alpha) about the new z axis
    return (w * ca - z * sa, x * ca + y * sa, y * ca - x * sa, z * ca + w * sa)


def tip_position(joints: Vector, probe_length: float) -> np.ndarray:
    """
    Return the probe tip in {F}: the hand's x axis scaled by the probe length.

    :param joints: joint angles (rad), 3 or 4 of them
    :param probe_length: distance of the tip from the wrist centre
    :returns: numpy array of shape (3,)
    """
    return probe_length * hand_rotation(joints)[:, 0]


def singularity_margin(joints: Vector) -> float:
    """
    Return ``cos(theta)``, the determinant of the wrist Jacobian.

    :param joints: joint angles (rad)
    :returns: 1 far from the singularity, 0 at ``theta = +-90 deg``
    """
    return math.cos(joints[1])


def lost_direction(joints: Vector) -> np.ndarray:
    """
    Return the direction in {F} of the hand rate the wrist loses at its singularity.

    The axes of ``psi`` (``z`` of {F}) and ``theta`` (``y`` turned by ``psi``)
    are always perpendicular; at ``theta = +-90 deg`` the ``phi`` axis lines
    up with the ``psi`` axis, and the normal to the first two can no longer
    be produced.  Away from the singularity it is the direction that costs
    the most joint rate.

    :param joints: joint angles (rad); only ``psi`` matters
    :returns: unit 3-vector ``(-cos(psi), -sin(psi), 0)``, the first axis
        crossed with the second
    """
    return np.array([-math.cos(joints[0]), -math.sin(joints[0]), 0.0])


def joint_rates(joints: Vector, hand_rates: Vector, alpha_rate: float = 0.0) -> np.ndarray:
    """
    Return joint rates that produce the given hand rates (paper eqs. 2 and 6).

    For the 3-axis wrist pass ``alpha = 0`` (or three joints) and
    ``alpha_rate = 0``; this is eq. 2.  For the 4-axis wrist the hand rates
    are first turned into the frame before ``alpha`` and the part produced by
    ``alpha_rate`` is taken off (eq. 6).

    :param joints: ``(psi, theta, phi[, alpha])`` (rad)
    :param hand_rates: ``(p, q, r)`` in {H} (rad/s)
    :param alpha_rate: rate of the fourth joint (rad/s)
    :returns: numpy array ``(psi_dot, theta_dot, phi_dot, alpha_dot)``
    """
    return np.array(joint_rate_tuple(joints, hand_rates, alpha_rate))


def joint_rate_tuple(joints: Vector, hand_rates: Vector,
                     alpha_rate: float = 0.0) -> Tuple[float, float, float, float]:
    """
    Return :func:`joint_rates` as a tuple of floats, for the policies' hot path.

    :param joints: ``(psi, theta, phi[, alpha])`` (rad)
    :param hand_rates: ``(p, q, r)`` in {H} (rad/s)
    :param alpha_rate: rate of the fourth joint (rad/s)
    :returns: tuple ``(psi_dot, theta_dot, phi_dot, alpha_dot)``
    """
    theta, phi = float(joints[1]), float(joints[2])
    alpha = float(joints[3]) if len(joints) > 3 else 0.0
    p, q, r = float(hand_rates[0]), float(hand_rates[1]), float(hand_rates[2])
    if alpha == 0.0:
        p_before, q_before = p, q
    else:
        ca, sa = math.cos(alpha), math.sin(alpha)
        p_before = p * ca - q * sa
        q_before = p * sa + q * ca
    r_before = r - alpha_rate
    cos_theta = math.cos(theta)
    if abs(cos_theta) < MIN_COS_THETA:
        cos_theta = math.copysign(MIN_COS_THETA, cos_theta)
    sin_phi, cos_phi = math.sin(phi), math.cos(phi)
    psi_rate = (q_before * sin_phi + r_before * cos_phi) / cos_theta
    theta_rate = q_before * cos_phi - r_before * sin_phi
    phi_rate = p_before + psi_rate * math.sin(theta)
    return (psi_rate, theta_rate, phi_rate, float(alpha_rate))


def jacobian(theta: float, phi: float) -> np.ndarray:
    """
    Return the 3-axis Jacobian: hand rates before ``alpha`` from ``psi_dot, theta_dot, phi_dot``.

    Its determinant is ``cos(theta)``; the hand rates in {H} are this times
    the rates, plus ``alpha_dot`` about z, turned by ``Rz(alpha)^T``.

    :param theta: pitch (rad)
    :param phi: roll (rad)
    :returns: 3x3 numpy array
    """
    st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    return np.array([[-st, 0.0, 1.0], [ct * sp, cp, 0.0], [ct * cp, -sp, 0.0]])


def hand_rates_from_joint_rates(joints: Vector, rates: Vector) -> Tuple[float, float, float]:
    """
    Return the hand rates that the given joint rates produce (forward Jacobian).

    :param joints: ``(psi, theta, phi[, alpha])`` (rad)
    :param rates: ``(psi_dot, theta_dot, phi_dot[, alpha_dot])`` (rad/s)
    :returns: ``(p, q, r)`` in {H} (rad/s), floats: the controller's monitor checks
        every control step with them
    """
    alpha = float(joints[3]) if len(joints) > 3 else 0.0
    alpha_rate = float(rates[3]) if len(rates) > 3 else 0.0
    theta, phi = float(joints[1]), float(joints[2])
    psi_rate, theta_rate, phi_rate = float(rates[0]), float(rates[1]), float(rates[2])
    st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    # jacobian(theta, phi) times the first three rates, in floats: once per control step
    x = -st * psi_rate + phi_rate
    y = ct * sp * psi_rate + cp * theta_rate
    z = ct * cp * psi_rate - sp * theta_rate + alpha_rate
    ca, sa = math.cos(alpha), math.sin(alpha)
    return (ca * x + sa * y, -sa * x + ca * y, z)


def wrap_angle(angle: float) -> float:
    """
    Return the angle wrapped into ``[-pi, pi)``.

    :param angle: angle (rad)
    :returns: the same direction, in ``[-pi, pi)``
    """
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
