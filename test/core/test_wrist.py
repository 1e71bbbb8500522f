"""Any spherical wrist: forward kinematics, Jacobian, margin and joint rates for every sequence."""

import math

import numpy as np
import pytest

from wrist_singularity.core.euler_parameters import to_matrix
from wrist_singularity.core.kinematics import hand_rates_from_joint_rates, hand_rotation
from wrist_singularity.core.wrist import PAPER_WRIST, SEQUENCES, Wrist, wrist_problem

FOUR_AXIS = [axes + last for axes in SEQUENCES for last in 'xyz' if last != axes[2]]
RNG = np.random.default_rng(11)
POSES = RNG.uniform(-math.pi, math.pi, (20, 4))


def general(axes, tool_axis='x'):
    """Return a wrist that uses the general formulas even for the paper's axes."""
    wrist = Wrist(axes, tool_axis)
    wrist.paper = False
    return wrist


def body_rates_by_differences(wrist, joints, rates, h=1e-6):
    """Return the hand rates of joint rates from central differences of the rotation."""
    joints, rates = np.asarray(joints, float), np.asarray(rates, float)
    ahead, back = wrist.rotation(joints + h * rates), wrist.rotation(joints - h * rates)
    skew = wrist.rotation(joints).T @ (ahead - back) / (2 * h)
    return np.array([skew[2, 1], skew[0, 2], skew[1, 0]])


def test_there_are_twelve_sequences_and_36_four_axis_wrists():
    assert len(SEQUENCES) == 12 and len(FOUR_AXIS) == 24
    assert {'zyx', 'zyz', 'yzy', 'xyz'} <= set(SEQUENCES)


@pytest.mark.parametrize('axes', list(SEQUENCES) + FOUR_AXIS)
def test_the_jacobian_is_the_derivative_of_the_forward_kinematics(axes):
    wrist = general(axes)
    for joints in POSES[:8]:
        rates = RNG.uniform(-1, 1, 4)
        if len(axes) == 3:
            joints, rates = joints.copy(), rates.copy()
            joints[3] = rates[3] = 0.0
        expected = body_rates_by_differences(wrist, joints, rates)
        np.testing.assert_allclose(wrist.hand_rates(joints, rates), expected, atol=1e-7)


@pytest.mark.parametrize('axes', list(SEQUENCES) + FOUR_AXIS)
def test_joint_rates_invert_the_jacobian_and_the_margin_is_its_determinant(axes):
    wrist = general(axes)
    for joints in POSES[8:]:
        hand, last = RNG.uniform(-1, 1, 3), (0.3 if len(axes) == 4 else 0.0)
        rates = wrist.joint_rates(joints, hand, last)
        np.testing.assert_allclose(wrist.hand_rates(joints, rates), hand, atol=1e-9)
        assert rates[3] == last
        determinant = np.linalg.det(wrist.jacobian3(joints))
        assert abs(determinant) == pytest.approx(abs(wrist.margin(joints)), abs=1e-12)


@pytest.mark.parametrize('axes', SEQUENCES)
def test_at_zero_margin_the_jacobian_is_singular_and_loses_the_lost_direction(axes):
    wrist = general(axes)
    q2 = 0.0 if wrist.proper_euler else math.pi / 2
    joints = np.array([0.7, q2, -0.4, 0.0])
    assert wrist.margin(joints) == pytest.approx(0.0, abs=1e-15)
    assert abs(np.linalg.det(wrist.jacobian3(joints))) < 1e-15
    in_base = wrist.rotation(joints) @ wrist.jacobian3(joints)
    lost = wrist.lost_direction(joints)
    assert np.linalg.norm(lost) == pytest.approx(1.0)
    np.testing.assert_allclose(lost @ in_base, 0.0, atol=1e-12)
    away = joints + np.array([0.0, 0.3, 0.0, 0.0])
    assert abs(np.linalg.det(wrist.jacobian3(away))) > 0.29


