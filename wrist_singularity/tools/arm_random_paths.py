"""
The arm policies on seeded random paths through and near each arm's wrist singularity.

For each shipped arm and each seed, paths nobody tuned for: from the arm's
reference pose (``arm_compare.REFERENCES``) the first joints are moved by up
to 0.3 rad and the second-last joint turned to where the Jacobian's smallest
singular value is least (the wrist singularity; on a 7-joint arm, whose wrist
is singular only with two of its joints set, those two:
:func:`~wrist_singularity.tools.arm_compare.wrist_singular`). There, the tool
is tilted by a random 0-2 deg about a random axis (0 deg: through the
singularity), and the path is either a line of the tip, 0.2 m at 0.1 m/s in a
random direction, the orientation fixed, or a turn of the tool about a random
axis through its point, 0.4 rad at 0.2 rad/s; half of each. A path whose start
is beyond a joint limit, or one of whose poses is out of reach, is drawn
again. Every path is run in the core's loop at 200 Hz
(:func:`~wrist_singularity.tools.arm_compare.measure`) under ``scaled``, the
recommended policy of each kind of arm, and MoveIt Servo's rule where the
source tree is at hand; on time is at most :data:`ON_TIME` late.

With ``--jogs``, jogs out of the singularity instead (:func:`random_jogs`): each
drawn pose turned onto the wrist's singular set, and from there a jog of 1 s
in the direction it has lost, in one sense or the other at random (0.1 m/s
and 0.2 rad/s in its parts, as ``compare``'s ``wrist lost``), on the arms
whose task is the whole twist.  A jog is followed once the tip makes 90 % of
the command for 0.1 s (:func:`~wrist_singularity.tools.arm_compare.jog_following`);
its errors are from the jog's own pose; ``--off-the-set`` starts each jog with
the second-last joint turned that far off the set (a robot at rest near it).
``--max-joint-accel`` runs the policies within an acceleration limit, as the
controller's ``max_joint_accel``.

Usage::

    python -m wrist_singularity.tools.arm_random_paths --seed 1 2 3 --output docs/results
    python -m wrist_singularity.tools.arm_random_paths --jogs --seed 1 2 3 --output docs/results
"""

import argparse
import math
from pathlib import Path
import sys
from typing import Dict, List, NamedTuple, Optional, Sequence

import numpy as np

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.arm_motion import (ConstantTwist, least_time, Line, rotation_about,
                                               run, ToolRotation, walk_to)
from wrist_singularity.core.policies import make_policy
from wrist_singularity.core.policies.settings import arm_settings
from wrist_singularity.core.position_limits import PositionLimits
from wrist_singularity.core.robots import robot_description, ROBOTS
from wrist_singularity.tools import arguments
from wrist_singularity.tools.arm_compare import (FOLLOWED, JOG_DURATION, jog_errors,
                                                 jog_following, jogs, LINE_HALF_LENGTH,
                                                 LINE_SPEED, measure,
                                                 ORIENTATION_TOLERANCE, peak_ratio, RATE,
                                                 REFERENCES, Row, Scenario, servo_reference,
                                                 SINGULAR, singular_value_text,
                                                 smallest_singular_value, square_to_free_axis,
                                                 tolerance_argument, TURN_HALF_ANGLE, TURN_RATE,
                                                 wrist_singular)

SEEDS = (1, 2, 3)
"""The seeds of the shipped set."""

COUNT = 8
"""Paths per seed and arm."""

JOGS = 4
"""Jogs per seed and arm."""

FOLLOWED_WITHIN = 1.0
"""The singular-starts goal: the tip moving as commanded within this time (s)."""

ON_TIME = 0.05
"""A path arrived at most this late (s) is on time: the arm issue's goal."""

MOVED = 0.3
"""How far (rad) the joints before the wrist are moved from the reference, at most."""

MISS = math.radians(2.0)
"""The largest tilt of the tool off the singular pose (rad)."""

ATTEMPTS = 20
"""Draws allowed per path before the seed is said to give too few."""


class TooFewPaths(ValueError):
    """A seed gave no reachable path within :data:`ATTEMPTS` draws."""


