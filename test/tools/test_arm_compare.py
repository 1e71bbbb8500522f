"""compare on an arm: the refusals and the files it writes."""

import csv
import math

import numpy as np
import pytest

from wrist_singularity.tools.compare import main


def test_a_urdf_that_does_not_parse_is_refused_with_exit_2(tmp_path, capsys):
    bad = tmp_path / 'bad.urdf'
    bad.write_text('<robot><link')
    assert main(['--urdf', str(bad), '--output', str(tmp_path / 'out')]) == 2
    assert 'the robot is refused: the robot description is not XML' in capsys.readouterr().err


def test_a_missing_tip_link_is_refused_with_the_links_it_has(tmp_path, capsys):
    assert main(['--robot', 'kr6', '--tip-link', 'flange', '--output', str(tmp_path)]) == 2
    assert "tip link 'flange' is not in the robot description" in capsys.readouterr().err


def test_a_chain_too_short_for_the_scenarios_is_refused_with_exit_2(tmp_path, capsys):
    # before: a traceback (min() of an empty sequence for 3 joints, an index error for 1 and 2)
    links = ['base_link', 'a', 'b', 'tool0']
    joints = ''.join(
        f'<joint name="j{k}" type="revolute"><parent link="{links[k]}"/>'
        f'<child link="{links[k + 1]}"/><origin xyz="0 0 0.3"/><axis xyz="0 {k % 2} 1"/>'
        '<limit lower="-3" upper="3" velocity="1" effort="1"/></joint>' for k in range(3))
    short = tmp_path / 'short.urdf'
    short.write_text('<robot name="short">' + ''.join(f'<link name="{link}"/>' for link in links)
                     + joints + '</robot>')
    assert main(['--urdf', str(short), '--output', str(tmp_path / 'out')]) == 2
    assert ('the robot is refused: the chain from base_link to tool0 has 3 joints (j0, j1, j2); '
            'the scenarios need a shoulder, an elbow and a wrist: 6 or more'
            in capsys.readouterr().err)


def rows_of(folder):
    with open(folder / 'arm_comparison.csv') as stream:
        return list(csv.DictReader(line for line in stream if not line.startswith('#')))


def test_compare_writes_the_arm_table_for_a_shipped_robot(tmp_path):
    assert main(['--robot', 'ur5e', '--policies', 'scaled', 'tolerance', '--no-servo',
                 '--output', str(tmp_path)]) == 0
    rows = rows_of(tmp_path)
    cases = {row['case']: row for row in rows if row['policy'] == 'scaled'}
    assert set(cases) == {'line exact', 'line near', 'rotation exact', 'rotation near',
                          'wrist lost', 'start lost', 'start feasible', 'elbow reach',
                          'elbow retract'}
    near = cases['line near']
    assert near['outcome'] == 'arrived'
    # the time lost is what the rate limits force on the near miss, within 10 % and a period
    assert float(near['time_lost']) <= 1.1 * float(near['least_lost']) + 0.005
    assert float(near['position_error']) < 1.0
    assert float(near['peak_rate']) <= 1.0 + 1e-9
    assert (tmp_path / 'arm_comparison.md').read_text().startswith('| case | policy |')
    assert (tmp_path / 'arm_comparison.png').stat().st_size > 10_000

    tolerance = {row['case']: row for row in rows if row['policy'] == 'tolerance'}
    # the arm issue's goals at its default 3 deg: the wrist cases on time, the tip within
    # 1 mm, the tool within the tolerance and back within 0.1 deg by the end
    for case in ('line exact', 'line near', 'rotation exact', 'rotation near'):
        row = tolerance[case]
        assert float(row['time_lost']) <= 0.05, case
        assert float(row['position_error']) < 1.0, case
        assert float(row['orientation_error']) <= 3.0 + 1e-6, case
        assert float(row['final_orientation_error']) < 0.1, case
        assert float(row['peak_rate']) <= 1.0 + 1e-9, case
    assert float(tolerance['line near']['orientation_error']) > 1.0, 'the tolerance is used'
    # out of the wrist singularity in its lost direction, and back from a straight elbow
    for case in ('wrist lost', 'elbow retract'):
        assert tolerance[case]['outcome'].startswith('followed after 0.')
        assert float(tolerance[case]['position_error']) <= 5.0


