"""The arm from its URDF: the shipped robots against their sources, refusals, the policies."""

import math
import subprocess
import sys

from arm_cases import elbow_straight, near_miss
import numpy as np
import pytest
from wrist_singularity.core.arm import Arm, DescriptionError, rotation_error
from wrist_singularity.core.arm_motion import ConstantTwist, least_time, run
from wrist_singularity.core.policies import make_policy
from wrist_singularity.core.policies.nullspace import (
    BOTH_SIDES, exact_steering_slope, steering_measures)
from wrist_singularity.core.policies.settings import arm_settings
from wrist_singularity.core.position_limits import PositionLimits
from wrist_singularity.core.robots import robot_description, ROBOTS

UR5E_A = (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)
UR5E_D = (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
UR5E_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
"""Universal Robots' published DH parameters of the UR5e."""


def dh_pose(joints):
    transform = np.eye(4)
    for theta, a, d, alpha in zip(joints, UR5E_A, UR5E_D, UR5E_ALPHA):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        transform = transform @ np.array([[ct, -st * ca, st * sa, a * ct],
                                          [st, ct * ca, -ct * sa, a * st],
                                          [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])
    return transform[:3, 3], transform[:3, :3]


def test_ur5e_class_is_the_published_dh_chain(arms):
    arm = arms['ur5e']
    assert arm.joint_names == ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
                               'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint')
    assert arm.velocity_limits == pytest.approx([math.pi] * 6)
    for joints in np.random.default_rng(7).uniform(-math.pi, math.pi, (20, 6)):
        position, rotation = arm.pose(joints)
        expected_position, expected_rotation = dh_pose(joints)
        assert position == pytest.approx(expected_position, abs=1e-12)
        assert rotation == pytest.approx(expected_rotation, abs=1e-12)


def test_kr6_and_iiwa_classes_at_zero_are_their_published_lengths(arms):
    # KR 6 R900: A2 0.025 out, A3 0.455, A5 0.420, flange 0.080; 0.400 + 0.035 up
    assert arms['kr6'].pose(np.zeros(6))[0] == pytest.approx([0.98, 0.0, 0.435], abs=1e-12)
    assert arms['kr6'].velocity_limits == pytest.approx(
        [math.radians(rate) for rate in (360, 300, 360, 381, 388, 615)])
    # iiwa 14 R820: 0.36 + 0.42 + 0.40 + 0.126 straight up
    assert arms['iiwa14'].pose(np.zeros(7))[0] == pytest.approx([0.0, 0.0, 1.306], abs=1e-12)
    assert len(arms['iiwa14'].joint_names) == 7


@pytest.mark.parametrize('name', list(ROBOTS))
def test_jacobian_is_the_derivative_of_the_pose(arms, name):
    arm = arms[name]
    joints = np.random.default_rng(3).uniform(-1.0, 1.0, len(arm.joint_names))
    jacobian = arm.task_jacobian(joints)
    position, rotation = arm.pose(joints)
    step = 1e-7
    for index in range(len(joints)):
        moved = joints.copy()
        moved[index] += step
        new_position, new_rotation = arm.pose(moved)
        assert (new_position - position) / step == pytest.approx(jacobian[:3, index], abs=1e-5)
        assert rotation_error(new_rotation, rotation) / step == pytest.approx(
            jacobian[3:, index], abs=1e-5)


def test_the_singular_poses_the_robots_are_known_for(arms):
    # every shipped robot's all-zero pose is singular; a UR5e's wrist at wrist 2 = 0 too
    for arm in arms.values():
        assert arm.margin(np.zeros(len(arm.joint_names))) < 1e-9
    assert arms['ur5e'].margin([0.3, -1.3, 1.6, -1.9, 0.0, 0.4]) < 1e-9
    assert arms['ur5e'].margin([0.3, -1.3, 1.6, -1.9, 0.5, 0.4]) > 0.1


def chain(joints, links=('base_link', 'a', 'tool0')):
    text = '<robot name="test">' + ''.join(f'<link name="{link}"/>' for link in links)
    return text + joints + '</robot>'


def joint(name, parent, child, kind='revolute', limit='lower="-1" upper="1" velocity="2"',
          extra=''):
    limit_element = f'<limit {limit} effort="1"/>' if limit is not None else ''
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><axis xyz="0 0 1"/>{limit_element}{extra}</joint>')


TWO = joint('j1', 'base_link', 'a') + joint('j2', 'a', 'tool0')

REFUSED = {
    'not xml': ('<robot><link', 'base_link', 'tool0', 'not XML'),
    'not a robot': ('<model/>', 'base_link', 'tool0', 'not <robot>'),
    'no base': (chain(TWO), 'world', 'tool0', "base link 'world' is not in"),
    'no tip': (chain(TWO), 'base_link', 'flange', "tip link 'flange' is not in"),
    'tip above base': (chain(TWO), 'tool0', 'base_link', 'is not below base link'),
    'floating': (chain(joint('j1', 'base_link', 'a', 'floating', None)
                       + joint('j2', 'a', 'tool0')), 'base_link', 'tool0', 'is floating'),
    'planar': (chain(joint('j1', 'base_link', 'a', 'planar', None)
                     + joint('j2', 'a', 'tool0')), 'base_link', 'tool0', 'is planar'),
    'no movable joint': (chain(joint('j1', 'base_link', 'a', 'fixed', None)
                               + joint('j2', 'a', 'tool0', 'fixed', None)),
                         'base_link', 'tool0', 'no movable joint'),
    'velocity 0': (chain(joint('j1', 'base_link', 'a', limit='lower="-1" upper="1" velocity="0"')
                         + joint('j2', 'a', 'tool0')), 'base_link', 'tool0',
                   "'j1' needs a velocity limit above 0"),
    'velocity missing': (chain(joint('j1', 'base_link', 'a', limit='lower="-1" upper="1"')
                               + joint('j2', 'a', 'tool0')), 'base_link', 'tool0',
                         'it has none'),
    'no position limits': (chain(joint('j1', 'base_link', 'a', limit='velocity="1"')
                                 + joint('j2', 'a', 'tool0')), 'base_link', 'tool0',
                           'needs a lower position limit below its upper'),
}


@pytest.mark.parametrize('case', list(REFUSED))
def test_bad_descriptions_are_refused_with_the_reason(case):
    description, base, tip, reason = REFUSED[case]
    with pytest.raises(DescriptionError, match=reason.replace('(', r'\(')):
        Arm(description, base, tip)


def test_fixed_joints_fold_in_and_mimic_joints_follow():
    description = chain(joint('j1', 'base_link', 'a')
                        + joint('j2', 'a', 'b', extra='<mimic joint="j1" multiplier="2"/>')
                        + joint('flange', 'b', 'tool0', 'fixed', None),
                        ('base_link', 'a', 'b', 'tool0'))
    arm = Arm(description)
    assert arm.joint_names == ('j1',)
    # both joints turn about z at the origin: the tip turns at 3 times j1's rate
    assert arm.task_jacobian([0.2])[:, 0] == pytest.approx([0, 0, 0, 0, 0, 3.0])
    assert rotation_error(arm.pose([0.2])[1], np.eye(3)) == pytest.approx([0, 0, 0.6])


def test_a_continuous_joint_has_no_stops():
    description = chain(joint('j1', 'base_link', 'a', 'continuous', 'velocity="1"')
                        + joint('j2', 'a', 'tool0'))
    arm = Arm(description)
    assert arm.position_limits == pytest.approx((-math.pi, math.pi, -1.0, 1.0))
    assert rotation_error(arm.pose([3.0, 0.0])[1], np.eye(3)) == pytest.approx([0, 0, 3.0])


def test_a_range_wider_than_a_turn_has_stops():
    # a UR's +-2 pi: stops at both ends; exactly one turn: continuous, as before
    limits = PositionLimits((-2 * math.pi, 2 * math.pi, -math.pi, math.pi), ('a', 'b'))
    assert limits.continuous.tolist() == [False, True]
    assert limits.outside([6.5, 0.0]) == 0


def offset_joint(name, parent, child, origin, axis, kind='revolute', extra=''):
    bounds = '' if kind == 'continuous' else 'lower="-2" upper="2" '
    limit = f'<limit {bounds}velocity="2" effort="1"/>'
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{origin}" rpy="0.3 -0.2 0.1"/>'
            f'<axis xyz="{axis}"/>{limit}{extra}</joint>')


