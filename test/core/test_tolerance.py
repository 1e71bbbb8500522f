"""The orientation tolerance: the tip on its path and on time, the tool within the tolerance."""

import math

from arm_cases import elbow_straight, near_miss
import numpy as np
import pytest
from wrist_singularity.core.arm import Arm
from wrist_singularity.core.arm_motion import ConstantTwist, run
from wrist_singularity.core.monitor import ControlMonitor
from wrist_singularity.core.policies import make_policy, PolicySettings
from wrist_singularity.core.policies.settings import arm_settings
from wrist_singularity.core.robots import robot_description

TOLERANCE = math.radians(3.0)
POSE = np.array([0.3, -1.3, 1.6, -1.9, 0.5, 0.4])


@pytest.fixture(scope='module')
def ur5e():
    return Arm(robot_description('ur5e'))


def tolerance(arm, angle=TOLERANCE):
    return make_policy('tolerance', arm_settings(arm, orientation_tolerance=angle))


def test_a_near_miss_is_on_time_with_the_tool_within_the_tolerance_and_back(ur5e):
    start, line = near_miss(ur5e)
    scaled = run(ur5e, make_policy('scaled', arm_settings(ur5e)), start, line)
    assert scaled.arrival - line.duration > 0.4, 'keeping the orientation costs the time'
    result = run(ur5e, tolerance(ur5e), start, line)
    assert result.arrival - line.duration <= 0.05
    assert np.max(result.position_error) < 1e-3
    deviation = np.max(result.orientation_error)
    # it uses the tolerance (the wrist could not turn in time) and keeps within it
    assert math.radians(1.0) < deviation <= TOLERANCE
    assert math.degrees(result.orientation_error[-1]) < 0.1
    assert np.max(np.abs(result.rates) / np.array(ur5e.velocity_limits)) <= 1.0 + 1e-9


def test_no_tolerance_is_time_scaling_step_for_step_with_no_qp(ur5e):
    # the policy's default: before, a QP with a bound of 0 took the solver 19 ms a step near
    # the singularity (8 s for this run) and answered a little off time scaling's rates
    start, line = near_miss(ur5e)
    untolerant = tolerance(ur5e, 0.0)
    result = run(ur5e, untolerant, start, line)
    scaled = run(ur5e, make_policy('scaled', arm_settings(ur5e)), start, line)
    assert untolerant._qp is None
    assert result.arrival == scaled.arrival
    assert result.arrival - line.duration > 0.4
    np.testing.assert_array_equal(result.rates, scaled.rates)
    assert math.degrees(np.max(result.orientation_error)) < 0.1


def test_it_runs_on_an_arm_only(ur5e):
    with pytest.raises(ValueError, match='runs on an arm only'):
        make_policy('tolerance', PolicySettings())


def test_with_a_free_axis_the_tolerance_bounds_the_rotations_the_task_constrains():
    torch = Arm(robot_description('ur5e_torch'), 'base_link', 'torch_tip', ('rz',))
    policy = tolerance(torch)
    for _ in range(3):
        # the plant stood still under a turn about the tip link's x: the torch's axis is off
        policy.step(POSE, (0.0, 0.0, 0.0, 0.5, 0.0), 0.005)
    assert policy.step(POSE, (0.0,) * 5, 0.005).deviation == pytest.approx(0.0075, rel=1e-6)
    # a near miss of the straight tool's wrist with its own axis free: pinv is 0.455 s late,
    # as the whole twist is; with the tolerance on the two kept rotations, 0.03 s (before,
    # tolerance was refused with free_axes)
    straight = Arm(robot_description('ur5e'), free_axes=('rz',))
    start, line = near_miss(straight)
    result = run(straight, tolerance(straight), start, line)
    assert result.arrival - line.duration < 0.06
    assert np.max(result.position_error) < 1e-3
    assert np.max(np.abs(result.rates) / np.array(straight.velocity_limits)) <= 1.0 + 1e-9
    assert math.radians(1.0) < np.max(result.orientation_error) <= TOLERANCE * 1.01