def test_a_bent_tool_free_about_its_axis_passes_the_wrist_cases_on_time(tmp_path):
    assert main(['--robot', 'ur5e_torch', '--free-axes', 'rz', '--policies', 'pinv',
                 '--output', str(tmp_path)]) == 0
    rows = rows_of(tmp_path)
    pinv = {row['case']: row for row in rows if row['policy'] == 'pinv'}
    assert set(pinv) == {'line exact', 'line near', 'rotation exact', 'rotation near'}
    for row in pinv.values():
        assert float(row['time_lost']) <= 0.05
        assert float(row['position_error']) < 1.0
        # the torch's axis, its turn about itself free
        assert float(row['orientation_error']) < 0.1
    servo = [row for row in rows if row['policy'] == 'servo']
    assert servo and not any(row['time_lost'] for row in servo), 'Servo halts on the whole twist'


def test_the_iiwa_retract_lags_by_what_its_elbow_rate_limit_forces():
    from pathlib import Path
    import numpy as np
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import JOG_DURATION, LINE_SPEED, REFERENCES, scenarios
    arm = Arm(robot_description('iiwa14'))
    retract = next(case for case in scenarios(arm, REFERENCES['iiwa14'])
                   if case.case == 'elbow retract')
    assert retract.motion.duration == JOG_DURATION
    shoulder, elbow, wrist = (arm.pose_of_joint(retract.start, joint) for joint in (1, 3, 5))
    upper, fore = np.linalg.norm(elbow - shoulder), np.linalg.norm(wrist - elbow)
    limit = arm.velocity_limits[3]
    # with the tool's orientation kept, the tip retracts only as the shoulder-wrist distance
    # shrinks, by upper fore / (2 d) delta^2 for an elbow bent by delta <= limit t: it lags by
    # v t - that, at most v^2 d / (2 upper fore limit^2), whatever the policy
    least = LINE_SPEED ** 2 * (upper + fore) / (2.0 * upper * fore * limit ** 2)
    assert 0.0140 < least < 0.0144  # the iiwa 14's 0.42 and 0.40 m, A4 at 75 deg/s
    shipped = Path(__file__).resolve().parents[2] / 'docs' / 'results' / 'arm_iiwa14'
    rows = {row['policy']: row for row in rows_of(shipped) if row['case'] == 'elbow retract'}
    for name in ('scaled', 'pinv', 'nullspace'):
        assert float(rows[name]['orientation_error']) < 0.1
        assert 0.98 * least < 1e-3 * float(rows[name]['position_error']) < 1.02 * least, name
    # the tolerance lets the tool tilt for it: less behind, the tool back by the end
    # ... but a tool turned by theta about the wrist centre moves the tip by at most
    # (wrist centre to tip) theta: the lag stays above least - that, 9.8 mm within 2 deg (so
    # the singular-starts goal's 5 mm needs a tool 4.2 deg off)
    tool = np.linalg.norm(arm.pose(retract.start)[0] - wrist)
    assert tool == pytest.approx(0.126, abs=1e-3)
    assert least - tool * math.radians(2.0) > 0.0097
    for name in ('tolerance', 'pinv 3°', 'nullspace 3°'):
        lag = 1e-3 * float(rows[name]['position_error'])
        assert least - tool * math.radians(float(rows[name]['orientation_error'])) < lag, name
        assert lag < 0.65 * least, name
        assert float(rows[name]['final_orientation_error']) < 0.1, name


def test_an_arrival_a_rounding_error_early_reads_as_on_time_not_minus_zero():
    from wrist_singularity.tools.arm_compare import Row, table
    row = Row('line exact', 'scaled', 2.0, -4.4e-16, 0.0, 0.002, 0.0, 0.0, 0.05, 1e-5,
              'arrived')
    cells = table([row]).splitlines()[2].split(' | ')
    assert cells[3] == '0.000'
    assert table([row._replace(time_lost=-0.01)]).splitlines()[2].split(' | ')[3] == '-0.010'


def test_scaled_jogs_out_of_a_wrist_singularity_by_turning_the_wrist_off_it():
    # at a 6-joint arm's wrist singularity the null motion (the two parallel wrist axes turning
    # against each other) keeps the joint between them at 0: escaping along it, scaled turned
    # the UR5e-class wrist 100 deg and followed the jog after 0.62 s (the KR 6's after 0.28 s)
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import measure, REFERENCES, scenarios
    for robot, within, behind in (('kr6', 0.05, 0.005), ('ur5e', 0.45, 0.020)):
        arm = Arm(robot_description(robot))
        jog = next(case for case in scenarios(arm, REFERENCES[robot])
                   if case.case == 'wrist lost')
        row = measure(arm, jog, make_policy('scaled', arm_settings(arm)), 'scaled')
        assert row.outcome.startswith('followed after '), (robot, row.outcome)
        assert float(row.outcome.split()[2]) <= within, (robot, row.outcome)
        assert row.position_error <= 1e3 * behind, (robot, row.position_error)
        assert row.peak_rate <= 1.0 + 1e-9


