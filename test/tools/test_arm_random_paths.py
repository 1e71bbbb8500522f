"""The arm's random paths: drawn from the seed, through and near the wrist singularity."""

import math

import numpy as np
import pytest
from wrist_singularity.core.arm import Arm
from wrist_singularity.core.robots import robot_description
from wrist_singularity.tools.arm_random_paths import (main, MISS, random_paths, REFERENCES,
                                                      run_set, table)


def test_the_paths_are_the_seeds_and_pass_within_the_miss_of_the_singular_set():
    arm = Arm(robot_description('ur5e'))
    first = random_paths(arm, REFERENCES['ur5e'], 5, 4)
    again = random_paths(arm, REFERENCES['ur5e'], 5, 4)
    assert [path.case for path in first] == [path.case for path in again]
    assert all(np.array_equal(a.start, b.start) for a, b in zip(first, again))
    assert [path.case.split()[0] for path in first] == ['line', 'rotation'] * 2
    for path in first:
        miss = float(path.case.split('(')[1].split()[0])
        assert 0.0 <= math.radians(miss) <= MISS + 1e-9


def test_a_seven_joint_arms_paths_pass_its_wrist_singularity_within_the_miss():
    # the second-last joint turned alone finds no singular pose of a 7-joint arm, and its paths
    # passed 0.07-0.13 from the set under scaled on seed 1's first four; from the pose with A5
    # and A6 turned together (arm_compare.wrist_singular) they pass within 0.02
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.tools.arm_compare import measure
    arm = Arm(robot_description('iiwa14'))
    for path in random_paths(arm, REFERENCES['iiwa14'], 1, 4):
        row = measure(arm, path, make_policy('scaled', arm_settings(arm)), 'scaled')
        assert row.smallest < 0.03, (path.case, row.smallest)


def test_the_recommended_policy_is_on_time_where_scaled_is_late(tmp_path):
    scaled, tolerance = run_set('kr6', [1], count=2, servo=False)
    assert scaled.rule == 'scaled' and tolerance.rule.startswith('tolerance')
    assert tolerance.on_time == tolerance.paths == 2
    assert scaled.on_time < tolerance.on_time
    assert tolerance.tool <= 3.0 + 1e-3 and tolerance.tip < 1.0
    assert '| 6 joints, spherical wrist (KUKA KR) | scaled |' in table([scaled, tolerance])
    assert main(['--robots', 'ur5e_torch', '--seed', '2', '--count', '1', '--no-servo',
                 '--output', str(tmp_path)]) == 0
    assert 'pinv, free_axes rz | 1 of 1' in (tmp_path / 'arm_random_paths.md').read_text()


def test_a_wrist_entering_the_band_at_its_rate_limit_turns_around_and_is_on_time(monkeypatch):
    # seed 1's fourth UR5e path, a turn that misses the set by 1.6 deg: the exact answer's wrist
    # spin had wrist 1 at its rate limit as the arm entered the band; the crossing put the wrist
    # on the other branch, where it turned back 0.9 rad while the tip waited: 0.36 s late.
    # Going on turning around, it is on time with the tool within 0.82 deg
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.policies.tolerance import FOLDING, TolerancePolicy
    from wrist_singularity.tools.arm_compare import measure
    arm = Arm(robot_description('ur5e'))
    path = random_paths(arm, REFERENCES['ur5e'], 1)[3]
    assert path.case == 'rotation 4 (1.6 deg)'
    policy = make_policy('tolerance', arm_settings(arm, orientation_tolerance=math.radians(3)))
    states = []
    crossing_row = TolerancePolicy._crossing_row

    def watched(self, joints):
        row = crossing_row(self, joints)
        states.append(self._crossing)
        return row
    monkeypatch.setattr(TolerancePolicy, '_crossing_row', watched)
    row = measure(arm, path, policy, 'tolerance')
    assert FOLDING in states and not any(isinstance(state, tuple) for state in states)
    assert row.outcome == 'arrived' and row.time_lost <= 0.05, row
    assert row.position_error < 1.0 and row.orientation_error < 1.0, row


