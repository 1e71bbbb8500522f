"""A step's motion along the lost direction stopped short of the singular set, on an arm."""

import numpy as np
import pytest
from wrist_singularity.core.arm import Arm
from wrist_singularity.core.robots import robot_description
from wrist_singularity.core.singular import short_of_the_set, STOP_SHARE

DT = 0.005
BAND = 0.02


@pytest.fixture(scope='module')
def iiwa():
    return Arm(robot_description('iiwa14'))


def near_the_straight_elbow(arm):
    # the iiwa-class reference with its elbow 0.003 rad from straight: a fold of the reach,
    # the lost direction (mostly A4) leading onto the set
    joints = np.array([0.3, 0.6, 0.2, 0.003, 0.3, 0.9, 0.2])
    u, values, vt = arm.decomposition(joints)
    last = len(values) - 1
    return joints, u[:, last].copy(), float(values[last]), vt[last].copy()


def signed_after(arm, joints, rates, first, lost):
    # the smallest singular value after the step, signed by this pose's pairing
    return float(first @ arm.task_jacobian(joints + DT * rates) @ lost)


def test_a_step_across_the_set_is_cut_along_the_lost_direction_to_half_the_way(iiwa):
    joints, first, smallest, lost = near_the_straight_elbow(iiwa)
    slope = float(first @ iiwa.task_jacobian_derivative(joints, lost) @ lost)
    # against the slope, twice as far as the set in one step, within the rate limits
    rates = lost * (-2.0 * smallest / slope / DT)
    assert np.all(np.abs(rates) <= iiwa.velocity_limits)
    assert signed_after(iiwa, joints, rates, first, lost) < 0.0, 'the step crosses the set'
    cut = short_of_the_set(iiwa, joints, rates, DT, BAND, iiwa.velocity_limits)
    assert signed_after(iiwa, joints, cut, first, lost) == pytest.approx(
        (1.0 - STOP_SHARE) * smallest, rel=0.02)
    # only the part along the lost direction is cut, along which the task moves by s u
    removed = rates - cut
    np.testing.assert_allclose(removed, float(removed @ lost) * lost, atol=1e-12)
    assert np.linalg.norm(iiwa.task_jacobian(joints) @ removed) == pytest.approx(
        smallest * abs(float(removed @ lost)), rel=1e-6)


def test_a_step_most_of_the_way_to_the_set_is_cut_to_half_the_way(iiwa):
    # short of a crossing, a step that left the smallest singular value a fifth of itself
    # left the next step's pairing too little to read its sign by: the KR 6's all-zero jog
    # kicked A4 to 0.81 of its limit and back so
    joints, first, smallest, lost = near_the_straight_elbow(iiwa)
    slope = float(first @ iiwa.task_jacobian_derivative(joints, lost) @ lost)
    most = lost * (-0.8 * smallest / slope / DT)
    assert 0.0 < signed_after(iiwa, joints, most, first, lost) < 0.3 * smallest
    cut = short_of_the_set(iiwa, joints, most, DT, BAND, iiwa.velocity_limits)
    assert signed_after(iiwa, joints, cut, first, lost) == pytest.approx(
        (1.0 - STOP_SHARE) * smallest, rel=0.02)
    quarter = lost * (-0.25 * smallest / slope / DT)
    assert signed_after(iiwa, joints, quarter, first, lost) > (1.0 - STOP_SHARE) * smallest
    assert short_of_the_set(iiwa, joints, quarter, DT, BAND, iiwa.velocity_limits) is quarter


def test_a_step_away_from_the_set_or_outside_the_band_is_left_as_it_is(iiwa):
    joints, first, smallest, lost = near_the_straight_elbow(iiwa)
    slope = float(first @ iiwa.task_jacobian_derivative(joints, lost) @ lost)
    away = lost * (2.0 * smallest / slope / DT)
    assert signed_after(iiwa, joints, away, first, lost) > smallest
    assert short_of_the_set(iiwa, joints, away, DT, BAND, iiwa.velocity_limits) is away
    toward = -away
    assert short_of_the_set(iiwa, joints, toward, DT, 0.5 * smallest,
                            iiwa.velocity_limits) is toward