def test_a_seven_joint_arm_jogs_out_of_its_straight_up_pose_in_the_lost_direction():
    # straight up, an iiwa's elbow is straight and four of its axes are in line: three singular
    # values are 0. Off the set, the exact inverse took the direction of the smallest and led
    # the arm along the set (its smallest singular value falling from 7.7e-4 to 1.2e-6): every
    # path-keeping policy made 4-8 % of a jog in the lost direction in 1 s, the tool 5 deg behind
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import measure, REFERENCES, scenarios
    arm = Arm(robot_description('iiwa14'))
    jog = next(case for case in scenarios(arm, REFERENCES['iiwa14'])
               if case.case == 'start lost')
    assert np.linalg.svd(arm.task_jacobian(jog.start), compute_uv=False)[-3] < 1e-12
    # within the singular-starts goal (5 mm, 2 deg); while the filtered inverse was kept on until
    # the band was left, not only until the exact inverse was within the limits, the tip sank
    # 5.2 mm in 1 s under scaled and pinv
    for name, behind in (('nullspace', 0.002), ('scaled', 0.002), ('pinv', 0.002)):
        row = measure(arm, jog, make_policy(name, arm_settings(arm)), name)
        assert row.outcome.startswith('followed after '), (name, row.outcome)
        assert float(row.outcome.split()[2]) <= 0.1, (name, row.outcome)
        assert row.position_error <= 1e3 * behind, (name, row.position_error)
        assert row.orientation_error <= 2.0, (name, row.orientation_error)
        assert row.peak_rate <= 1.0 + 1e-9


def test_the_kr6s_all_zero_jog_keeps_its_tool_within_2_deg_until_it_leaves_the_reach():
    # the all-zero pose is 1e-17 from the wrist's singular set and the arm nearly stretched:
    # the jog's straight line, tangent to the reach there, leaves it, and the table's worst
    # tool angle (the tolerance's 3 deg) is taken once the arm is stretched, the tool let
    # lag to keep the tip on the line; the turn off the wrist's set itself stays within 0.9 deg
    # and 0.1 mm, within the singular-starts goal (2 deg, 5 mm)
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.arm_motion import run
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import (jog_errors, ORIENTATION_TOLERANCE, RATE,
                                                     REFERENCES, scenarios)
    arm = Arm(robot_description('kr6'))
    jog = next(case for case in scenarios(arm, REFERENCES['kr6']) if case.case == 'start lost')
    start = arm.pose(jog.start)[0]
    end = start + jog.motion.duration * jog.motion.twist[:3]
    # the line's end is further from the base's axis than its start, by about y^2 / 2r: 1.05 mm
    assert math.hypot(end[0], end[1]) - math.hypot(start[0], start[1]) > 0.9e-3
    policy = make_policy('tolerance',
                         arm_settings(arm, orientation_tolerance=ORIENTATION_TOLERANCE))
    result = run(arm, policy, jog.start, jog.motion, RATE)
    tips, tools = jog_errors(arm, result, jog.motion)
    margins = np.array([arm.margin(joints) for joints in result.joints])
    # off the wrist's set (its smallest singular value risen above 5e-4, 1.2e-3 at most), then
    # stretched: the reach's singular value falling through 5e-4 again
    off = int(np.argmax(margins > 5e-4))
    stretched = off + int(np.argmax(margins[off:] < 5e-4))
    assert 0 < off < stretched < len(margins) - 1, (off, stretched)
    assert math.degrees(tools[:stretched].max()) <= 1.0
    assert tips[:stretched].max() <= 5e-4
    # the lost linear direction there is outward, along the base-to-tip line
    u = np.linalg.svd(arm.task_jacobian(result.joints[-1]))[0]
    tip = arm.pose(result.joints[-1])[0]
    outward = np.array([tip[0], tip[1], 0.0]) / math.hypot(tip[0], tip[1])
    assert abs(float(u[:3, -1] @ outward)) >= 0.99
    # stretched, the tool lags to keep the tip on the line, within the tolerance
    assert tools.max() <= ORIENTATION_TOLERANCE * (1.0 + 1e-6)