class Choice(NamedTuple):
    """
    What is recommended for a kind of arm: a policy and its setting.

    :param policy: the policy's name
    :param setting: words for the setting
    :param settings: the :class:`PolicySettings` fields it sets
    :param free_axes: the task's free axes
    """

    policy: str
    setting: str
    settings: Dict[str, float]
    free_axes: tuple = ()


KINDS = {
    'ur5e': ('6 joints, offset wrist (UR)',
             Choice('tolerance', 'orientation_tolerance 3 deg',
                    {'orientation_tolerance': ORIENTATION_TOLERANCE})),
    'kr6': ('6 joints, spherical wrist (KUKA KR)',
            Choice('tolerance', 'orientation_tolerance 3 deg',
                   {'orientation_tolerance': ORIENTATION_TOLERANCE})),
    'iiwa14': ('7 joints (iiwa, Franka)',
               Choice('nullspace', 'orientation_tolerance 3 deg',
                      {'orientation_tolerance': ORIENTATION_TOLERANCE})),
    'ur5e_torch': ('6 joints, a bent tool free about its axis',
                   Choice('pinv', 'free_axes rz', {}, ('rz',))),
}
"""Per shipped arm: the kind it stands for and the choice measured."""

JOG_ROBOTS = tuple(robot for robot, (_, choice) in KINDS.items() if not choice.free_axes)
"""The arms jogged: those whose task is the whole twist."""


def random_paths(arm: Arm, reference: Sequence[float], seed: int, count: int = COUNT,
                 free_axis: Optional[int] = None) -> List[Scenario]:
    """
    Return a seed's random paths through and near an arm's wrist singularity.

    :param arm: the arm, its whole twist the task
    :param reference: a pose away from its singularities
    :param seed: the random generator's seed
    :param count: how many paths
    :param free_axis: for a tool free about one of its axes (0, 1, 2: x, y, z), the turns'
        axes are square to it, as in :func:`~wrist_singularity.tools.arm_compare.scenarios`
    :returns: the paths, named ``line k`` or ``rotation k``, their miss in the name
    :raises TooFewPaths: when a path cannot be drawn within its attempts
    """
    limits = PositionLimits(arm.position_limits, arm.joint_names)
    wrist = len(arm.joint_names) - 2
    return _drawn(seed, count, 'no reachable path',
                  lambda rng, index: _draw(arm, np.asarray(reference, dtype=float), rng, wrist,
                                           limits, index, free_axis))


def _drawn(seed, count, failure, draw):
    # count scenarios, each of the first of ATTEMPTS draws that gives one
    rng = np.random.default_rng(seed)
    found: List[Scenario] = []
    while len(found) < count:
        for _ in range(ATTEMPTS):
            scenario = draw(rng, len(found))
            if scenario is not None:
                found.append(scenario)
                break
        else:
            raise TooFewPaths(f'seed {seed}: {failure} in {ATTEMPTS} draws')
    return found


def _unit(rng):
    vector = rng.normal(size=3)
    return vector / np.linalg.norm(vector)


def _draw(arm, reference, rng, wrist, limits, index, free_axis):
    pose = reference.copy()
    pose[:wrist] += rng.uniform(-MOVED, MOVED, wrist)
    _, singular = wrist_singular(arm, pose)
    position, rotation = arm.pose(singular)
    miss = float(rng.uniform(0.0, MISS))
    turned = rotation_about(_unit(rng), miss) @ rotation
    name = f'{miss * 180.0 / math.pi:.1f} deg'
    if index % 2 == 0:
        direction = _unit(rng)
        first, last = (position - LINE_HALF_LENGTH * direction,
                       position + LINE_HALF_LENGTH * direction)
        start = walk_to(arm, singular, first, turned)
        motion = Line(first, last, turned, LINE_SPEED)
        case = f'line {index + 1} ({name})'
    else:
        axis = _unit(rng)
        if free_axis is not None:
            axis = square_to_free_axis(axis, turned, free_axis)
        first = rotation_about(axis, -TURN_HALF_ANGLE) @ turned
        start = walk_to(arm, singular, position, first)
        motion = ToolRotation(position, first, axis, 2.0 * TURN_HALF_ANGLE, TURN_RATE,
                              free_axis)
        case = f'rotation {index + 1} ({name})'
    if start is None or limits.outside(start) is not None:
        return None
    if least_time(arm, start, motion) is None:
        return None  # a pose of the path is out of reach: no rule could follow it
    return Scenario(case, start, motion)