def test_the_margins_are_cos_theta_for_z_y_x_and_sin_pitch_for_z_y_z():
    joints = (0.1, 0.5, 0.2, 0.0)
    assert Wrist('zyx').margin(joints) == math.cos(0.5)
    assert Wrist('zyz').margin(joints) == math.sin(0.5)


@pytest.mark.parametrize('axes', ['zyx', 'zyxz'])
def test_the_general_formulas_agree_with_the_papers_fast_ones(axes):
    fast, slow = Wrist(axes), general(axes)
    assert fast.paper and not slow.paper
    for joints in POSES:
        if len(axes) == 3:
            joints = np.append(joints[:3], 0.0)
        hand = RNG.uniform(-1, 1, 3)
        np.testing.assert_allclose(slow.joint_rates(joints, hand, 0.2 * (len(axes) == 4)),
                                   fast.joint_rates(joints, hand, 0.2 * (len(axes) == 4)),
                                   rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(slow.rotation(joints), fast.rotation(joints), atol=1e-12)
        np.testing.assert_allclose(slow.lost_direction(joints), fast.lost_direction(joints),
                                   atol=1e-12)
        np.testing.assert_allclose(slow.jacobian(joints), fast.jacobian(joints), atol=1e-12)


def test_the_paper_wrist_is_the_kinematics_module():
    joints = (0.3, 0.4, 0.5, 0.6)
    np.testing.assert_allclose(PAPER_WRIST.rotation(joints), hand_rotation(joints))
    np.testing.assert_allclose(PAPER_WRIST.tip(joints, 6.0), 6.0 * hand_rotation(joints)[:, 0])
    np.testing.assert_allclose(PAPER_WRIST.hand_rates(joints, (1, 2, 3, 4)),
                               hand_rates_from_joint_rates(joints, (1, 2, 3, 4)))


def test_the_paper_wrists_tip_turned_by_its_quaternion_is_the_matrix_column():
    rng = np.random.default_rng(5)
    for joints in rng.uniform(-math.pi, math.pi, size=(200, 4)):
        for wrist, used, column in ((PAPER_WRIST, joints, 0), (Wrist('zyx'), joints[:3], 0),
                                    (Wrist('zyxz', 'z'), joints, 2)):
            np.testing.assert_allclose(wrist.tip(used, 6.0),
                                       6.0 * hand_rotation(used)[:, column], atol=1e-12)


def test_the_tool_axis_places_the_tip():
    joints = (0.3, 0.4, 0.5, 0.0)
    wrist = Wrist('zyz', 'z')
    np.testing.assert_allclose(wrist.tip(joints, 2.0), 2.0 * wrist.rotation(joints)[:, 2])
    np.testing.assert_allclose(to_matrix(wrist.quaternion(joints)), wrist.rotation(joints),
                               atol=1e-12)


@pytest.mark.parametrize('axes, tool, words', [
    ('zy', 'x', 'needs 3 letters'), ('zzy', 'x', 'twice in a row'), ('zyxx', 'x', 'adds nothing'),
    ('zyx', 'w', 'tool_axis'), ('abc', 'x', 'needs 3 letters'), ('zyxzy', 'x', 'needs 3')])
def test_a_description_of_no_wrist_is_refused_with_the_reason(axes, tool, words):
    assert words in wrist_problem(axes, tool)
    with pytest.raises(ValueError, match=words):
        Wrist(axes, tool)


@pytest.mark.parametrize('wrist', [PAPER_WRIST, general('zyx'), general('zyz'),
                                   general('xyx', 'z')],
                         ids=['paper', 'zyx-by-the-general-formulas', 'zyz', 'xyx-z'])
def test_the_pose_is_the_tip_and_the_orientation_from_one_quaternion(wrist):
    rng = np.random.default_rng(7)
    for joints in rng.uniform(-math.pi, math.pi, (50, 4)):
        tip, e = wrist.pose(joints, 6.0)
        assert all(isinstance(c, float) for c in tip + e)
        np.testing.assert_allclose(tip, wrist.tip(joints, 6.0), atol=1e-12)
        np.testing.assert_allclose(e, wrist.orientation(joints), atol=1e-12)
        assert e[0] >= 0.0