SKEWED = chain(
    '<joint name="mount" type="fixed"><parent link="world"/><child link="base_link"/>'
    '<origin xyz="0.1 0 0.5" rpy="0.4 0.2 -0.3"/></joint>'
    + offset_joint('j1', 'base_link', 'a', '0 0 0.2', '0 0 1', 'continuous')
    + offset_joint('j2', 'a', 'b', '0.3 0 0', '0 1 0')
    + offset_joint('j3', 'b', 'c', '0 0.25 0.1', '1 0 0',
                   extra='<mimic joint="j2" multiplier="-0.5"/>')
    + offset_joint('j4', 'c', 'd', '0.2 0.1 0', '0 0.6 0.8')
    + offset_joint('j5', 'd', 'tool0', '0 0 0.15', '1 0 0'),
    ('world', 'base_link', 'a', 'b', 'c', 'd', 'tool0'))
"""A chain with a rotated mount, a continuous joint, a mimic joint and offsets everywhere."""

DERIVATIVE_ARMS = {
    **{name: (name, ()) for name in ROBOTS},
    'torch, rz free': ('ur5e_torch', ('rz',)),
    'ur5e, rx and ry free': ('ur5e', ('rx', 'ry')),
    'skewed chain': (None, ()),
    'skewed chain, ry free': (None, ('ry',)),
}