class Summary(NamedTuple):
    """
    One rule on one arm's set of paths.

    :param robot: the shipped arm's name
    :param rule: the rule's name and setting
    :param paths: how many paths
    :param on_time: how many arrived at most :data:`ON_TIME` late
    :param worst_delay: the latest arrival's delay (s), None when one did not arrive
    :param arrived: how many arrived at all
    :param tip: the worst tip error (mm)
    :param tool: the worst tool error (deg)
    :param peak: the largest joint rate over its limit
    :param smallest: the smallest singular value met
    """

    robot: str
    rule: str
    paths: int
    on_time: int
    worst_delay: Optional[float]
    arrived: int
    tip: float
    tool: float
    peak: float
    smallest: float


def summary(robot: str, rule: str, rows: Sequence[Row]) -> Summary:
    """
    Sum up one rule's rows on a set of paths.

    :param robot: the arm's name
    :param rule: the rule's words
    :param rows: its rows, one per path
    :returns: a :class:`Summary`
    """
    delays = [row.time_lost for row in rows]
    arrived = [delay for delay in delays if delay is not None]
    return Summary(robot, rule, len(rows), sum(delay <= ON_TIME for delay in arrived),
                   max(arrived) if len(arrived) == len(rows) and arrived else None,
                   len(arrived), max(row.position_error for row in rows),
                   max(row.orientation_error for row in rows),
                   max(row.peak_rate for row in rows), min(row.smallest for row in rows))


def random_jogs(arm: Arm, reference: Sequence[float], seed: int,
                count: int = JOGS) -> List[Scenario]:
    """
    Return a seed's random jogs out of an arm's wrist singularity, in the direction it lost.

    :param arm: the arm, its whole twist the task
    :param reference: a pose away from its singularities
    :param seed: the random generator's seed
    :param count: how many jogs
    :returns: the jogs, named ``jog k``, each from an exactly singular pose, its poses
        within the reach (a jog that leaves it is drawn again)
    :raises TooFewPaths: when a pose cannot be drawn within its attempts
    """
    limits = PositionLimits(arm.position_limits, arm.joint_names)
    wrist = len(arm.joint_names) - 2

    def draw(rng, index):
        pose = np.asarray(reference, dtype=float).copy()
        pose[:wrist] += rng.uniform(-MOVED, MOVED, wrist)
        _, singular = wrist_singular(arm, pose)
        sense = 1.0 if rng.uniform() < 0.5 else -1.0
        if (limits.outside(singular) is not None
                or smallest_singular_value(arm, singular) > SINGULAR):
            return None
        motion = ConstantTwist(sense * jogs(arm, singular)[0][1], JOG_DURATION)
        if walk_to(arm, singular, *motion.moved(*arm.pose(singular), JOG_DURATION)) is None:
            return None  # the jog leaves the reach: no rule could follow it
        return Scenario(f'jog {index + 1}', singular, motion)

    return _drawn(seed, count, 'no jog from a singular pose within the limits and the reach',
                  draw)


class JogSummary(NamedTuple):
    """
    One rule on one arm's set of jogs.

    :param robot: the shipped arm's name
    :param rule: the rule's name and setting
    :param jogs: how many jogs
    :param followed: how many were followed within :data:`FOLLOWED_WITHIN`
    :param to_the_end: how many of those still made
        :data:`~wrist_singularity.tools.arm_compare.FOLLOWED` of the command at the jog's end
    :param latest: the latest a jog was followed (s), None when one was not
    :param tip: the worst tip error (mm)
    :param tool: the worst tool error (deg)
    :param peak: the largest joint rate over its limit
    """

    robot: str
    rule: str
    jogs: int
    followed: int
    to_the_end: int
    latest: Optional[float]
    tip: float
    tool: float
    peak: float