def test_a_wrist_joint_held_at_its_stop_does_not_stand_the_arm_still_for_good(monkeypatch):
    # seed 13's fourth KR 6 path, a turn missing the set by 1.9 deg: with the wrist's spin free
    # before the set, as when this was found, A4 reaches its -185 deg stop as the wrist passes.
    # The QP's answer had A4 -1e-9 rad/s past the stop (within the solver's accuracy), the
    # stops' common factor for that was 0, and the arm stood still there for the 6.8 s left
    # (halted: joint_a4 at its limit), as on seed 15's first path. With the crossing's rate
    # dropped past the set and nothing in its place, the QP chased the deviation back across
    # the set, A4 at its stop, and stood the arm still there too
    from wrist_singularity.core.arm_motion import run
    from wrist_singularity.core.policies import make_policy, tolerance as tolerance_module
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.tools.arm_compare import measure, RATE
    monkeypatch.setattr(tolerance_module, 'SPIN_WEIGHT', 0.0)
    arm = Arm(robot_description('kr6'))
    path = random_paths(arm, REFERENCES['kr6'], 13)[3]
    assert path.case == 'rotation 4 (1.9 deg)'
    tolerance = math.radians(3.0)
    result = run(arm, make_policy('tolerance', arm_settings(arm, orientation_tolerance=tolerance)),
                 path.start, path.motion, RATE)
    stop = arm.actuated[3].lower
    # it reaches the stop, and does not pass it
    assert stop - 1e-9 <= np.min(result.joints[:, 3]) <= stop + 1e-6
    row = measure(arm, path, make_policy('tolerance', arm_settings(
        arm, orientation_tolerance=tolerance)), 'tolerance')
    assert row.outcome == 'arrived' and row.time_lost <= 0.15, row
    assert row.position_error < 1.0 and row.orientation_error <= 3.0 + 1e-3, row
    assert row.peak_rate <= 1.0 + 1e-9


def _tolerance_row(robot, seed, index):
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.tools.arm_compare import measure
    arm = Arm(robot_description(robot))
    path = random_paths(arm, REFERENCES[robot], seed)[index]
    policy = make_policy('tolerance', arm_settings(arm, orientation_tolerance=math.radians(3)))
    return path, measure(arm, path, policy, 'tolerance')


def test_a_wrist_whose_lost_motion_is_half_the_elbows_is_still_the_wrist_and_passes_on_time():
    # seed 11's second UR5e path, a turn missing the set by 1.6 deg: 0.898-0.909 of the lost
    # joint motion lay in the wrist as it passed, under the 0.9 that was the wrist's test
    # alone; judged the elbow's, the passage was time scaling's, 0.09 s late
    path, row = _tolerance_row('ur5e', 11, 1)
    assert path.case == 'rotation 2 (1.6 deg)'
    assert row.outcome == 'arrived' and row.time_lost <= 0.05, row
    assert row.position_error < 1.0 and row.orientation_error <= 3.0 + 1e-3, row


def test_a_crossing_does_not_spin_the_wrist_before_the_set(monkeypatch):
    # seed 13's fifth UR5e path, a line missing the set by 1.8 deg: with the spin along the
    # lost direction free before the set, the wrist spun as the exact answer does, crossed,
    # and turned back on the other branch while the tip waited: 0.415 s late, the tool at 3 deg
    from wrist_singularity.core.policies import tolerance as tolerance_module
    path, row = _tolerance_row('ur5e', 13, 4)
    assert path.case == 'line 5 (1.8 deg)'
    assert row.outcome == 'arrived' and row.time_lost <= 0.05, row
    assert row.position_error < 1.0 and row.orientation_error < 3.0, row
    monkeypatch.setattr(tolerance_module, 'SPIN_WEIGHT', 0.0)
    _, free = _tolerance_row('ur5e', 13, 4)
    assert free.time_lost > 0.3, free


def test_past_the_set_the_crossing_lets_the_tools_deviation_come_back(monkeypatch):
    # seed 13's fourth KR 6 path, a turn missing the set by 1.9 deg: the wrist goes through
    # at the rate it entered the band with, the tool lagging 2.2 deg. With that rate kept on
    # to the band's end, the wrist stayed in the band, where the deviation cannot come back:
    # 0.070 s late, the tool 1.92 deg off at the path's end. Past the set the rate is now
    # free, and det J does not turn back toward the set
    from wrist_singularity.core.policies.tolerance import TolerancePolicy
    passage = []
    crossing_row = TolerancePolicy._crossing_row

    def watched(self, joints):
        row = crossing_row(self, joints)
        if row is not None:
            determinant = np.linalg.det(self.chain.task_jacobian(joints))
            passage.append((self._crossing[0] * determinant >= 0.0, row[2] is None))
        return row
    monkeypatch.setattr(TolerancePolicy, '_crossing_row', watched)
    path, row = _tolerance_row('kr6', 13, 3)
    assert path.case == 'rotation 4 (1.9 deg)'
    past = [through for through, _ in passage]
    crossed = past.index(True)
    # one crossing, no way back, and no rate kept past it
    assert not any(past[:crossed]) and all(past[crossed:])
    assert all(free == through for through, free in passage)
    assert row.outcome == 'arrived' and row.time_lost <= 0.05, row
    assert row.final_orientation_error < 0.1, row
    assert row.position_error < 1.0 and row.orientation_error <= 3.0 + 1e-3, row