def test_the_kr6s_all_zero_jog_beyond_the_reach_creeps_on_without_a_kick():
    # at the tool's 3 deg bound, the part of the jog within the reach crept the arm off the
    # edge, the test of the reach read the lost part within it at one step in six, and the QP
    # (or the exact inverse) answered with A4 at 0.4-1.0 of its limit, back onto the set the
    # next step: 6 kicks in the jog's last 0.1 s, beyond_reach flickering with them
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.arm_motion import ConstantTwist, run
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import (ORIENTATION_TOLERANCE, RATE, REFERENCES,
                                                     scenarios)
    arm = Arm(robot_description('kr6'))
    jog = next(case for case in scenarios(arm, REFERENCES['kr6']) if case.case == 'start lost')
    policy = make_policy('tolerance',
                         arm_settings(arm, orientation_tolerance=ORIENTATION_TOLERANCE))
    said = []
    step = policy.step

    def recorded(*args):
        answer = step(*args)
        said.append(answer.beyond_reach)
        return answer

    policy.step = recorded
    result = run(arm, policy, jog.start, jog.motion, RATE)
    first = said.index(True)
    # stretched after 0.64 s, and the tool at its bound from 0.84 s
    assert 0.8 <= result.time[first] <= 0.9
    assert all(said[first:]), [k for k in range(first, len(said)) if not said[k]]
    ratios = np.abs(result.rates[first:]) / np.array(arm.velocity_limits)
    assert float(ratios.max()) <= 0.05, np.unravel_index(int(np.argmax(ratios)), ratios.shape)
    # the judgement is the command's: the jog reversed, back into the reach, is made at once
    said.clear()
    back = ConstantTwist(-np.asarray(jog.motion.twist), 0.1)
    result = run(arm, policy, result.joints[-1], back, RATE)
    assert not any(said)
    linear = back.twist[:3]
    made = [float(arm.twist(joints, rates)[:3] @ linear) / float(linear @ linear)
            for joints, rates in zip(result.joints, result.rates)]
    assert min(made) >= 0.99, np.round(made, 3)


def fast_reversals(rates, limits):
    """
    Return, step by step and joint by joint, where a joint reverses at over half its limit.

    :param rates: a run's joint rates, one row per step (rad/s)
    :param limits: each joint's rate limit (rad/s)
    :returns: boolean array, one row per pair of steps
    """
    ratios = np.asarray(rates) / np.asarray(limits, dtype=float)
    return (ratios[1:] * ratios[:-1] < 0.0) & (
        np.minimum(np.abs(ratios[1:]), np.abs(ratios[:-1])) > 0.5)


def kicks(rates, limits):
    """
    Return, step by step and joint by joint, where a joint's rate jumps and comes straight back.

    A kick is a change of over a quarter of the joint's limit, followed at once by one of
    over a quarter the other way (a rate may kick from near zero, which a reversal misses).

    :param rates: a run's joint rates, one row per step (rad/s)
    :param limits: each joint's rate limit (rad/s)
    :returns: boolean array, one row per step that has a step on either side
    """
    changes = np.diff(np.asarray(rates) / np.asarray(limits, dtype=float), axis=0)
    return (np.abs(changes[1:]) > 0.25) & (np.abs(changes[:-1]) > 0.25) & (
        changes[1:] * changes[:-1] < 0.0)


@pytest.mark.parametrize('robot, case, policy', [
    ('kr6', 'start lost', 'scaled'), ('kr6', 'start lost', 'tolerance'),
    ('kr6', 'start feasible', 'scaled'), ('kr6', 'start feasible', 'tolerance'),
    ('iiwa14', 'start feasible', 'scaled'), ('iiwa14', 'start feasible', 'nullspace')])
def test_a_jog_that_ends_at_an_edge_of_the_reach_keeps_on_without_a_cycle(robot, case, policy):
    # stretched, a part of the jog points beyond the reach: the path-keeping solve took the
    # exact inverse, which the singular stop cut to 0.001 of the jog at the edge, and the
    # filtered one, which made 0.999 of it off the edge again, by turns (the iiwa's in a
    # three-step cycle); and the tolerance's QP, chasing the tool's lost turn, crossed the
    # wrist's set and came back each step, A4 and A6 reversing at their rate limits
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.arm_motion import run
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import (ORIENTATION_TOLERANCE, RATE, REFERENCES,
                                                     scenarios)
    arm = Arm(robot_description(robot))
    jog = next(scenario for scenario in scenarios(arm, REFERENCES[robot])
               if scenario.case == case)
    chosen = make_policy(policy, arm_settings(arm, orientation_tolerance=ORIENTATION_TOLERANCE))
    result = run(arm, chosen, jog.start, jog.motion, RATE)
    # the share of the jog each of its last 0.2 s made: of the tip's line where the tolerance
    # lets the tool lag to keep it, else of the whole twist
    twist = np.array(jog.motion.twist)
    if policy == 'tolerance' and np.any(twist[:3]):
        twist[3:] = 0.0
    made = [float(arm.jacobian(joints) @ rates @ twist) / float(twist @ twist)
            for joints, rates in zip(result.joints[-int(0.2 * RATE):],
                                     result.rates[-int(0.2 * RATE):])]
    assert min(made) >= 0.9, np.round(made, 3)
    reversed_fast = fast_reversals(result.rates, arm.velocity_limits)
    assert not np.any(reversed_fast), np.argwhere(reversed_fast)[:5]


