"""Kinematics against finite differences of the forward kinematics."""

import math

import numpy as np
import pytest

from wrist_singularity.core import euler_parameters as ep
from wrist_singularity.core import kinematics as kin

RNG = np.random.default_rng(20261214)


def vee(skew_matrix):
    """
    Return the vector of a skew-symmetric matrix.

    :param skew_matrix: 3x3 matrix
    :returns: 3-vector
    """
    return np.array([skew_matrix[2, 1], skew_matrix[0, 2], skew_matrix[1, 0]])


def hand_rates_by_finite_difference(joints, rates, dt=1e-6):
    """
    Return the hand rates in {H} from central differences of R(joints).

    :param joints: joint angles
    :param rates: joint rates
    :param dt: time step
    :returns: ``(p, q, r)``
    """
    joints, rates = np.asarray(joints, float), np.asarray(rates, float)
    forward = kin.hand_rotation(joints + rates * dt)
    backward = kin.hand_rotation(joints - rates * dt)
    rotation_rate = (forward - backward) / (2 * dt)
    return vee(kin.hand_rotation(joints).T @ rotation_rate)


def random_regular_joints(count):
    """
    Return random joint vectors with ``|cos(theta)| > 0.2``.

    :param count: how many
    :returns: list of 4-vectors
    """
    result = []
    while len(result) < count:
        joints = RNG.uniform(-math.pi, math.pi, 4)
        if abs(math.cos(joints[1])) > 0.2:
            result.append(joints)
    return result


def test_paper_path_points():
    start = kin.tip_position((math.pi / 2, 0, 0, 0), 6.0)
    singular = kin.tip_position((math.pi / 2, math.pi / 2, 0, 0), 6.0)
    end = kin.tip_position((0, 0, -math.pi / 2, 0), 6.0)
    np.testing.assert_allclose(start, [0, 6, 0], atol=1e-12)
    np.testing.assert_allclose(singular, [0, 0, -6], atol=1e-12)
    np.testing.assert_allclose(end, [6, 0, 0], atol=1e-12)


def test_rotations_are_proper():
    for joints in random_regular_joints(20):
        rotation = kin.hand_rotation(joints)
        np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) == pytest.approx(1.0)


@pytest.mark.parametrize('joints', random_regular_joints(25))
def test_forward_jacobian_matches_finite_differences(joints):
    rates = RNG.uniform(-1, 1, 4)
    np.testing.assert_allclose(kin.hand_rates_from_joint_rates(joints, rates),
                               hand_rates_by_finite_difference(joints, rates), atol=1e-7)


@pytest.mark.parametrize('joints', random_regular_joints(25))
def test_eq2_three_axis_rates_produce_the_hand_rates(joints):
    joints = np.array([*joints[:3], 0.0])
    hand_rates = RNG.uniform(-1, 1, 3)
    rates = kin.joint_rates(joints, hand_rates)
    assert rates[3] == 0.0
    np.testing.assert_allclose(hand_rates_by_finite_difference(joints, rates), hand_rates,
                               atol=1e-7)


@pytest.mark.parametrize('joints', random_regular_joints(25))
def test_eq6_four_axis_rates_produce_the_hand_rates(joints):
    hand_rates = RNG.uniform(-1, 1, 3)
    alpha_rate = RNG.uniform(-1, 1)
    rates = kin.joint_rates(joints, hand_rates, alpha_rate)
    assert rates[3] == alpha_rate
    np.testing.assert_allclose(hand_rates_by_finite_difference(joints, rates), hand_rates,
                               atol=1e-7)


@pytest.mark.parametrize('joints', random_regular_joints(10))
def test_jacobian_determinant_is_cos_theta(joints):
    joints = np.array([*joints[:3], 0.0])
    columns = [hand_rates_by_finite_difference(joints, unit) for unit in np.eye(4)[:3]]
    jacobian = np.column_stack(columns)
    assert abs(np.linalg.det(jacobian)) == pytest.approx(abs(math.cos(joints[1])), abs=1e-7)
    assert kin.singularity_margin(joints) == pytest.approx(math.cos(joints[1]))


def test_singularity_loses_a_direction_and_stays_finite():
    joints = (math.pi / 2, math.pi / 2, 0.0, 0.0)
    columns = [hand_rates_by_finite_difference(joints, unit) for unit in np.eye(4)[:3]]
    assert np.linalg.matrix_rank(np.column_stack(columns), tol=1e-6) == 2
    rates = kin.joint_rates(joints, (0.0, 0.0, -math.radians(30)))
    assert np.all(np.isfinite(rates))
    assert abs(rates[0]) > 1e6
    assert kin.joint_rates(joints, (0.0, math.radians(30), 0.0))[1] == pytest.approx(
        math.radians(30))


def test_wrap_angle():
    assert kin.wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert kin.wrap_angle(-3 * math.pi / 2) == pytest.approx(math.pi / 2)
    assert kin.wrap_angle(0.25) == pytest.approx(0.25)


@pytest.mark.parametrize('joints', random_regular_joints(20))
def test_hand_quaternion_is_the_hand_rotation(joints):
    np.testing.assert_allclose(ep.to_matrix(kin.hand_quaternion(joints)),
                               kin.hand_rotation(joints), atol=1e-12)


@pytest.mark.parametrize('psi, phi', [(0.0, 0.0), (0.7, -0.4), (-2.5, 1.9)])
def test_the_lost_direction_is_what_the_jacobian_cannot_produce_at_the_singularity(psi, phi):
    joints = (psi, math.pi / 2, phi, 0.0)
    columns = [kin.hand_rotation(joints) @ kin.hand_rates_from_joint_rates(joints, unit)
               for unit in np.eye(4)[:3]]
    direction = kin.lost_direction(joints)
    assert np.linalg.norm(direction) == pytest.approx(1.0)
    # every joint rate turns the hand normal to it, and the span of the columns is a plane
    assert np.allclose([column @ direction for column in columns], 0.0, atol=1e-12)
    u, singular_values, _ = np.linalg.svd(np.array(columns).T)
    assert singular_values[-1] < 1e-12
    assert abs(u[:, -1] @ direction) == pytest.approx(1.0)