@pytest.mark.parametrize('robot, seed, index, least',
                         [('kr6', 13, 3, 0.99), ('ur5e', 1, 6, 0.05)])
def test_a_command_reversed_just_past_the_set_is_followed_back(robot, seed, index, least):
    # past the set det J may not turn back toward it: a command reversed there (0.025 s after
    # det J changed sign) is still made, on the branch the wrist crossed to, and never stopped.
    # The UR5e's line is slowed for 0.28 s on its way back, to 0.065 of the command at the
    # least, the tool at its 3 deg (with the entering rate kept as the least rate past the
    # set it was not, but the KR 6's seed 4 first path ended with the tool 2.96 deg off)
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    arm = Arm(robot_description(robot))
    path = random_paths(arm, REFERENCES[robot], seed)[index]
    motion = path.motion
    policy = make_policy('tolerance', arm_settings(arm, orientation_tolerance=math.radians(3)))
    joints, dt = np.array(path.start, dtype=float), 0.005
    if hasattr(motion, 'axis'):  # a turn of the tool about a fixed point
        twist = np.concatenate([np.zeros(3), motion.axis * motion.speed])
    else:  # a line, the orientation fixed
        twist = np.concatenate([motion.direction * motion.speed, np.zeros(3)])
    entering_side = np.sign(np.linalg.det(arm.task_jacobian(joints)))
    crossed, made, scales = None, [], []
    for count in range(int(4.0 / dt)):
        if crossed is None and np.sign(np.linalg.det(arm.task_jacobian(joints))) != entering_side:
            crossed = count
        reversed_ = crossed is not None and count >= crossed + 5
        command = -twist if reversed_ else twist
        step = policy.step(joints, command, dt)
        if reversed_:
            moved = arm.jacobian(joints) @ np.array(step.joint_rates)
            made.append(float(moved @ command) / float(command @ command))
            scales.append(step.scale)
        joints = joints + dt * np.array(step.joint_rates)
    assert crossed is not None and len(made) > 200
    assert min(scales) > least
    assert np.mean(made) > 0.9 and min(made[-100:]) > 0.99


def test_the_7_joint_arms_late_holdout_path_is_slowed_only_where_the_limits_force_it():
    # seed 24's seventh iiwa path, a line missing the set by 1.5 deg, is the one of the holdout
    # seeds' 128 that nullspace with no tolerance is late on (docs/arm.md; on time with the
    # recommended 3 deg): inside the band's outer half at the nearest, and slowed only at steps
    # where no point of the line of exact answers is within the rate limits
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.limits import peak_ratio
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.policies.solution_line import least_peak, on_line, SolutionLine
    from wrist_singularity.tools.arm_compare import measure
    arm = Arm(robot_description('iiwa14'))
    path = random_paths(arm, REFERENCES['iiwa14'], 24)[6]
    assert path.case == 'line 7 (1.5 deg)'
    policy = make_policy('nullspace', arm_settings(arm))
    caps, band = policy.limits.caps, policy.settings.singular_band
    stepped, least_peaks = policy.step, []

    def step(joints, twist, dt):
        result = stepped(joints, twist, dt)
        if result.scale < 0.999:
            u, values, vt = arm.decomposition(joints)
            assert values[-1] >= 0.5 * band
            # the exact answers' line, unfiltered: the minimum-norm one and the null direction
            exact = vt[:len(values)].T @ ((u.T @ np.asarray(twist)) / values)
            line = SolutionLine(exact, vt[len(values)], float(values[-1]))
            least_peaks.append(peak_ratio(on_line(line, least_peak(line, caps)), caps))
        return result
    policy.step = step
    row = measure(arm, path, policy, 'nullspace')
    assert row.outcome == 'arrived' and 0.05 < row.time_lost <= 0.1, row
    assert row.smallest > 0.5 * band and row.peak_rate <= 1.0 + 1e-9, row
    # docs/arm.md: 40 steps slowed, at each no exact answer within the limits (the least peak
    # 1.02 to 5.74 times a joint's limit)
    assert 30 <= len(least_peaks) <= 45
    assert min(least_peaks) > 1.0


def test_another_orientation_tolerance_replaces_the_choices_own_where_it_sets_one():
    # the 7-joint recommendation measured with none, as docs/arm.md quotes it: nullspace alone
    from wrist_singularity.tools.arm_random_paths import KINDS, with_tolerance
    seven = with_tolerance(KINDS['iiwa14'][1], 0.0)
    assert (seven.policy, seven.setting, seven.settings) == (
        'nullspace', 'none', {'orientation_tolerance': 0.0})
    two = with_tolerance(KINDS['ur5e'][1], math.radians(2.0))
    assert two.setting == 'orientation_tolerance 2 deg'
    assert two.settings['orientation_tolerance'] == pytest.approx(math.radians(2.0))
    # the torch's choice sets none: it stays as it is, and so does every choice given None
    assert with_tolerance(KINDS['ur5e_torch'][1], 0.0) == KINDS['ur5e_torch'][1]
    assert with_tolerance(KINDS['iiwa14'][1], None) == KINDS['iiwa14'][1]