@pytest.mark.parametrize('policy', ['scaled', 'tolerance'])
def test_a_stretched_arm_on_a_jog_it_can_make_does_not_kick_its_elbow_across_the_set(policy):
    # the KR 6's feasible jog from its all-zero pose (the tool turned about y, the tip held)
    # stretches the arm, and 1.6 % of it points beyond the reach there: the exact inverse,
    # within the rate limits, chased that part as 1/sigma and kicked A3 across the straight
    # elbow at up to 0.99 of its limit, then back, 8 times in the jog's last 0.47 s under
    # scaled (7 under tolerance); raw, which drops that part, stays within 0.03 of the limits
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.arm_motion import run
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import (ORIENTATION_TOLERANCE, RATE, REFERENCES,
                                                     scenarios)
    arm = Arm(robot_description('kr6'))
    jog = next(scenario for scenario in scenarios(arm, REFERENCES['kr6'])
               if scenario.case == 'start feasible')
    tolerance = ORIENTATION_TOLERANCE if policy == 'tolerance' else 0.0
    result = run(arm, make_policy(policy, arm_settings(arm, orientation_tolerance=tolerance)),
                 jog.start, jog.motion, RATE)
    ratios = np.abs(result.rates) / np.array(arm.velocity_limits)
    assert float(ratios.max()) <= 0.1, np.unravel_index(int(np.argmax(ratios)), ratios.shape)
    changes = np.abs(np.diff(result.rates, axis=0)) / np.array(arm.velocity_limits)
    assert float(changes.max()) <= 0.05, np.argwhere(changes > 0.05)[:5]
    assert result.position_error.max() <= 2e-3


@pytest.mark.parametrize('robot', ['ur5e', 'kr6', 'iiwa14'])
def test_the_recommendation_kicks_no_joint_on_the_compare_scenarios(robot):
    # a joint's rate that jumps by over a quarter of its limit and straight back is a kick no
    # motor should be sent; the tables show the peak rate, not this (the KR 6's feasible jog
    # kicked A3 to 0.99 of its limit and back 8 times with every figure of its row in order)
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.arm_motion import run
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import RATE, REFERENCES, scenarios
    from wrist_singularity.tools.arm_random_paths import KINDS
    choice = KINDS[robot][1]
    for scenario in scenarios(Arm(robot_description(robot)), REFERENCES[robot]):
        arm = Arm(robot_description(robot))
        result = run(arm, make_policy(choice.policy, arm_settings(arm, **choice.settings)),
                     scenario.start, scenario.motion, RATE)
        kicked = kicks(result.rates, arm.velocity_limits)
        assert not kicked.any(), (scenario.case, np.argwhere(kicked)[:8])


@pytest.mark.parametrize('robot', ['iiwa14', 'kr6'])
def test_damped_least_squares_stops_its_lost_motion_short_of_the_set(robot):
    # the least damping within the limits moved the lost direction at its rate limit: from
    # the iiwa straight up, on a jog the pose can make, the elbow crossed its set and came
    # straight back each step, A4 reversing at +-1.00 of its limit for 49 steps while the
    # tip fell 46 mm behind, making 5 % of the jog at the end
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.arm_motion import run
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import RATE, REFERENCES, scenarios
    arm = Arm(robot_description(robot))
    jog = next(scenario for scenario in scenarios(arm, REFERENCES[robot])
               if scenario.case == 'start feasible')
    result = run(arm, make_policy('dls', arm_settings(arm)), jog.start, jog.motion, RATE)
    reversed_fast = fast_reversals(result.rates, arm.velocity_limits)
    assert not np.any(reversed_fast), np.argwhere(reversed_fast)[:5]
    twist = np.array(jog.motion.twist)
    made = [float(arm.jacobian(joints) @ rates @ twist) / float(twist @ twist)
            for joints, rates in zip(result.joints, result.rates)]
    assert min(made[-int(0.2 * RATE):]) >= 0.9, np.round(made[-int(0.2 * RATE):], 3)