def test_no_command_moves_nothing_and_a_reset_forgets_the_deviation(ur5e):
    policy = tolerance(ur5e)
    step = policy.step(POSE, (0.0,) * 6, 0.005)
    assert step.joint_rates == pytest.approx([0.0] * 6, abs=0.0)
    # a commanded turn the tool does not make (the plant stood still): a deviation
    for _ in range(3):
        policy.step(POSE, (0.0, 0.0, 0.0, 0.0, 0.0, 0.5), 0.005)
    assert policy.step(POSE, (0.0,) * 6, 0.005).deviation == pytest.approx(0.0075, rel=1e-6)
    policy.reset()
    assert policy.step(POSE, (0.0,) * 6, 0.005).deviation == 0.0


def test_a_failed_solve_takes_the_time_scaled_answer(ur5e, monkeypatch):
    start, line = near_miss(ur5e)
    policy = tolerance(ur5e)
    monkeypatch.setattr(policy, '_solved', lambda *arguments: None)
    result = run(ur5e, policy, start, line)
    # time scaling's: late, the tool kept, the limits kept
    assert result.arrival - line.duration > 0.4
    assert math.degrees(np.max(result.orientation_error)) < 0.1
    assert np.max(np.abs(result.rates) / np.array(ur5e.velocity_limits)) <= 1.0 + 1e-9


def test_the_tool_stays_within_the_tolerance_where_the_planes_miss_the_ball(ur5e):
    # a random path (arm_random_paths, seed 1, path 7) on which the tool went 0.54 deg past
    # a 3 deg tolerance while an answer the planes left outside the ball was taken
    from wrist_singularity.tools.arm_random_paths import random_paths, REFERENCES
    path = random_paths(ur5e, REFERENCES['ur5e'], 1)[6]
    result = run(ur5e, tolerance(ur5e), path.start, path.motion)
    assert result.arrival - path.motion.duration <= 0.15
    assert np.max(result.orientation_error) <= TOLERANCE * (1.0 + 1e-4)


def test_the_deviation_is_reported(ur5e):
    monitor = ControlMonitor(wrist=ur5e)
    policy = tolerance(ur5e)
    for _ in range(4):
        step = policy.step(POSE, (0.0, 0.0, 0.0, 0.0, 0.0, 0.5), 0.005)
        monitor.record(POSE, step.joint_rates, step, (0.0, 0.0, 0.0, 0.0, 0.0, 0.5), 0.005)
    values = monitor.report('tolerance', ur5e.velocity_limits).values
    assert values['orientation_deviation'] == pytest.approx(0.0075, rel=1e-6)


def test_a_straight_elbow_is_no_wrist_singularity_reaching_out_stops(ur5e):
    joints, outward = elbow_straight(ur5e)
    result = run(ur5e, tolerance(ur5e), joints,
                 ConstantTwist(np.concatenate((outward, np.zeros(3))), 1.0))
    # before the wrist's share of the lost motion was judged, the QP tilted the tool to its
    # tolerance and then flexed the elbow back and forth at its full rate
    assert np.max(np.abs(result.rates) / np.array(ur5e.velocity_limits)) < 0.02
    retract = run(ur5e, tolerance(ur5e), joints,
                  ConstantTwist(np.concatenate((-outward, np.zeros(3))), 0.5))
    made = retract.twist_out @ np.concatenate((-outward, np.zeros(3))) / 0.01
    assert np.all(made[int(0.1 * 200):] >= 0.9)


