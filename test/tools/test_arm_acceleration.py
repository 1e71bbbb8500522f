"""The arm policies under an acceleration limit: each rate change within it, and off the set."""

import math

import numpy as np
import pytest

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.arm_motion import run
from wrist_singularity.core.policies import make_policy
from wrist_singularity.core.policies.settings import arm_settings
from wrist_singularity.core.robots import robot_description
from wrist_singularity.tools.arm_compare import measure, RATE, REFERENCES, scenarios

ACCEL = 10.0
"""rad/s^2: within the range Franka gives its joints (7.5 to 20)."""


def cases(robot):
    arm = Arm(robot_description(robot))
    return arm, {case.case: case for case in scenarios(arm, REFERENCES[robot])}


def assert_followed_to_the_end_within(row, seconds):
    """Assert that a jog's row says it was followed within ``seconds``, and to its end."""
    assert row.outcome.startswith('followed after 0.'), row.outcome
    delay = float(row.outcome.split()[2])
    assert delay <= seconds and '% at the end' not in row.outcome, row.outcome


def settings(arm, policy, tolerance=0.0):
    return make_policy(policy, arm_settings(arm, max_joint_accel=ACCEL,
                                            orientation_tolerance=tolerance))


@pytest.mark.parametrize('robot, policy, tolerance', [
    ('ur5e', 'tolerance', math.radians(3.0)), ('ur5e', 'scaled', 0.0), ('kr6', 'scaled', 0.0),
    ('iiwa14', 'nullspace', math.radians(3.0))])
def test_no_rate_changes_by_more_than_the_limit_allows_in_a_step(robot, policy, tolerance):
    # the motor's side of it: from rest, through and out of every singularity of the scenarios
    arm, found = cases(robot)
    change = ACCEL / RATE
    for name, case in found.items():
        result = run(arm, settings(arm, policy, tolerance), case.start, case.motion, RATE)
        rates = np.vstack([np.zeros(len(arm.joint_names)), np.asarray(result.rates)])
        assert np.abs(np.diff(rates, axis=0)).max() <= change * (1.0 + 1e-9), name


@pytest.mark.parametrize('policy, case', [
    ('nullspace', 'start feasible'), ('nullspace', 'start lost'), ('scaled', 'start lost')])
def test_an_iiwa_straight_up_leaves_the_set_under_an_acceleration_limit(policy, case):
    # planned at the full rate limits and then cut to what the acceleration allows, the escape
    # and the slow-down left the arm dithering on the set: nullspace made 0 % of the feasible jog
    # in its second (2.5 s to start), and the lost one was followed after 0.645-0.675 s; now
    # each after 0.215-0.270 s, the tip 3-8 mm behind for the joints' ramp from rest
    arm, found = cases('iiwa14')
    row = measure(arm, found[case], settings(arm, policy), policy)
    assert_followed_to_the_end_within(row, 0.3)
    assert row.position_error < 10.0, row


def test_a_ur_class_arm_crosses_its_wrist_singularity_under_an_acceleration_limit():
    # the exact rotation under time scaling: with the slow-down planned at the full limits the
    # arm lost 2.23 s and left the tip 9.2 mm off its point; within what the joints can reach,
    # 0.84 s and 0.17 mm
    arm, found = cases('ur5e')
    row = measure(arm, found['rotation exact'], settings(arm, 'scaled'), 'scaled')
    assert row.outcome == 'arrived' and row.time_lost < 1.0, row
    assert row.position_error < 1.0, row


@pytest.mark.parametrize('robot', ['ur5e', 'kr6'])
@pytest.mark.parametrize('case', ['line near', 'rotation near'])
def test_a_near_miss_under_the_limit_is_on_time_with_the_tip_on_its_path(robot, case):
    # where no common factor meets the limit, every joint braked along its last direction held
    # the whole arm back: under tolerance the UR5e-class near misses were 0.685 and 0.365 s
    # late, the tip 14.9 and 11.3 mm off, the KR 6's 0.875 and 0.495 s; now the rates within
    # the limit whose task rates are nearest the wanted ones', on the QP's steps too: the
    # wrist's spin braked, the rest going on, the tool lagging within its 3 deg
    arm, found = cases(robot)
    policy = settings(arm, 'tolerance', math.radians(3.0))
    row = measure(arm, found[case], policy, 'tolerance')
    assert row.outcome == 'arrived' and row.time_lost <= 0.05, row
    assert row.position_error < 0.5 and row.orientation_error <= 3.0, row


def test_a_ur_class_arms_jog_out_of_its_wrist_singularity_gets_going_under_the_limit():
    # braked along their last direction, the wrist joints' speed from the turn off the set held
    # the jog at 31 % at the end of its second, 28.6 mm behind
    arm, found = cases('ur5e')
    row = measure(arm, found['wrist lost'], settings(arm, 'tolerance', math.radians(3.0)),
                  'tolerance')
    assert row.outcome.startswith('followed after 0.'), row.outcome
    assert '% at the end' not in row.outcome and row.position_error < 15.0, row


@pytest.mark.parametrize('robot, case', [
    ('ur5e', 'wrist lost'), ('kr6', 'wrist lost'), ('kr6', 'start lost')])
