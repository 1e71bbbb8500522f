"""The core's public API refuses what the nodes refuse, with the argument's name."""

import math

import numpy as np
import pytest

from wrist_singularity.core.policies import (make_policy, PolicySettings, scale_to_limit,
                                             WRIST_POLICIES as POLICIES)
from wrist_singularity.core.singular import MIN_TASK_RATE
from wrist_singularity.core.wrist import Wrist
from wrist_singularity.core.wrist_model import WristModel

THREE_AXES = Wrist('zyx')
FOUR_AXES = Wrist('zyzy')
SINGULAR = (0.0, math.pi / 2, 0.0, 0.0)


@pytest.mark.parametrize('name', ['redundant', 'gradient', 'pinv', 'nullspace'])
def test_a_fourth_joint_policy_is_refused_on_a_3_axis_wrist(name):
    with pytest.raises(ValueError, match='three: choose raw, scaled or dls'):
        make_policy(name, PolicySettings(chain=THREE_AXES))


def test_eq_7_is_refused_on_another_4_axis_wrist():
    with pytest.raises(ValueError, match='zyzy: choose gradient or pinv'):
        make_policy('redundant', PolicySettings(chain=FOUR_AXES))


@pytest.mark.parametrize('field', ['max_joint_rate', 'max_damping', 'damping_margin',
                                   'singular_band'])
@pytest.mark.parametrize('value', [math.nan, math.inf, -1.0, 0.0])
def test_a_rate_or_tunable_that_is_not_finite_and_positive_is_refused(field, value):
    with pytest.raises(ValueError, match=f'{field} must be a finite number above 0'):
        PolicySettings(**{field: value})


@pytest.mark.parametrize('field', ['redundancy_rate', 'max_joint_accel'])
@pytest.mark.parametrize('value', [math.nan, -math.inf, -1.0])
def test_a_negative_or_non_finite_rate_is_refused(field, value):
    with pytest.raises(ValueError, match=f'{field} must be a finite number of at least 0'):
        PolicySettings(**{field: value})


def test_a_per_joint_limit_of_zero_is_refused():
    with pytest.raises(ValueError, match='joint_rate_limits must be a finite number above 0'):
        PolicySettings(joint_rate_limits=(1.0, 0.0))


@pytest.mark.parametrize('name', sorted(POLICIES))
@pytest.mark.parametrize('dt', [0.0, -1 / 30, math.nan, math.inf])
def test_a_step_length_that_is_not_finite_and_positive_is_refused(name, dt):
    with pytest.raises(ValueError, match='dt must be a finite number above 0'):
        make_policy(name, PolicySettings()).step((0.0, 0.3, 0.0, 0.0), (0.1, 0.0, 0.0), dt)


@pytest.mark.parametrize('name', sorted(POLICIES))
@pytest.mark.parametrize('hand_rates', [(0.1, 0.0), (0.1, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)])
def test_a_command_of_the_wrong_length_is_refused(name, hand_rates):
    # a wrist's task is the hand's three rates: two or four (a zero command too) are a caller's
    # mistake, not a command of some other size to make up or leave out
    with pytest.raises(ValueError, match='task_rates needs 3 components, got'):
        make_policy(name, PolicySettings()).step((0.0, 0.3, 0.0, 0.0), hand_rates, 1 / 30)


@pytest.mark.parametrize('name', sorted(POLICIES))
@pytest.mark.parametrize('argument', ['joints', 'task_rates'])
@pytest.mark.parametrize('bad', [math.nan, math.inf])
def test_a_non_finite_joint_or_hand_rate_is_refused(name, argument, bad):
    values = {'joints': [0.0, 0.3, 0.0, 0.0], 'task_rates': [0.1, 0.0, 0.0]}
    values[argument][1] = bad
    with pytest.raises(ValueError, match=f'{argument} must be finite'):
        make_policy(name, PolicySettings()).step(values['joints'], values['task_rates'], 1 / 30)


def test_scale_to_limit_refuses_a_nan_rate_and_a_zero_limit():
    with pytest.raises(ValueError, match='rates must be finite'):
        scale_to_limit((0.1, math.nan, 0.0, 0.0), 1.0)
    with pytest.raises(ValueError, match='max_rate must be a finite number above 0'):
        scale_to_limit((0.1, 0.0, 0.0, 0.0), 0.0)


def test_the_plant_model_refuses_a_nan_rate_to_saturate_or_integrate():
    model = WristModel()
    with pytest.raises(ValueError, match='rates must be finite'):
        model.saturate((math.nan, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='commanded_rates must be finite'):
        model.step((0.0, math.nan, 0.0, 0.0), 1 / 30)
    with pytest.raises(ValueError, match='dt must be a finite number above 0'):
        model.step((0.0, 0.0, 0.0, 0.0), 0.0)


@pytest.mark.parametrize('name', sorted(POLICIES))
@pytest.mark.parametrize('joints', [(0.0, 0.3, 0.0, 0.0), SINGULAR],
                         ids=['regular', 'singular'])
def test_a_command_below_the_threshold_moves_nothing(name, joints):
    # 1e-12 rad/s in the lost direction gave 1 rad/s under scaled at the pole; under
    # redundant it turned psi and alpha at 22.5 deg/s while the hand stayed still
    tiny = MIN_TASK_RATE / 10
    policy = make_policy(name, PolicySettings())
    for hand_rates in ((tiny, 0.0, 0.0), (0.0, 0.0, tiny), (tiny, tiny, tiny)):
        step = policy.step(joints, np.array(hand_rates) / math.sqrt(3), 1 / 30)
        assert max(map(abs, step.joint_rates)) <= MIN_TASK_RATE, (name, hand_rates, step)


# redundant (eq. 7) and gradient turn alpha by a law of their own whenever the hand moves
@pytest.mark.parametrize('name', sorted(set(POLICIES) - {'redundant', 'gradient'}))
def test_a_command_above_the_threshold_moves_no_joint_much_faster_than_the_hand(name):
    small = 10 * MIN_TASK_RATE
    policy = make_policy(name, PolicySettings())
    step = policy.step((0.0, 0.3, 0.0, 0.0), (small, 0.0, 0.0), 1 / 30)
    assert 0.0 < max(map(abs, step.joint_rates)) <= 2 * small / math.cos(0.3), (name, step)