@pytest.mark.parametrize('case', list(DERIVATIVE_ARMS))
def test_a_pose_read_from_its_jacobians_placement_is_the_forward_kinematics(case):
    # the tolerance asks for the pose of each step's Jacobian: the tip's placement that
    # pinocchio's Jacobian computed on its way serves it, on a rotated mount, a continuous and
    # a mimic joint as on the shipped arms
    name, free = DERIVATIVE_ARMS[case]
    build = ((lambda: Arm(SKEWED, free_axes=free)) if name is None else (
        lambda: Arm(robot_description(name), ROBOTS[name].base_link, ROBOTS[name].tip_link,
                    free)))
    reading, fresh = build(), build()
    rng = np.random.default_rng(6)
    reading.pose(np.zeros(len(reading.joint_names)))
    for _ in range(5):
        joints = rng.uniform(-1.0, 1.0, len(reading.joint_names))
        reading.jacobian(joints)
        assert reading._recent[joints.tobytes()][4] is not None
        for read, computed in zip(reading.pose(joints), fresh.pose(joints)):
            np.testing.assert_allclose(read, computed, rtol=0.0, atol=1e-15)


@pytest.mark.parametrize('case', list(DERIVATIVE_ARMS))
def test_the_decomposition_is_the_task_jacobians_svd_on_and_off_the_singular_set(case):
    # Eigen's Jacobi SVD in place of LAPACK's: the same singular values, a decomposition that
    # gives the Jacobian back, orthonormal vectors and (on a redundant chain) a null row the
    # Jacobian sends to zero, at random poses and at the all-zero one (singular on the shipped
    # arms); a chain shorter than its task is singular everywhere
    name, free = DERIVATIVE_ARMS[case]
    arm = Arm(SKEWED, free_axes=free) if name is None else Arm(
        robot_description(name), ROBOTS[name].base_link, ROBOTS[name].tip_link, free)
    count = len(arm.joint_names)
    rng = np.random.default_rng(11)
    for joints in [np.zeros(count)] + list(rng.uniform(-1.5, 1.5, (4, count))):
        jacobian = arm.task_jacobian(joints)
        u, values, vt = arm.decomposition(joints)
        rows = len(values)
        assert rows == min(jacobian.shape)
        np.testing.assert_allclose(values, np.linalg.svd(jacobian, compute_uv=False),
                                   rtol=0.0, atol=1e-14)
        assert list(values) == sorted(values, reverse=True)
        np.testing.assert_allclose((u[:, :rows] * values) @ vt[:rows], jacobian, atol=1e-14)
        np.testing.assert_allclose(u.T @ u, np.eye(len(u)), atol=1e-14)
        np.testing.assert_allclose(vt @ vt.T, np.eye(count), atol=1e-14)
        assert np.abs(jacobian @ vt[rows:].T).max(initial=0.0) < 1e-14
        assert arm.margin(joints) == (values[-1] if rows == arm.task_size else 0.0)


def test_a_decomposition_of_a_matrix_that_is_not_finite_is_an_error_and_leaves_none_behind():
    # Eigen's SVD, given a NaN, answered with the last matrix's singular values and went on
    # reporting the bad input for every matrix after it
    from wrist_singularity.core.arm import Decomposer
    decomposer = Decomposer()
    rng = np.random.default_rng(12)
    before, after = rng.normal(size=(6, 7)), rng.normal(size=(6, 7))
    decomposer.values(before)
    decomposer.decomposition(before)
    for bad in (math.nan, math.inf):
        matrix = after.copy()
        matrix[2, 3] = bad
        with pytest.raises(np.linalg.LinAlgError):
            decomposer.values(matrix)
        with pytest.raises(np.linalg.LinAlgError):
            decomposer.decomposition(matrix)
        expected = np.linalg.svd(after, compute_uv=False)
        np.testing.assert_allclose(decomposer.values(after), expected, atol=1e-14)
        np.testing.assert_allclose(decomposer.decomposition(after)[1], expected, atol=1e-14)
        assert decomposer._values_only.info() == decomposer._success