@pytest.mark.parametrize('tolerance', [0.0, 3.0])
@pytest.mark.parametrize('case', ['elbow retract', 'start feasible'])
def test_nullspace_where_no_exact_answer_fits_the_limits_keeps_to_one_side(case, tolerance):
    # retracting from the iiwa's straight elbow no point of the line of exact answers is within
    # the rate limits, and the one of least peak is one of a flat bottom (A4, at its limit, does
    # not move along the elbow's self-motion): the policy took whichever the float noise picked,
    # c jumping from 127 to -77 and back, A3 and A5 reversing at their limits in 26 steps
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.arm_motion import run
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import RATE, REFERENCES, scenarios
    arm = Arm(robot_description('iiwa14'))
    jog = next(scenario for scenario in scenarios(arm, REFERENCES['iiwa14'])
               if scenario.case == case)
    chosen = make_policy('nullspace',
                         arm_settings(arm, orientation_tolerance=math.radians(tolerance)))
    result = run(arm, chosen, jog.start, jog.motion, RATE)
    reversed_fast = fast_reversals(result.rates, arm.velocity_limits)
    assert not np.any(reversed_fast), np.argwhere(reversed_fast)[:5]
    assert np.max(np.abs(result.rates) / np.array(arm.velocity_limits)) <= 1.0 + 1e-9


FRANKA_DH = ((0.0, 0.333, 0.0), (0.0, 0.0, -math.pi / 2), (0.0, 0.316, math.pi / 2),
             (0.0825, 0.0, math.pi / 2), (-0.0825, 0.384, -math.pi / 2), (0.0, 0.0, math.pi / 2),
             (0.088, 0.0, math.pi / 2))
"""Franka Emika's published modified DH parameters of the Panda, ``(a, d, alpha)`` per joint."""
FRANKA_LIMITS = ((-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698),
                 (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973))
FRANKA_RATES = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)


def franka_class_urdf():
    """Return a Panda-class URDF: the DH chain, the flange 0.107 m on and the TCP 0.1034 m."""
    links = ['base_link'] + [f'link{k}' for k in range(1, 8)] + ['flange', 'tool0']
    joints = ''
    for k, ((a, d, alpha), (lower, upper), rate) in enumerate(
            zip(FRANKA_DH, FRANKA_LIMITS, FRANKA_RATES)):
        # modified DH: RotX(alpha) TransX(a) TransZ(d), then the turn about z
        joints += (f'<joint name="joint{k + 1}" type="revolute"><parent link="{links[k]}"/>'
                   f'<child link="{links[k + 1]}"/><origin xyz="{a} {-d * math.sin(alpha)} '
                   f'{d * math.cos(alpha)}" rpy="{alpha} 0 0"/><axis xyz="0 0 1"/>'
                   f'<limit lower="{lower}" upper="{upper}" velocity="{rate}" effort="80"/>'
                   '</joint>')
    for parent, child, length in (('link7', 'flange', 0.107), ('flange', 'tool0', 0.1034)):
        joints += (f'<joint name="{child}_mount" type="fixed"><parent link="{parent}"/>'
                   f'<child link="{child}"/><origin xyz="0 0 {length}"/></joint>')
    return ('<robot name="franka_class">' + ''.join(f'<link name="{link}"/>' for link in links)
            + joints + '</robot>')


def test_a_franka_class_elbow_is_straightened_over_several_joints_and_retracted_from():
    # the offsets of 0.0825 m at the elbow put the straight arm at joint 4 = -27 deg, inside its
    # range; with the wrist not one point, no angle of joint 4 alone makes it singular (0.15 at
    # the best), and compare left the elbow out: "joint4 cannot straighten the arm"
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.tools.arm_compare import measure, scenarios, SINGULAR
    arm = Arm(franka_class_urdf())
    ready = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    notes = []
    found = {case.case: case for case in scenarios(arm, ready, notes)}
    assert not [note for note in notes if note.startswith('elbow')]
    retract = found['elbow retract']
    assert np.linalg.svd(arm.task_jacobian(retract.start), compute_uv=False)[-1] <= SINGULAR
    assert retract.start[3] == pytest.approx(-0.467, abs=0.01)
    assert np.abs(retract.start - ready)[[0, 1, 2, 4, 6]].max() < 1e-9
    for name in ('scaled', 'nullspace'):
        row = measure(arm, retract, make_policy(name, arm_settings(arm)), name)
        assert row.outcome.startswith('followed after 0.0'), (name, row.outcome)
        assert row.position_error <= 5.2, (name, row.position_error)
        assert row.orientation_error <= 2.0, (name, row.orientation_error)
        reach = measure(arm, found['elbow reach'], make_policy(name, arm_settings(arm)), name)
        assert reach.outcome == 'stopped (beyond the reach), 0 % at most', (name, reach.outcome)