def test_every_wrist_singular_pose_of_a_ur_is_the_wrists_and_a_straight_elbow_is_not(ur5e):
    # at a UR-class arm's wrist singularity the wrist's axes lie parallel to the shoulder's and
    # the elbow's, and at some poses most of the joint motion lost is theirs: the wrist's test
    # of that share alone judged those the elbow's, where the tolerance gives way to time
    # scaling. The smallest singular value's slope over the joints is the wrist's at every one
    def shares(joints):
        u, values, vt = np.linalg.svd(ur5e.task_jacobian(joints))
        slope = np.array([u[:, -1] @ ur5e.task_jacobian_derivative(joints, step) @ vt[-1]
                          for step in np.eye(6)])
        lost = float(np.linalg.norm(vt[-1][-3:]))
        return values, lost, float(np.linalg.norm(slope[-3:]) / np.linalg.norm(slope))
    rng = np.random.default_rng(0)
    lost_shares = []
    for _ in range(100):
        joints = rng.uniform(-math.pi, math.pi, 6)
        joints[4] = 0.0  # wrist 2 at 0: wrist 1's and wrist 3's axes parallel
        values, lost, slope = shares(joints)
        if values[-2] < 0.02:
            continue  # near a second singularity too: either answer is right
        lost_shares.append(lost)
        assert slope > 0.999
        assert tolerance(ur5e)._wrist_near(joints), joints
        assert ur5e.singularity_in_wrist(joints)  # the arm's judgement, compare's too
        joints[2], joints[4] = 0.0, 1.0  # the elbow straight, the wrist not singular
        _, lost, slope = shares(joints)
        assert lost == pytest.approx(0.425, abs=0.001) and slope < 0.001
        assert not tolerance(ur5e)._wrist_near(joints), joints
        assert not ur5e.singularity_in_wrist(joints)
    # docs/arm.md: 28 of the 99 with less than 0.9 of the lost motion in the wrist, 0.31 at least
    assert len(lost_shares) == 99
    assert 25 <= sum(share < 0.9 for share in lost_shares) <= 31
    assert min(lost_shares) == pytest.approx(0.31, abs=0.01)


def test_a_robot_that_did_not_follow_is_not_made_to_catch_up_at_full_rate(ur5e):
    policy = tolerance(ur5e, 0.05)
    turn = (0.0, 0.0, 0.0, 0.0, 0.0, 0.5)
    for _ in range(30):
        # the plant held still for a second of a 0.5 rad/s turn: 0.5 rad missed
        step = policy.step(POSE, turn, 1.0 / 30.0)
    peak = np.max(np.abs(step.joint_rates) / np.array(ur5e.velocity_limits))
    # before the commanded orientation was drawn in to the tolerance, the missed half radian
    # was fed back over 0.1 s and a joint went at its full rate (1.0); now 0.70 of it, the
    # command and one tolerance's return
    assert peak < 0.8
    # the report says the tool is beyond the tolerance, by what one step missed
    assert step.deviation == pytest.approx(0.05 + 0.5 / 30.0, rel=1e-6)


@pytest.mark.parametrize('robot, name, free_axes, joints', [
    ('ur5e', 'tolerance', (), POSE),
    ('iiwa14', 'nullspace', (), np.array([0.3, 0.6, 0.2, -1.0, 0.3, 0.9, 0.2])),
    ('ur5e_torch', 'pinv', ('rz',), POSE)])