def jog_summary(robot: str, rule: str, arm: Arm, jogs_run: Sequence) -> JogSummary:
    """
    Sum up one rule's runs of a set of jogs.

    :param robot: the arm's name
    :param rule: the rule's words
    :param arm: the arm
    :param jogs_run: ``(scenario, run)`` pairs
    :returns: a :class:`JogSummary`
    """
    followed, ends, tips, tools, peaks = [], 0, [], [], []
    for scenario, result in jogs_run:
        time, share = jog_following(result, scenario.motion)
        if time is not None and time <= FOLLOWED_WITHIN:
            followed.append(time)
            ends += share >= FOLLOWED
        tip, tool = jog_errors(arm, result, scenario.motion)
        tips.append(1e3 * float(np.max(tip, initial=0.0)))
        tools.append(math.degrees(float(np.max(tool, initial=0.0))))
        peaks.append(peak_ratio(arm, result))
    return JogSummary(robot, rule, len(jogs_run), len(followed), ends,
                      max(followed) if len(followed) == len(jogs_run) and followed else None,
                      max(tips, default=0.0), max(tools, default=0.0), max(peaks, default=0.0))


def run_jogs(robot: str, seeds: Sequence[int], count: int = JOGS, servo: bool = True,
             orientation_tolerance: Optional[float] = None, max_joint_accel: float = 0.0,
             off_the_set: float = 0.0) -> List[JogSummary]:
    """
    Run one shipped arm's random jogs under scaled, its recommended choice and Servo's rule.

    The parameters are :func:`run_set`'s, ``count`` jogs per seed, on an arm whose task is
    the whole twist; ``off_the_set`` (rad) turns the second-last joint of each start by that
    much off the singular set, the jog the same (a robot at rest near the set, not on it).

    :returns: one :class:`JogSummary` per rule
    :raises ValueError: for an arm whose recommended task leaves an axis free
    """
    arm, task_arm, rules = rules_of(robot, servo, orientation_tolerance, max_joint_accel)
    if task_arm.free_axes:
        raise ValueError(f'{robot}: its task leaves {list(task_arm.free_axes)} free; jogs take '
                         'the whole twist')
    found = [jog for seed in seeds for jog in random_jogs(arm, REFERENCES[robot], seed, count)]
    if off_the_set:
        turned = np.zeros(len(arm.joint_names))
        turned[-2] = off_the_set
        found = [jog._replace(start=jog.start + turned) for jog in found]
    return [jog_summary(robot, name, arm,
                        [(jog, run(arm, factory(), jog.start, jog.motion, RATE)) for jog in found])
            for name, _, factory in rules]


def rules_of(robot: str, servo: bool, orientation_tolerance: Optional[float],
             max_joint_accel: float):
    """
    Return a shipped arm, its task's arm, and the rules a random set runs on it.

    :param robot: a shipped arm's name (one of :data:`KINDS`)
    :param servo: MoveIt Servo's rule too, where the source tree is at hand
    :param orientation_tolerance: in place of the choice's own (rad), where it sets one; None:
        the choice as recommended
    :param max_joint_accel: the policies' acceleration limit (rad/s^2; 0: none); Servo's rule
        runs without one
    :returns: ``(arm, task arm, [(name, chain, factory of a fresh rule)])``: scaled, the
        recommended choice, and Servo's rule where asked and at hand
    """
    shipped = ROBOTS[robot]
    description = robot_description(robot)
    arm = Arm(description, shipped.base_link, shipped.tip_link)
    choice = with_tolerance(KINDS[robot][1], orientation_tolerance)
    task_arm = Arm(description, shipped.base_link, shipped.tip_link, choice.free_axes)
    limit = {'max_joint_accel': max_joint_accel}
    rules = [('scaled', arm, lambda: make_policy('scaled', arm_settings(arm, **limit))),
             (f'{choice.policy}, {choice.setting}', task_arm,
              lambda: make_policy(choice.policy,
                                  arm_settings(task_arm, **dict(choice.settings, **limit))))]
    reference = servo_reference() if servo else None
    if reference is not None:
        rules.append((reference[0], arm, lambda: reference[1](arm)))
    return arm, task_arm, rules