def seven_joint_arms():
    """Return the iiwa-class and Franka-class arms with their reference poses."""
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import REFERENCES
    return {'iiwa14': (Arm(robot_description('iiwa14')), np.array(REFERENCES['iiwa14'])),
            'franka': (Arm(franka_class_urdf()),
                       np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]))}


@pytest.mark.parametrize('robot, sixth', [('iiwa14', 0.0), ('franka', 3.3465)])
def test_a_seven_joint_arms_wrist_singularity_is_found_with_two_of_its_joints(robot, sixth):
    # a 7-joint arm's wrist is singular only with its fifth joint at 90 deg as well: turning the
    # sixth alone found no singular pose (0.098 at the best on the iiwa, 0.18 on the Franka),
    # and compare built the wrist cases as near passes, with no jog in the lost direction
    from wrist_singularity.tools.arm_compare import scenarios, SINGULAR
    arm, reference = seven_joint_arms()[robot]
    notes = []
    found = {case.case: case for case in scenarios(arm, reference, notes)}
    assert not [note for note in notes if 'finds no singular pose' in note], notes
    start = found['wrist lost'].start
    assert np.linalg.svd(arm.task_jacobian(start), compute_uv=False)[-1] <= SINGULAR
    assert abs(start[4]) == pytest.approx(0.5 * math.pi, abs=1e-3)
    assert start[5] == pytest.approx(sixth, abs=1e-3)
    assert arm.singularity_in_wrist(start)
    u, values, vt = arm.decomposition(start)
    slope = arm.singular_value_slope(start, u[:, -1], vt[-1])
    assert float(slope[-3:] @ slope[-3:]) >= 0.99 * float(slope @ slope)
    # the rest of the arm as it was, to Newton's few thousandths
    assert np.abs(start - reference)[[0, 1, 2, 3, 6]].max() < 0.005
    assert {'line exact', 'line near', 'rotation exact', 'rotation near'} <= set(found)


def test_a_seven_joint_arms_wrist_pose_is_not_the_roundings_choice(monkeypatch):
    # the Franka-class wrist's grid search meets mirror images (joint 5 at -91.9 and +91.9 deg)
    # whose smallest singular values differ by 5e-17; the one that read less was taken, so
    # the SVD's rounding chose the wrist pose and with it every near miss (Eigen's SVD picked
    # the other mirror from LAPACK's, and the example-robot-data Panda's table changed)
    from wrist_singularity.tools import arm_compare
    arm, reference = seven_joint_arms()['franka']
    _, chosen = arm_compare.wrist_singular(arm, reference)
    exact = arm_compare.smallest_singular_value

    def mirror_rounded_down(arm, joints):
        return exact(arm, joints) - (4e-16 if joints[4] > 0.0 else 0.0)
    monkeypatch.setattr(arm_compare, 'smallest_singular_value', mirror_rounded_down)
    _, rounded = arm_compare.wrist_singular(arm, reference)
    assert chosen[4] == pytest.approx(-0.5 * math.pi, abs=1e-3)
    assert np.abs(rounded - chosen).max() < 1e-9


@pytest.mark.parametrize('robot', ['iiwa14', 'franka'])
@pytest.mark.parametrize('sign', [1.0, -1.0])
def test_a_seven_joint_arm_leaves_its_wrist_singularity_in_the_lost_direction(robot, sign):
    # the second-order test of the reach took the lost direction alone, which reads a negative
    # form there: scaled, pinv and nullspace stopped the jog "beyond the reach" at 0 %, 74.5 mm
    # behind after 1 s on the iiwa (either way). With the arm's own null space in the test (the
    # elbow's self-motion), a motion off the set regains the lost part, and the jog is followed
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.tools.arm_compare import ConstantTwist, measure, scenarios
    arm, reference = seven_joint_arms()[robot]
    jog = next(case for case in scenarios(arm, reference) if case.case == 'wrist lost')
    jog = jog._replace(motion=ConstantTwist(sign * jog.motion.twist, jog.motion.duration))
    for name in ('scaled', 'pinv', 'nullspace'):
        row = measure(arm, jog, make_policy(name, arm_settings(arm)), name)
        assert row.outcome.startswith('followed after '), (name, row.outcome)
        assert float(row.outcome.split()[2].rstrip(',')) <= 0.2, (name, row.outcome)
        assert row.orientation_error <= 2.0, (name, row.orientation_error)
        assert row.peak_rate <= 1.0 + 1e-9
        if name == 'nullspace':
            assert row.position_error <= 7.0, row.position_error
            assert row.outcome.count(',') == 0, row.outcome  # followed to the end