@pytest.mark.parametrize('case', list(DERIVATIVE_ARMS))
def test_the_task_jacobians_derivative_is_its_difference_quotient(case):
    name, free = DERIVATIVE_ARMS[case]
    if name is None:
        arm = Arm(SKEWED, free_axes=free)
    else:
        robot = ROBOTS[name]
        arm = Arm(robot_description(name), robot.base_link, robot.tip_link, free)
    rng = np.random.default_rng(5)
    for _ in range(3):
        joints = rng.uniform(-1.0, 1.0, len(arm.joint_names))
        direction = rng.normal(size=len(joints))
        step = 1e-6
        ahead = arm.task_jacobian(joints + step * direction).copy()
        behind = arm.task_jacobian(joints - step * direction).copy()
        # its own pinocchio calls, after another pose's: nothing carried over between them
        derivative = arm.task_jacobian_derivative(joints, direction)
        assert derivative.shape == ahead.shape
        np.testing.assert_allclose(derivative, (ahead - behind) / (2.0 * step), atol=1e-8)
        assert np.abs(derivative).max() > 0.01


def test_the_wrist_never_imports_pinocchio():
    code = ('import sys\n'
            'from wrist_singularity.core.policies import make_policy, PolicySettings\n'
            "policy = make_policy('scaled', PolicySettings())\n"
            'policy.step([0.1, 0.2, 0.3, 0.0], [0.1, 0, 0], 0.01)\n'
            "print('pinocchio' in sys.modules)\n")
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60)
    assert result.stdout.strip() == 'False', result.stderr


def test_wrist_policies_are_refused_on_an_arm_with_the_choice(arms):
    with pytest.raises(ValueError, match='on an arm choose one of: raw, scaled, dls, tolerance$'):
        make_policy('gradient', arm_settings(arms['ur5e']))
    with pytest.raises(ValueError,
                       match='choose one of: raw, scaled, pinv, nullspace, dls, tolerance$'):
        make_policy('redundant', arm_settings(arms['iiwa14']))


def test_joint_rate_limits_only_lower_the_urdf_ones(arms):
    settings = arm_settings(arms['ur5e'], joint_rate_limits=(1.0, 10.0))
    assert settings.joint_rate_limits == pytest.approx((1.0,) + (math.pi,) * 5)


def test_scaled_keeps_the_path_past_a_near_miss_and_pays_only_the_time_it_must(arms):
    arm = arms['ur5e']
    start, line = near_miss(arm)
    raw = run(arm, make_policy('raw', arm_settings(arm)), start, line)
    ratios = np.max(np.abs(raw.rates) / np.array(arm.velocity_limits), axis=1)
    assert ratios.max() > 1.5, 'the near miss should ask more than the limits give'
    # the pointwise slow-down of the exact path: the least time the limits allow
    least = least_time(arm, start, line) - line.duration
    assert 0.4 < least < 0.5
    scaled = run(arm, make_policy('scaled', arm_settings(arm)), start, line)
    assert scaled.arrival is not None
    assert scaled.arrival - line.duration <= 1.1 * least + 1.0 / 200.0
    assert scaled.arrival - line.duration >= 0.9 * least
    assert np.max(scaled.position_error) < 1e-3
    assert math.degrees(np.max(scaled.orientation_error)) < 0.1
    peak = np.max(np.abs(scaled.rates) / np.array(arm.velocity_limits))
    assert peak <= 1.0 + 1e-9


@pytest.mark.parametrize('policy', ['raw', 'scaled', 'dls'])
def test_reaching_further_from_a_straight_elbow_stops_and_never_spins(arms, policy):
    arm = arms['ur5e']
    joints, outward = elbow_straight(arm)
    result = run(arm, make_policy(policy, arm_settings(arm)), joints,
                 ConstantTwist(np.concatenate((outward, np.zeros(3))), 1.0))
    # before the reach was judged, the escape bent the elbow and the policies turned the
    # joints at up to 2.5 times their limits, pulling the tip back in
    peak = np.max(np.abs(result.rates) / np.array(arm.velocity_limits))
    assert peak < 0.02
    moved = arm.pose(result.joints[-1])[0] - arm.pose(joints)[0]
    assert abs(float(moved @ outward)) / 0.1 < 1e-3


@pytest.mark.parametrize('robot, case', [('ur5e', 'line near'), ('kr6', 'line near'),
                                         ('kr6', 'rotation exact')])