def run_set(robot: str, seeds: Sequence[int], count: int = COUNT, servo: bool = True,
            orientation_tolerance: Optional[float] = None,
            max_joint_accel: float = 0.0) -> List[Summary]:
    """
    Run one shipped arm's random set under scaled, its recommended choice and Servo's rule.

    :param robot: a shipped arm's name (one of :data:`KINDS`)
    :param seeds: the seeds
    :param count: paths per seed
    :param servo: run MoveIt Servo's rule too, where the source tree is at hand
    :param orientation_tolerance: in place of the choice's own (rad), where it sets one; None:
        the choice as recommended
    :param max_joint_accel: the policies' acceleration limit (rad/s^2; 0: none); Servo's rule
        runs without one
    :returns: one :class:`Summary` per rule
    """
    arm, task_arm, rules = rules_of(robot, servo, orientation_tolerance, max_joint_accel)
    paths = [path for seed in seeds
             for path in random_paths(arm, REFERENCES[robot], seed, count, task_arm.free_axis)]
    return [summary(robot, name, [measure(chain, path, factory(), name) for path in paths])
            for name, chain, factory in rules]


def with_tolerance(choice: Choice, orientation_tolerance: Optional[float]) -> Choice:
    """
    Return a choice with another orientation tolerance, where it sets one.

    :param choice: a recommended choice
    :param orientation_tolerance: rad, or None for the choice as it is
    :returns: the choice, its setting's words saying the tolerance (none at 0)
    """
    if orientation_tolerance is None or 'orientation_tolerance' not in choice.settings:
        return choice
    setting = (f'orientation_tolerance {math.degrees(orientation_tolerance):.3g} deg'
               if orientation_tolerance > 0.0 else 'none')
    return choice._replace(setting=setting, settings=dict(
        choice.settings, orientation_tolerance=orientation_tolerance))


def table(summaries: Sequence[Summary]) -> str:
    """
    Return the summaries as a Markdown table.

    :param summaries: from :func:`run_set`
    :returns: Markdown
    """
    return _markdown(('arm', 'rule', 'on time', 'arrived', 'worst delay (s)',
                      'worst tip error (mm)', 'worst tool error (deg)',
                      'peak joint rate / limit', 'smallest singular value'),
                     [(KINDS[row.robot][0], row.rule, f'{row.on_time} of {row.paths}',
                       f'{row.arrived} of {row.paths}',
                       'did not arrive' if row.worst_delay is None else f'{row.worst_delay:.3f}',
                       f'{row.tip:.3f}', f'{row.tool:.3f}', f'{row.peak:.2f}',
                       singular_value_text(row.smallest)) for row in summaries])


def _markdown(headers, rows):
    lines = ['| ' + ' | '.join(headers) + ' |', '|' + '---|' * len(headers)]
    lines += ['| ' + ' | '.join(cells) + ' |' for cells in rows]
    return '\n'.join(lines) + '\n'


def jog_table(summaries: Sequence[JogSummary]) -> str:
    """
    Return the jogs' summaries as a Markdown table.

    :param summaries: from :func:`run_jogs`
    :returns: Markdown
    """
    return _markdown(('arm', 'rule', f'followed within {FOLLOWED_WITHIN:g} s', 'to its end',
                      'latest followed (s)', 'worst tip error (mm)', 'worst tool error (deg)',
                      'peak joint rate / limit'),
                     [(KINDS[row.robot][0], row.rule, f'{row.followed} of {row.jogs}',
                       f'{row.to_the_end} of {row.jogs}',
                       'not followed' if row.latest is None else f'{row.latest:.3f}',
                       f'{row.tip:.3f}', f'{row.tool:.3f}', f'{row.peak:.2f}')
                      for row in summaries])


MAX_OFF_THE_SET = 0.1
"""The farthest (rad) ``--off-the-set`` turns a jog's start off the singular set."""