def test_a_jog_followed_until_a_joint_stops_it_says_which():
    # a jog followed and then held by a position limit read "followed after 0.050 s, 0 % at the
    # end", the stop unnamed; a path's halt names it
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.tools.arm_compare import ConstantTwist, measure, scenarios
    arm, reference = seven_joint_arms()['franka']
    jog = next(case for case in scenarios(arm, reference) if case.case == 'wrist lost')
    jog = jog._replace(motion=ConstantTwist(-jog.motion.twist, jog.motion.duration))
    row = measure(arm, jog, make_policy('scaled', arm_settings(arm)), 'scaled')
    assert row.outcome == 'followed after 0.050 s, 0 % at the end (joint6 at its limit)'


def test_the_search_for_a_singular_pose_stops_where_no_joint_changes_it():
    # two prismatic joints: the Jacobian is the same everywhere, its smallest singular value 1
    # and its gradient 0; the Newton step divided by that gradient's square and the pose became
    # NaN, with a RuntimeWarning
    import warnings
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.tools.arm_compare import descended

    def slide(name, parent, child, axis):
        return (f'<joint name="{name}" type="prismatic"><parent link="{parent}"/>'
                f'<child link="{child}"/><axis xyz="{axis}"/>'
                '<limit lower="-1" upper="1" velocity="1" effort="1"/></joint>')
    arm = Arm('<robot name="slides">' + ''.join(f'<link name="{link}"/>' for link in
                                                ('base_link', 'a', 'tool0'))
              + slide('x', 'base_link', 'a', '1 0 0') + slide('y', 'a', 'tool0', '0 1 0')
              + '</robot>')
    start = np.array([0.1, 0.2])
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        assert descended(arm, start).tolist() == [0.1, 0.2]


def test_compares_own_reference_keeps_a_ur_class_arms_passages_clear_of_its_elbow():
    # before, the default was the candidate whose own smallest singular value was largest (0.8,
    # -0.8, ... rad): its elbow bent 0.8 rad, the passages straightened it, and tolerance
    # stopped on the rotation's near miss and at 29 % of the wrist's lost jog
    from wrist_singularity.core.arm import Arm
    from wrist_singularity.core.policies import make_policy
    from wrist_singularity.core.policies.settings import arm_settings
    from wrist_singularity.core.robots import robot_description
    from wrist_singularity.tools.arm_compare import (default_reference, measure, reach_margin,
                                                     REFERENCES, scenarios)
    arm = Arm(robot_description('ur5e'))
    reference = default_reference(arm)
    assert not np.allclose(reference, REFERENCES['ur5e']), 'the default is chosen, not given'
    cases = {case.case: case for case in scenarios(arm, reference)}
    assert reach_margin(arm, cases['line near'].start) > 0.1
    tolerance = math.radians(3.0)
    for name in ('line near', 'rotation near', 'wrist lost'):
        policy = make_policy('tolerance', arm_settings(arm, orientation_tolerance=tolerance))
        row = measure(arm, cases[name], policy, 'tolerance')
        if name == 'wrist lost':
            # the singular-starts goal: followed within 1 s, the tip within 5 mm, the tool 2 deg
            assert row.outcome.startswith('followed after 0.'), row.outcome
            assert row.position_error <= 5.0 and row.orientation_error <= 2.0, row
        else:
            assert row.outcome == 'arrived' and row.time_lost <= 0.05, (name, row)
            assert row.position_error < 1.0 and row.orientation_error <= 3.0 + 1e-6, (name, row)
    retract = measure(arm, cases['elbow retract'], make_policy('scaled', arm_settings(arm)),
                      'scaled')
    assert retract.outcome.startswith('followed after 0.0'), retract.outcome


def test_a_smallest_singular_value_at_the_rounding_prints_as_0():
    # on an exactly singular pose float64 leaves 0 to 3e-18, and which of them varied with the
    # process's history: the table printed 0 from one run and 1.6e-18 from another
    from wrist_singularity.tools.arm_compare import Row, table
    rows = [Row('start', 'tolerance', 1.0, None, None, 0.0, 0.0, 0.0, 0.06, smallest, '')
            for smallest in (0.0, 1.6e-18, 5.7e-17, 1.6e-12)]
    cells = [line.split(' | ')[-2] for line in table(rows).splitlines()[2:]]
    assert cells == ['0', '0', '0', '1.6e-12']