@pytest.mark.parametrize('policy', ['raw', 'scaled', 'dls', 'tolerance'])
def test_a_wrist_passage_is_never_said_beyond_the_reach(arms, robot, case, policy):
    # near the set the second-order test, taken at the pose, read the slope of the wrist's
    # smallest singular value along its lost direction (0.008 or less per rad) as an edge of
    # the reach: raw and dls said beyond_reach at 35 and 51 steps of the UR5e's line near miss,
    # the diagnostics with them, and left the escape out there
    from wrist_singularity.tools.arm_compare import RATE, REFERENCES, scenarios
    arm = arms[robot]
    passage = next(scenario for scenario in scenarios(arm, REFERENCES[robot])
                   if scenario.case == case)
    chosen = make_policy(policy, arm_settings(arm, orientation_tolerance=math.radians(3.0)))
    said = []
    step = chosen.step

    def watched(joints, task_rates, dt):
        answer = step(joints, task_rates, dt)
        said.append(answer.beyond_reach)
        return answer

    chosen.step = watched
    run(arm, chosen, passage.start, passage.motion, RATE)
    assert len(said) > 300 and not any(said), sum(said)


@pytest.mark.parametrize('robot, policy', [('ur5e', 'raw'), ('ur5e', 'scaled'), ('ur5e', 'dls'),
                                           ('ur5e', 'tolerance'), ('kr6', 'scaled'),
                                           ('iiwa14', 'pinv'), ('iiwa14', 'nullspace')])
def test_reaching_out_from_a_straight_elbow_stops_the_arm_and_says_why(arms, robot, policy):
    from wrist_singularity.tools.arm_compare import REFERENCES, scenarios
    arm = arms[robot]
    reach = next(case for case in scenarios(arm, REFERENCES[robot]) if case.case == 'elbow reach')
    joints, twist = reach.start, reach.motion.twist
    chosen = make_policy(policy, arm_settings(arm, orientation_tolerance=math.radians(3.0)))
    steps = []
    for _ in range(20):
        steps.append(chosen.step(joints, twist, 0.005))
    # before a command mostly beyond the reach stopped the arm, the part within it moved the
    # joints in a five-step cycle at up to 1 % of their limits, and the tool turned 0.18 deg
    # in a second: creeping along the edge, neither the command nor still
    assert all(np.all(np.array(step.joint_rates) == 0.0) for step in steps)
    assert all(step.beyond_reach for step in steps)
    # the plant moves: the same from wherever the last step left it
    result = run(arm, make_policy(policy, arm_settings(arm)), joints, ConstantTwist(twist, 0.5))
    assert float(np.max(np.abs(result.joints - joints))) == 0.0


@pytest.mark.parametrize('policy', ['raw', 'scaled', 'dls', 'tolerance'])
def test_a_command_the_pose_can_make_after_a_stop_beyond_the_reach_is_not_said_beyond_it(
        arms, policy):
    # the flag is the step's own: after the stop, scaled and tolerance took the next command's
    # exact answer without the solver's escape and went on reporting beyond_reach (the
    # controller's diagnostics with it) while the arm moved
    from wrist_singularity.tools.arm_compare import REFERENCES, scenarios
    arm = arms['ur5e']
    reach = next(case for case in scenarios(arm, REFERENCES['ur5e']) if case.case == 'elbow reach')
    chosen = make_policy(policy, arm_settings(arm, orientation_tolerance=math.radians(3.0)))
    assert chosen.step(reach.start, reach.motion.twist, 0.005).beyond_reach
    within = 0.1 * np.linalg.svd(arm.task_jacobian(reach.start))[0][:, 0]
    moving = chosen.step(reach.start, within, 0.005)
    assert moving.scale == 1.0 and max(map(abs, moving.joint_rates)) > 0.01, moving
    assert not moving.beyond_reach, moving


@pytest.mark.parametrize('robot, policy', [('ur5e', 'scaled'), ('ur5e', 'tolerance'),
                                           ('iiwa14', 'nullspace')])
def test_reaching_out_until_the_arm_is_stretched_ends_stopped(arms, robot, policy):
    from wrist_singularity.tools.arm_compare import REFERENCES, scenarios
    arm = arms[robot]
    reach = next(case for case in scenarios(arm, REFERENCES[robot]) if case.case == 'elbow reach')
    start = reach.start.copy()
    start[2 if len(start) == 6 else 3] += math.radians(5.0)   # the elbow bent 5 deg
    chosen = make_policy(policy, arm_settings(arm, orientation_tolerance=math.radians(3.0)))
    result = run(arm, chosen, start, ConstantTwist(reach.motion.twist, 3.0))
    # the tip goes out to the edge of the workspace and the arm stops there, saying why; before,
    # it crept along the edge at up to 1 % of the joints' limits
    assert np.all(result.rates[-100:] == 0.0)
    last = chosen.step(result.joints[-1], reach.motion.twist, 0.005)
    assert last.beyond_reach and np.all(np.array(last.joint_rates) == 0.0)
    assert np.max(np.abs(result.rates) / np.array(arm.velocity_limits)) <= 1.0 + 1e-9