def test_the_jogs_are_the_seeds_from_exactly_singular_poses_in_the_direction_they_lost():
    from wrist_singularity.core.position_limits import PositionLimits
    from wrist_singularity.tools.arm_compare import jogs, SINGULAR
    from wrist_singularity.tools.arm_random_paths import random_jogs
    arm = Arm(robot_description('kr6'))
    first = random_jogs(arm, REFERENCES['kr6'], 5, 3)
    again = random_jogs(arm, REFERENCES['kr6'], 5, 3)
    assert [jog.case for jog in first] == ['jog 1', 'jog 2', 'jog 3']
    limits = PositionLimits(arm.position_limits, arm.joint_names)
    for jog, same in zip(first, again):
        assert np.array_equal(jog.start, same.start)
        assert np.array_equal(jog.motion.twist, same.motion.twist)
        assert arm.singular_values(jog.start)[-1] <= SINGULAR
        assert limits.outside(jog.start) is None
        # compare's own lost jog at that pose, in one sense or the other
        lost = jogs(arm, jog.start)[0][1]
        assert np.allclose(np.abs(jog.motion.twist), np.abs(lost), atol=1e-12)
    assert len({tuple(np.round(jog.start, 6)) for jog in first}) == 3


def test_a_jog_that_leaves_the_reach_is_drawn_again():
    # on the iiwa, two of seeds 1-3's first twelve jogs stretched the arm past its reach: every
    # rule stopped them beyond the reach, 25-27 mm short; a path that does is drawn again too
    from wrist_singularity.core.arm_motion import walk_to
    from wrist_singularity.tools.arm_random_paths import random_jogs
    arm = Arm(robot_description('iiwa14'))
    for jog in random_jogs(arm, REFERENCES['iiwa14'], 1):
        end = jog.motion.moved(*arm.pose(jog.start), jog.motion.duration)
        assert walk_to(arm, jog.start, *end) is not None, jog.case


def test_the_recommended_policy_follows_the_jogs_out_of_the_singularity(tmp_path):
    from wrist_singularity.tools.arm_random_paths import jog_table, run_jogs
    scaled, tolerance = run_jogs('kr6', [1], count=2, servo=False)
    assert scaled.rule == 'scaled' and tolerance.rule.startswith('tolerance')
    assert tolerance.followed == tolerance.to_the_end == tolerance.jogs == 2
    # the singular-starts goal: followed within 1 s, the tip within 5 mm, the tool within 2 deg
    assert tolerance.latest < 1.0 and tolerance.tip < 5.0 and tolerance.tool < 2.0
    assert tolerance.peak <= 1.0 + 1e-9
    assert '| 6 joints, spherical wrist (KUKA KR) | scaled | 2 of 2 |' in jog_table([scaled])
    assert main(['--jogs', '--robots', 'kr6', '--seed', '1', '--count', '1', '--no-servo',
                 '--max-joint-accel', '10', '--output', str(tmp_path)]) == 0
    written = (tmp_path / 'arm_random_jogs.md').read_text()
    assert 'tolerance, orientation_tolerance 3 deg | 1 of 1 | 1 of 1 |' in written


def test_a_jog_off_the_set_starts_that_far_off_it_with_the_same_command():
    # a robot at rest near its wrist singularity, not on it: the start's second-last joint
    # turned by the offset, the jog the one the pose on the set lost
    from wrist_singularity.tools import arm_random_paths
    runs = []
    original = arm_random_paths.run

    def recorded(arm, rule, start, motion, rate):
        runs.append((np.array(start), np.array(motion.twist)))
        return original(arm, rule, start, motion, rate)

    arm = Arm(robot_description('kr6'))
    on_the_set = arm_random_paths.random_jogs(arm, REFERENCES['kr6'], 1, 1)[0]
    arm_random_paths.run = recorded
    try:
        arm_random_paths.run_jogs('kr6', [1], count=1, servo=False, off_the_set=-0.001)
    finally:
        arm_random_paths.run = original
    for start, twist in runs:
        assert np.allclose(start - on_the_set.start, [0, 0, 0, 0, -0.001, 0], atol=1e-15)
        assert np.array_equal(twist, on_the_set.motion.twist)
        assert arm.singular_values(start)[-1] > 1e-4
