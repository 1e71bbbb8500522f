"""Euler parameter identities: eqs. 3, 4 and 5 of the paper."""

import math

import numpy as np
import pytest

from wrist_singularity.core import euler_parameters as ep
from wrist_singularity.core.geometry import normalize
from wrist_singularity.core.kinematics import hand_rotation, rot_x, rot_y, rot_z

RNG = np.random.default_rng(7)


def random_unit_quaternions(count):
    """
    Return random unit Euler parameters.

    :param count: how many
    :returns: list of 4-vectors
    """
    return [normalize(RNG.normal(size=4)) for _ in range(count)]


def test_axis_rotations_match_eq3():
    for axis, rotation in ((0, rot_x), (1, rot_y), (2, rot_z)):
        angle = RNG.uniform(-math.pi, math.pi)
        e = ep.from_axis_angle(np.eye(3)[axis], angle)
        np.testing.assert_allclose(ep.to_matrix(e), rotation(angle), atol=1e-12)


@pytest.mark.parametrize('e', random_unit_quaternions(20))
def test_matrix_round_trip(e):
    rotation = ep.to_matrix(e)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    back = ep.from_matrix(rotation)
    assert back[0] >= 0
    assert ep.angle_between(back, e) == pytest.approx(0.0, abs=1e-7)


@pytest.mark.parametrize('e', random_unit_quaternions(20))
def test_rotate_turns_a_vector_as_the_matrix_does(e):
    for v in RNG.normal(size=(10, 3)):
        np.testing.assert_allclose(ep.rotate(e, v), ep.to_matrix(e) @ v, atol=1e-12)


def test_from_matrix_near_half_turn():
    e = ep.from_axis_angle((1, 2, 3), math.pi - 1e-9)
    assert ep.angle_between(ep.from_matrix(ep.to_matrix(e)), e) < 1e-6


QUATERNION_PAIRS = list(zip(random_unit_quaternions(20), random_unit_quaternions(20)))


@pytest.mark.parametrize('pair', QUATERNION_PAIRS)
def test_eq5_composition_is_the_matrix_product(pair):
    a, b = pair
    np.testing.assert_allclose(ep.to_matrix(ep.compose(a, b)),
                               ep.to_matrix(a) @ ep.to_matrix(b), atol=1e-12)


def test_composition_of_joint_rotations_is_the_wrist():
    joints = RNG.uniform(-math.pi, math.pi, 4)
    axes = (2, 1, 0, 2)
    e = ep.identity()
    for axis, angle in zip(axes, joints):
        e = ep.compose(e, ep.from_axis_angle(np.eye(3)[axis], angle))
    np.testing.assert_allclose(ep.to_matrix(e), hand_rotation(joints), atol=1e-12)


def test_eq4_derivative_matches_finite_difference():
    e = random_unit_quaternions(1)[0]
    rates = RNG.normal(size=3)
    dt = 1e-6
    later = ep.compose(e, ep.from_axis_angle(rates, np.linalg.norm(rates) * dt))
    earlier = ep.compose(e, ep.from_axis_angle(rates, -np.linalg.norm(rates) * dt))
    np.testing.assert_allclose(ep.derivative(e, rates), (later - earlier) / (2 * dt),
                               atol=1e-8)


def test_eq4_integration_reaches_the_known_rotation():
    start = random_unit_quaternions(1)[0]
    axis = normalize(np.concatenate(([0.0], RNG.normal(size=3))))[1:]
    rate = 0.7
    duration = 3.0
    end = ep.integrate(start, rate * axis, duration, steps=300)
    expected = ep.compose(start, ep.from_axis_angle(axis, rate * duration))
    assert ep.angle_between(end, expected) < 1e-9


def test_long_integration_stays_unit():
    e = ep.identity()
    for _ in range(10000):
        e = ep.integrate(e, (3.0, -2.0, 5.0), 1.0 / 30.0)
    assert np.linalg.norm(e) == pytest.approx(1.0, abs=1e-12)


def test_conjugate_undoes():
    e = random_unit_quaternions(1)[0]
    assert ep.angle_between(ep.compose(e, ep.conjugate(e)), ep.identity()) < 1e-7