def test_damped_least_squares_is_not_stopped_near_a_wrist_singularity_for_the_reach(arms):
    arm = arms['ur5e']
    start, line = near_miss(arm)
    result = run(arm, make_policy('dls', arm_settings(arm)), start, line)
    # the damping drops much of the command near the wrist's singular set, which the reach's
    # test takes for a command beyond it: stopping there (on the set's band, not on the set)
    # halted the arm 0.2 s in
    assert result.arrival is not None
    assert result.arrival - line.duration < 0.2


@pytest.mark.parametrize('policy', ['raw', 'scaled', 'dls'])
def test_retracting_from_a_straight_elbow_follows_at_once(arms, policy):
    arm = arms['ur5e']
    joints, outward = elbow_straight(arm)
    twist = np.concatenate((-outward, np.zeros(3)))
    result = run(arm, make_policy(policy, arm_settings(arm)), joints, ConstantTwist(twist, 0.5))
    made = result.twist_out @ twist / float(twist @ twist)
    assert np.all(made[int(0.1 * 200):] >= 0.9)


@pytest.mark.parametrize('policy', ['raw', 'scaled', 'dls'])
def test_a_feasible_jog_from_the_all_zero_pose_is_followed_at_once(arms, policy):
    arm = arms['ur5e']
    zero = np.zeros(6)
    u, values, _ = np.linalg.svd(arm.task_jacobian(zero))
    # the first left singular vector: in the range, whatever the pose lost
    twist = 0.1 * u[:, 0]
    result = run(arm, make_policy(policy, arm_settings(arm)), zero, ConstantTwist(twist, 0.2))
    made = result.twist_out @ twist / float(twist @ twist)
    # before SLIGHT_LOSS, scaled went at LEAVING_SCALE (2 %) from the second step: moving, the
    # constant command gains a few millionths along the turning lost direction.  (Later, off
    # the set, it slows for that part as time scaling must: docs/arm.md.)
    assert np.all(made >= 0.9)


@pytest.mark.parametrize('policy', ['raw', 'scaled', 'dls', 'tolerance'])
def test_the_all_zero_poses_lost_roll_stops_the_arm_and_says_why(arms, policy):
    # a UR at all zeros is stretched with its wrist in line: the lost direction is a roll of
    # the tool about the arm's own line, which no motion of the joints along the set regains.
    # The arm held still there (rates of 1e-15 rad/s) while the step reported 2 % of the
    # command made and no reason, where a command beyond the reach says so
    arm = arms['ur5e']
    zero = np.zeros(6)
    u, values, _ = np.linalg.svd(arm.task_jacobian(zero))
    assert values[-1] < 1e-15 and values[-2] > 0.05  # one value lost
    twist = -0.1 * u[:, -1]
    chosen = make_policy(policy, arm_settings(arm, orientation_tolerance=math.radians(3.0)))
    for _ in range(5):
        step = chosen.step(zero, twist, 0.005)
        assert step.beyond_reach and step.scale == 0.0, step
        assert np.all(np.array(step.joint_rates) == 0.0), step
    # a command the pose can make moves at once after it
    made = chosen.step(zero, 0.1 * u[:, 0], 0.005)
    assert not made.beyond_reach and made.scale > 0.9


def test_the_null_space_policies_run_on_a_seven_joint_arm_only(arms):
    with pytest.raises(ValueError, match='6 joints for 6 task components: it needs exactly 7'):
        make_policy('nullspace', arm_settings(arms['ur5e']))
    arm = arms['iiwa14']
    joints = np.array([0.3, 0.6, 0.2, -1.0, 0.3, 0.9, 0.2])
    twist = np.array([0.05, -0.02, 0.03, 0.0, 0.1, 0.0])
    pinv = make_policy('pinv', arm_settings(arm)).step(joints, twist, 0.005).joint_rates
    steered = make_policy('nullspace', arm_settings(arm)).step(joints, twist, 0.005).joint_rates
    # both make the twist exactly; the null-space one differs from the minimum-norm one by
    # a motion in the Jacobian's null space that raises det(J J^T)
    assert arm.twist(joints, pinv) == pytest.approx(twist, abs=1e-9)
    assert arm.twist(joints, steered) == pytest.approx(twist, abs=1e-9)
    difference = np.array(steered) - np.array(pinv)
    assert np.linalg.norm(difference) > 1e-3
    jacobian = arm.task_jacobian(joints)
    gram = np.linalg.det(jacobian @ jacobian.T)
    moved = arm.task_jacobian(joints + 1e-4 * difference / np.linalg.norm(difference))
    assert np.linalg.det(moved @ moved.T) > gram