def off_the_set_argument(text: str) -> float:
    """
    Return a turn off the singular set (rad), or refuse the argument.

    :param text: the argument
    :returns: the turn, within :data:`MAX_OFF_THE_SET` either way
    :raises argparse.ArgumentTypeError: otherwise
    """
    value = arguments.finite(text)
    if abs(value) > MAX_OFF_THE_SET:
        raise argparse.ArgumentTypeError(f'must be within {MAX_OFF_THE_SET:g} rad of the set '
                                         f'either way, got {text!r}')
    return value


def main(args=None) -> int:
    """
    Run the random sets and write ``arm_random_paths.md`` (``arm_random_jogs.md`` with --jogs).

    :param args: arguments (see ``--help``), or None
    :returns: 0, or 2 when an argument is refused or a seed draws too few paths (the reason
        on standard error)
    """
    parser = argparse.ArgumentParser(prog='arm_random_paths',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--seed', type=arguments.seed, nargs='+', default=list(SEEDS),
                        help=f'seeds of the sets (default: {" ".join(map(str, SEEDS))})')
    parser.add_argument('--count', type=arguments.count, default=None,
                        help=f'paths per seed and arm (default: {COUNT}; jogs: {JOGS})')
    parser.add_argument('--robots', nargs='+', default=None, choices=list(KINDS),
                        help='the arms (default: every one; jogs: those whose task is the whole '
                             f'twist, {" ".join(JOG_ROBOTS)})')
    parser.add_argument('--jogs', action='store_true',
                        help='jogs out of the wrist singularity in the direction it lost, in '
                             'place of paths through and near it')
    parser.add_argument('--off-the-set', type=off_the_set_argument, default=0.0,
                        help='with --jogs, start each jog with the second-last joint turned '
                             f'this far off the singular set, rad (at most {MAX_OFF_THE_SET:g}; '
                             'default: 0, on it)')
    parser.add_argument('--max-joint-accel', type=arguments.non_negative, default=0.0,
                        help="the policies' limit on every joint's rate change, rad/s^2, as "
                             "the controller's max_joint_accel (default: 0, none; Servo's "
                             'rule runs without one)')
    parser.add_argument('--no-servo', dest='servo', action='store_false',
                        help="leave out MoveIt Servo's rule")
    parser.add_argument('--orientation-tolerance', type=tolerance_argument, default=None,
                        help='orientation_tolerance of the choices that set one, in place of '
                             'the recommended 3 deg, rad (0: none)')
    parser.add_argument('--output', type=Path, default=Path('output'),
                        help='folder for arm_random_paths.md, or arm_random_jogs.md with --jogs '
                             '(default: ./output)')
    options = parser.parse_args(args)
    arguments.output_folder(parser, options.output)
    robots = options.robots or list(JOG_ROBOTS if options.jogs else KINDS)
    if options.jogs and set(robots) - set(JOG_ROBOTS):
        parser.error(f'--jogs: {" ".join(sorted(set(robots) - set(JOG_ROBOTS)))} leaves an axis '
                     f'free; jogs take the whole twist ({" ".join(JOG_ROBOTS)})')
    if options.off_the_set and not options.jogs:
        parser.error('--off-the-set: only with --jogs (the paths pass the set by their miss)')
    count = options.count or (JOGS if options.jogs else COUNT)
    what, name = ('jogs', 'arm_random_jogs.md') if options.jogs else ('paths',
                                                                      'arm_random_paths.md')
    summaries: list = []
    try:
        for robot in robots:
            print(f'{robot}: {len(options.seed)} seeds of {count} {what}', flush=True)
            if options.jogs:
                summaries += run_jogs(robot, options.seed, count, options.servo,
                                      options.orientation_tolerance, options.max_joint_accel,
                                      options.off_the_set)
            else:
                summaries += run_set(robot, options.seed, count, options.servo,
                                     options.orientation_tolerance, options.max_joint_accel)
    except TooFewPaths as error:
        print(f'arm_random_paths: {error}', file=sys.stderr)
        return 2
    text = jog_table(summaries) if options.jogs else table(summaries)
    (options.output / name).write_text(text)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