def test_off_the_band_the_tools_return_is_an_inverse_with_no_qp(
        robot, name, free_axes, joints, monkeypatch):
    # along a path the plant's integration leaves the tool a few hundredths of a degree off
    # its commanded orientation, and each such step solved the QP: 334 of the iiwa's 401
    # steps along its line near miss, at 2.6 times the cost of nullspace's step
    from wrist_singularity.core.policies import tolerance as module
    tip = 'torch_tip' if free_axes else 'tool0'
    arm = Arm(robot_description(robot), 'base_link', tip, free_axes) if free_axes else Arm(
        robot_description(robot))
    solved = []
    original = module.TolerancePolicy._solved
    monkeypatch.setattr(module.TolerancePolicy, '_solved',
                        lambda *arguments: solved.append(1) or original(*arguments))
    policy = make_policy(name, arm_settings(arm, orientation_tolerance=TOLERANCE))
    turn = np.zeros(arm.task_size)
    turn[3] = 0.5
    for _ in range(3):
        # the plant stood still under a turn: the tool is 0.0075 rad off
        step = policy.step(joints, turn, 0.005)
    twist = np.array([0.05, -0.02, 0.03, 0.0, 0.1, 0.05][:arm.task_size])
    rotation = arm.pose(joints)[1]
    lent = policy if name == 'tolerance' else policy._lent
    returning = lent._deviation(rotation) / module.RETURN_TIME
    step = policy.step(joints, twist, 0.005)
    assert step.deviation == pytest.approx(0.0075, rel=1e-6)
    assert arm.margin(joints) > module.CROSSING_BAND
    assert solved == []
    # the whole twist made, the tip exact, the tool's deviation returned over 0.1 s
    made = arm.task_jacobian(joints) @ np.array(step.joint_rates)
    if free_axes:
        returning = (rotation.T @ returning)[lent._kept()]
    np.testing.assert_allclose(made[:3], twist[:3], rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(made[3:], twist[3:] + returning, rtol=0.0, atol=1e-9)
    assert np.linalg.norm(returning) == pytest.approx(0.075, rel=1e-3)
    assert step.scale == 1.0


def test_off_the_band_a_passages_crossing_and_judgement_are_forgotten():
    # a passage's crossing (here one that turned around the set) and its judgement of whose
    # singularity it was were forgotten off the band only where the tool was off its
    # orientation: with the tool on it the exact inverse took the step and left them, for the
    # next passage's first step in the band to take as its own
    from wrist_singularity.core.policies import tolerance as module
    arm = Arm(robot_description('ur5e'))
    policy = make_policy('tolerance', arm_settings(arm, orientation_tolerance=TOLERANCE))
    twist = np.array([0.05, -0.02, 0.03, 0.0, 0.0, 0.0])
    joints = np.array(POSE, dtype=float)
    step = policy.step(joints, twist, 0.005)
    policy._crossing, policy._wrist = module.FOLDING, (True, 1)
    joints = joints + 0.005 * np.array(step.joint_rates)
    step = policy.step(joints, twist, 0.005)
    assert arm.margin(joints) > module.CROSSING_BAND
    assert step.deviation < module.EXACT
    assert policy._crossing is None
    assert policy._wrist is None


@pytest.mark.parametrize('robot, name, bound', [
    ('ur5e', 'tolerance', 0.005), ('iiwa14', 'nullspace', 0.012)])
def test_off_the_band_the_inverse_is_the_qps_answer_but_for_its_damping(
        robot, name, bound, monkeypatch):
    # the states of one run along the line near miss, replayed into a policy that takes the
    # fed-back inverse and one that solves the QP instead: the QP's rate weight of 1e-6
    # against sigma^2 damps its answer (0.0038 rad/s at the UR5e's band edge), and along the
    # iiwa's self-motion its accuracy is about 1e-8 / 1e-6 (0.0095 rad/s there)
    from wrist_singularity.core.policies import tolerance as module
    from wrist_singularity.tools.arm_compare import REFERENCES, scenarios
    arm = Arm(robot_description(robot))
    settings = arm_settings(arm, orientation_tolerance=TOLERANCE)
    case = next(found for found in scenarios(arm, REFERENCES[robot]) if found.case == 'line near')
    result = run(arm, make_policy(name, settings), case.start, case.motion)
    states = list(zip(result.joints, result.twist_cmd))
    inverse, solving = make_policy(name, settings), make_policy(name, settings)
    fed_back = module.TolerancePolicy._fed_back
    taken, worst = 0, 0.0
    for joints, twist in states:
        monkeypatch.setattr(module.TolerancePolicy, '_fed_back', fed_back)
        answer = inverse.step(joints, twist, 0.005)
        monkeypatch.setattr(module.TolerancePolicy, '_fed_back', lambda *arguments: None)
        solved = solving.step(joints, twist, 0.005)
        taken += answer.deviation >= module.EXACT and arm.margin(joints) >= module.CROSSING_BAND
        worst = max(worst, float(np.max(np.abs(np.subtract(answer.joint_rates,
                                                           solved.joint_rates)))))
    assert taken > 100
    assert 0.0 < worst < bound


@pytest.fixture(scope='module')
def iiwa():
    return Arm(robot_description('iiwa14'))


def iiwa_retract(arm):
    from wrist_singularity.tools.arm_compare import REFERENCES, scenarios
    return next(case for case in scenarios(arm, REFERENCES['iiwa14'])
                if case.case == 'elbow retract')


@pytest.mark.parametrize('policy', ['pinv', 'nullspace'])
def test_the_redundant_policies_use_the_tolerance_where_one_is_set(iiwa, policy):
    from wrist_singularity.tools.arm_compare import jog_errors
    case = iiwa_retract(iiwa)
    errors = {}
    for angle in (0.0, TOLERANCE):
        chosen = make_policy(policy, arm_settings(iiwa, orientation_tolerance=angle))
        result = run(iiwa, chosen, case.start, case.motion)
        tip, tool = jog_errors(iiwa, result, case.motion)
        errors[angle] = (float(np.max(tip)), float(np.max(tool)), float(tool[-1]))
        assert np.max(np.abs(result.rates) / np.array(iiwa.velocity_limits)) <= 1.0 + 1e-9
    # without it the elbow alone retracts the tip, at its rate limit: 14 mm behind (before
    # the tolerance was lent to them, the same with one set); with it the tool lags within
    # the tolerance and the tip falls 8.8 mm behind, the tool back by the end
    assert errors[0.0][0] > 0.012
    assert errors[TOLERANCE][0] < 0.010
    assert math.radians(1.0) < errors[TOLERANCE][1] <= TOLERANCE * 1.01
    assert math.degrees(errors[TOLERANCE][2]) < 0.1


def test_away_from_the_singularities_the_null_space_keeps_its_own_choice(iiwa):
    joints = np.array([0.3, 0.6, 0.2, -1.0, 0.3, 0.9, 0.2])
    twist = np.array([0.05, -0.02, 0.03, 0.0, 0.1, 0.0])
    plain = make_policy('nullspace', arm_settings(iiwa))
    tolerant = make_policy('nullspace', arm_settings(iiwa, orientation_tolerance=TOLERANCE))
    for _ in range(3):
        expected = plain.step(joints, twist, 0.005)
        step = tolerant.step(joints, twist, 0.005)
        assert step.joint_rates == pytest.approx(expected.joint_rates, abs=1e-12)
        assert step.deviation < 1e-6  # the Euler step's own error
        joints = joints + 0.005 * np.array(step.joint_rates)


def test_with_a_free_axis_away_from_the_singularities_pinv_keeps_its_answer(ur5e):
    torch = Arm(robot_description('ur5e_torch'), 'base_link', 'torch_tip', ('rz',))
    twist = np.array([0.05, -0.02, 0.03, 0.0, 0.1])
    plain = make_policy('pinv', arm_settings(torch)).step(POSE, twist, 0.005)
    tolerant = make_policy('pinv', arm_settings(torch, orientation_tolerance=TOLERANCE))
    step = tolerant.step(POSE, twist, 0.005)
    assert step.joint_rates == pytest.approx(plain.joint_rates, abs=1e-12)


def test_a_tolerance_set_while_running_is_taken_by_nullspace_and_dropped_again(iiwa):
    import dataclasses
    case = iiwa_retract(iiwa)
    settings = arm_settings(iiwa)
    policy = make_policy('nullspace', settings)
    joints, twist = case.start, case.motion.twist
    for _ in range(5):
        step = policy.step(joints, twist, 0.005)
        joints = joints + 0.005 * np.array(step.joint_rates)
    assert step.deviation == 0.0
    policy.settings = dataclasses.replace(settings, orientation_tolerance=TOLERANCE)
    deviations = []
    for _ in range(20):
        step = policy.step(joints, twist, 0.005)
        joints = joints + 0.005 * np.array(step.joint_rates)
        deviations.append(step.deviation)
    # the tool lags within the new tolerance, from the orientation it had when it was set
    assert math.radians(0.5) < max(deviations) <= TOLERANCE * 1.01
    assert np.max(np.abs(step.joint_rates) / np.array(iiwa.velocity_limits)) <= 1.0 + 1e-9
    # a stop (stale command, pause) resets the policy: the lag is forgotten with it
    policy.reset()
    assert policy.step(joints, np.zeros(6), 0.005).deviation == 0.0
    policy.settings = settings
    step = policy.step(joints, twist, 0.005)
    assert step.deviation == 0.0


def random_steps(arm, count, seed=8):
    # each pose a jump from the last: no step's problem is its neighbour's
    rng = np.random.default_rng(seed)
    return (rng.uniform(-1.0, 1.0, (count, len(arm.joint_names))),
            rng.uniform(-0.1, 0.1, (count, 6)))


def test_after_a_reset_the_rates_are_those_of_a_fresh_policy(iiwa):
    # the solver's warm start outlived the reset: the same steps after one answered up to
    # 1.67 rad/s apart from a fresh policy's, on 200 to 232 of 1500 random steps of this arm
    # (as the process went)
    poses, twists = random_steps(iiwa, 300)
    fresh, used = tolerance(iiwa), tolerance(iiwa)
    for pose, twist in zip(poses[::-1][:7], twists[::-1][:7]):
        used.step(pose, twist, 0.005)
    used.reset()
    for pose, twist in zip(poses, twists):
        np.testing.assert_allclose(used.step(pose, twist, 0.005).joint_rates,
                                   fresh.step(pose, twist, 0.005).joint_rates, rtol=0.0,
                                   atol=1e-9)


def test_each_qp_answer_is_the_optimum_of_its_own_problem_after_a_jump(iiwa, monkeypatch):
    # warm-started from an unrelated problem (the pose jumped), the solver stopped where a
    # stale multiplier held a joint at its rate limit: feasible, and up to 2.2 rad/s from
    # the optimum, on 6 of 1198 such QPs. Its accuracy along the self-motion, which only the
    # rate weight of 1e-6 costs, is about 1e-8 / 1e-6: within 0.01 rad/s
    from proxsuite import proxqp
    from wrist_singularity.core.policies import tolerance as module
    answers = []
    solved = module.TolerancePolicy._solved

    def recorded(self, size, *problem):
        solution = solved(self, size, *problem)
        answers.append((size, [np.array(part) for part in problem], solution))
        return solution
    monkeypatch.setattr(module.TolerancePolicy, '_solved', recorded)
    # every step off its orientation a QP, none the fed-back inverse: the warm starts tested
    monkeypatch.setattr(module.TolerancePolicy, '_fed_back', lambda *arguments: None)
    policy = tolerance(iiwa)
    for pose, twist in zip(*random_steps(iiwa, 300)):
        policy.step(pose, twist, 0.005)
    assert len(answers) > 200
    for size, (hessian, gradient, equality, inequality, lower, upper, low, high), solution in (
            answers):
        reference = proxqp.dense.QP(size, 3, inequality.shape[0], True)
        reference.settings.eps_abs = 1e-10
        reference.init(hessian, gradient, equality, np.zeros(3), inequality, lower, upper, low,
                       high)
        reference.solve()
        np.testing.assert_allclose(solution, reference.results.x, rtol=0.0, atol=0.05)