def test_the_null_space_steers_a_seven_joint_arm_away_from_a_stop(arms):
    arm = arms['iiwa14']
    upper = arm.position_limits[5]
    joints = np.array([0.3, 0.6, upper - 0.1, -1.0, 0.3, 0.9, 0.2])   # A3 0.1 rad from a stop
    twist = np.array([0.05, 0.0, 0.0, 0.0, 0.0, 0.0])
    rooms = {}
    for name in ('pinv', 'nullspace'):
        result = run(arm, make_policy(name, arm_settings(arm)), joints, ConstantTwist(twist, 2.0))
        made = result.twist_out @ twist / float(twist @ twist)
        assert np.all(made > 0.999), name
        rooms[name] = upper - result.joints[-1][2]
    # pinv lets A3 drift 0.04 rad nearer; before the clearance (and the measure's relative
    # slope on an arm) nullspace did the same to 1e-15
    assert rooms['pinv'] < 0.07
    assert rooms['nullspace'] > 0.12


STEERING_POSES = {
    'away from everything': [0.3, 0.6, 0.2, -1.0, 0.3, 0.9, 0.2],
    'A3 within its stop margin': [0.3, 0.6, 2.85, -1.0, 0.3, 0.9, 0.2],
}


@pytest.mark.parametrize('case', list(STEERING_POSES))
def test_the_null_space_measures_slope_is_exact(arms, case):
    arm = arms['iiwa14']
    joints = np.array(STEERING_POSES[case])
    stops = PositionLimits(arm.position_limits, arm.joint_names)
    null = arm.decomposition(joints)[2][-1]
    slope, measure = exact_steering_slope(arm, stops, joints, null)
    step = 1e-6
    ahead, behind = steering_measures(arm, stops, joints + step * null * BOTH_SIDES)
    assert measure == pytest.approx(steering_measures(arm, stops, joints[None, :])[0],
                                    rel=1e-9)
    assert slope == pytest.approx((ahead - behind) / (2.0 * step), rel=1e-5)
    assert abs(slope) > 0.01 * measure


def test_the_null_space_measures_slope_is_exact_next_to_a_straight_elbow(arms):
    # 1e-3 rad from straight, det(J J^T) is 3e-9 and its LU determinant loses the slope:
    # the difference 1e-4 either side, as the policy took it, was 3.2 times the slope. That
    # factor is rounding, and moves with the null direction's last bits (3.6 with Eigen's SVD)
    arm = arms['iiwa14']
    joints = np.array([0.3, 0.6, 0.2, -1e-3, 0.3, 0.9, 0.2])
    stops = PositionLimits(arm.position_limits, arm.joint_names)
    null = arm.decomposition(joints)[2][-1]
    slope, measure = exact_steering_slope(arm, stops, joints, null)

    def log_measure(pose):  # from the singular values, which keep their relative precision
        return 2.0 * np.sum(np.log(np.linalg.svd(arm.task_jacobian(pose), compute_uv=False)))
    step = 1e-5
    relative = (log_measure(joints + step * null) - log_measure(joints - step * null)) / (
        2.0 * step)
    assert slope / measure == pytest.approx(relative, rel=1e-3)
    ahead, behind = steering_measures(arm, stops, joints + 1e-4 * null * BOTH_SIDES)
    assert (ahead - behind) / 2e-4 / measure / relative > 2.0


def test_the_null_space_measure_is_zero_with_its_slope_at_a_stop_and_on_the_set(arms):
    arm = arms['iiwa14']
    stops = PositionLimits(arm.position_limits, arm.joint_names)
    at_stop = np.array([0.3, 0.6, arm.position_limits[5], -1.0, 0.3, 0.9, 0.2])
    straight_up = np.zeros(7)
    for joints in (at_stop, straight_up):
        null = arm.decomposition(joints)[2][-1]
        assert exact_steering_slope(arm, stops, joints, null) == (0.0, 0.0)