def test_a_6_joint_arm_climbs_off_its_wrist_singularity_under_scaled_and_the_limit(robot, case):
    # the escape's first step reached a few thousandths of a radian off the set, where the
    # time-scaled inverse spins the wrist's aligned joints against each other and never leaves
    # it: 0-1 % of the jog made, and from the KR 6's all-zero pose A4 wound to its stop and the
    # arm ended moving against the command (-47 %). Now the joints climb off the set at what
    # they can reach: each jog followed after 0.37-0.46 s, to its end
    arm, found = cases(robot)
    row = measure(arm, found[case], settings(arm, 'scaled'), 'scaled')
    assert_followed_to_the_end_within(row, 0.5)
    assert row.position_error < 20.0 and row.orientation_error < 2.5, row


@pytest.mark.parametrize('case', ['wrist lost', 'start lost'])
def test_the_kr6s_wrist_turn_under_tolerance_and_the_limit_is_braked_in_time(case):
    # the answer, planned at the full rate limits, spun A4 and A6 until the turn was done, and
    # the limit then took a further 1.1 rad to stop them: from the all-zero pose A4 went on to
    # 2.4 rad against the 1.4 the turn needs, and the jogs were made at 80 % and 74 % at the
    # end of their second, the tool 5.1 and 2.7 deg behind. Braked where the turn would have to
    # come back from its stopping distance, each is followed after 0.41 s at most, to its end
    arm, found = cases('kr6')
    row = measure(arm, found[case], settings(arm, 'tolerance', math.radians(3.0)), 'tolerance')
    assert_followed_to_the_end_within(row, 0.45)
    assert row.position_error < 20.0 and row.orientation_error < 2.5, row


def test_a_ur_class_wrists_turn_from_the_set_is_braked_past_the_band_too():
    # a UR5e-class wrist's turn goes on past the crossing band, where its overshoot was left
    # unbraked: seed 2's second random lost jog was made at 82 % at the end of its second, 4 of
    # seeds 1-3's twelve below 90 %. A turn that began at rest on the set is braked in time
    # wherever it goes, for that command; now both of seed 2's first two jogs to their end
    from wrist_singularity.tools.arm_random_paths import run_jogs
    scaled, tolerance = run_jogs('ur5e', [2], count=2, servo=False, max_joint_accel=ACCEL)
    assert tolerance.followed == tolerance.to_the_end == tolerance.jogs == 2, tolerance
    assert tolerance.latest < 0.45 and tolerance.tip < 15.0, tolerance


@pytest.mark.parametrize('robot, off_the_set', [('kr6', -0.001), ('ur5e', 0.001)])
def test_a_lost_jog_from_rest_near_the_set_leaves_it_on_its_own_side(robot, off_the_set):
    # 0.001 rad off the set, at rest, under the limit: the first step's ramp made a crossing
    # of a creep toward the set, kept while the tool lagged, and on the KR 6 the QP's tracking
    # carried A5 across the set, where the turn had to undo itself. Seed 1's four jogs: 0 of
    # the KR 6's and 2 of the UR5e-class arm's to their end, the tool up to 5.3 and 5.8 deg
    # off the jog's own pose. A jog that began at rest in the band now keeps no crossing and
    # leaves the set on the side it is on
    from wrist_singularity.tools.arm_random_paths import run_jogs
    _, tolerance = run_jogs(robot, [1], count=4, servo=False, max_joint_accel=ACCEL,
                            off_the_set=off_the_set)
    assert tolerance.followed == tolerance.to_the_end == tolerance.jogs == 4, tolerance
    assert tolerance.tip < 25.0 and tolerance.tool < 4.0, tolerance


def test_scaleds_lost_jog_from_rest_near_the_set_has_its_turn_braked_in_time():
    # under scaled the same jogs from 0.001 rad off a KR 6's set: the wrist's turn from rest,
    # planned at the full rate limits, overshot (on the first jog A4 turned 2.6 rad in the
    # second, 2.1 rad braked), and seed 1's first three jogs ended at -22 %, 34 % and 15 % of
    # the command, the tool up to 5.6 deg off. Braked in time as tolerance's turn from rest is,
    # all four reach their end
    from wrist_singularity.tools.arm_random_paths import run_jogs
    scaled, _ = run_jogs('kr6', [1], count=4, servo=False, max_joint_accel=ACCEL,
                         off_the_set=-0.001)
    assert scaled.followed == scaled.to_the_end == scaled.jogs == 4, scaled
    assert scaled.tool < 2.5, scaled


def test_a_zero_command_ramps_every_joint_down_together_within_the_limit():
    # the way out under the limit: the last rates braked along their own direction, all of
    # them reaching zero together, the tip slowing along the way it went
    arm, found = cases('ur5e')
    policy = settings(arm, 'tolerance', math.radians(3.0))
    case = found['line near']
    joints = np.array(case.start, dtype=float)
    twist = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    dt = 1.0 / RATE
    for _ in range(60):
        joints = joints + dt * np.array(policy.step(joints, twist, dt).joint_rates)
    last = np.array(policy.previous_rates)
    assert np.abs(last).max() > 0.1
    steps = 0
    while np.any(last):
        rates = np.array(policy.step(joints, np.zeros(6), dt).joint_rates)
        assert np.abs(rates - last).max() <= ACCEL * dt * (1.0 + 1e-9)
        # the same direction, shorter
        along = float(rates @ last)
        assert along >= (1.0 - 1e-9) * np.linalg.norm(rates) * np.linalg.norm(last)
        joints, last, steps = joints + dt * rates, rates, steps + 1
        assert steps <= math.ceil(max(arm.velocity_limits) / (ACCEL * dt)) + 1