def test_a_jog_along_an_edge_of_the_reach_is_said_beyond_it_once(arms):
    # the KR 6's feasible jog from its all-zero pose runs along the edge once stretched, 1.6 %
    # of it beyond the reach: said so from the edge to the end, where the exact inverse, taken
    # at some steps and not at others, made the judgement change ten times in its second.
    # However often it changes, each change was logged, where one warning says it
    from wrist_singularity.core import monitor as monitoring
    from wrist_singularity.tools.arm_compare import RATE, REFERENCES, scenarios
    arm = arms['kr6']
    jog = next(case for case in scenarios(arm, REFERENCES['kr6'])
               if case.case == 'start feasible')
    policy = make_policy('scaled', arm_settings(arm))
    joints, twist, dt = np.array(jog.start, dtype=float), jog.motion.twist, 1.0 / RATE
    steps = []
    for _ in range(int(RATE * jog.motion.duration)):
        steps.append((joints, policy.step(joints, twist, dt)))
        joints = joints + dt * np.array(steps[-1][1].joint_rates)
    said = [step.beyond_reach for _, step in steps]
    changes = sum(1 for before, after in zip(said, said[1:]) if before != after)
    assert changes == 1 and said[-1], changes
    edge = said.index(True)
    # and the same run with the judgement changing at every other step from the edge on
    flickering = said[:edge] + [(index - edge) % 2 == 0 for index in range(edge, len(said))]
    for kind in (said, flickering):
        monitor = monitoring.ControlMonitor(wrist=arm)
        lines = []
        for (joints, step), beyond in zip(steps, kind):
            lines += monitor.record(joints, step.joint_rates, step._replace(beyond_reach=beyond),
                                    twist, dt)
        texts = [line.text for line in lines if 'reach' in line.text]
        assert texts.count(monitoring.BEYOND_REACH) == 1, texts
        # within reach again only once it has been for REACH_CLEAR_TIME
        last = len(kind) - 1 - kind[::-1].index(True)
        cleared = 'the command is within reach again' in texts
        assert cleared == ((len(kind) - 1 - last) * dt >= monitoring.REACH_CLEAR_TIME)


def test_reaching_beyond_the_reach_is_said_on_the_report_and_logged_once(arms):
    from wrist_singularity.core.monitor import BEYOND_REACH, ControlMonitor
    arm = arms['ur5e']
    joints, outward = elbow_straight(arm)
    twist = np.concatenate((outward, np.zeros(3)))
    policy = make_policy('scaled', arm_settings(arm))
    monitor = ControlMonitor(wrist=arm)
    lines = []
    for _ in range(5):
        step = policy.step(joints, twist, 0.005)
        lines += monitor.record(joints, step.joint_rates, step, twist, 0.005)
    report = monitor.report('scaled', arm.velocity_limits)
    assert report.values['beyond_reach'] is True
    assert BEYOND_REACH in report.message
    assert [line.text for line in lines].count(BEYOND_REACH) == 1
    # retracting is within reach: nothing said
    monitor.start_period()
    step = policy.step(joints, -twist, 0.005)
    monitor.record(joints, step.joint_rates, step, -twist, 0.005)
    assert monitor.report('scaled', arm.velocity_limits).values['beyond_reach'] is False


def test_a_redundant_arms_own_null_space_counts_in_the_test_of_the_reach(arms):
    # at an iiwa's wrist singularity (A5 at 90 deg, A6 at 0) the lost direction alone reads a
    # negative second-order form one way, and the test said the lost part lay beyond the reach;
    # the elbow's self-motion with it regains it. At the straight elbow, reaching out, the
    # self-motion moves nothing (A3 and A5 in line): still beyond
    from wrist_singularity.core.singular import beyond_reach
    arm = arms['iiwa14']
    wrist = np.array([0.3, 0.6, 0.2, -1.0, 0.5 * math.pi, 0.0, 0.2])
    u, values, vt = np.linalg.svd(arm.task_jacobian(wrist))
    assert values[-1] < 1e-12
    said = [beyond_reach(arm.task_jacobian, wrist, vt[5:6], sign * u[:, -1]) for sign in (1, -1)]
    assert said == [True, False]
    for sign in (1.0, -1.0):
        assert not beyond_reach(arm.task_jacobian, wrist, vt[5:6], sign * u[:, -1], vt[6:])
    straight = np.array([0.3, 0.6, 0.2, 0.0, 0.5, 0.7, 0.2])
    u, values, vt = np.linalg.svd(arm.task_jacobian(straight))
    assert values[-1] < 1e-12
    lost = u[:, -1]
    # reaching out: the lost direction's linear part away from the shoulder
    outward = arm.pose(straight)[0] - arm.pose_of_joint(straight, 1)
    lost = lost if lost[:3] @ outward > 0.0 else -lost
    assert beyond_reach(arm.task_jacobian, straight, vt[5:6], lost)
    assert beyond_reach(arm.task_jacobian, straight, vt[5:6], lost, vt[6:])
    assert not beyond_reach(arm.task_jacobian, straight, vt[5:6], -lost, vt[6:])
