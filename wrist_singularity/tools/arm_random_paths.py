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

Usage::

    python -m wrist_singularity.tools.arm_random_paths --seed 1 2 3 --output docs/results
"""

import argparse
import math
from pathlib import Path
import sys
from typing import Dict, List, NamedTuple, Optional, Sequence

import numpy as np

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.arm_motion import (least_time, Line, rotation_about, ToolRotation,
                                               walk_to)
from wrist_singularity.core.policies import make_policy
from wrist_singularity.core.policies.settings import arm_settings
from wrist_singularity.core.position_limits import PositionLimits
from wrist_singularity.core.robots import robot_description, ROBOTS
from wrist_singularity.tools import arguments
from wrist_singularity.tools.arm_compare import (LINE_HALF_LENGTH, LINE_SPEED, measure,
                                                 ORIENTATION_TOLERANCE, REFERENCES, Row,
                                                 Scenario, servo_reference,
                                                 singular_value_text, square_to_free_axis,
                                                 tolerance_argument, TURN_HALF_ANGLE, TURN_RATE,
                                                 wrist_singular)

SEEDS = (1, 2, 3)
"""The seeds of the shipped set."""

COUNT = 8
"""Paths per seed and arm."""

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
    rng = np.random.default_rng(seed)
    limits = PositionLimits(arm.position_limits, arm.joint_names)
    wrist = len(arm.joint_names) - 2
    found: List[Scenario] = []
    while len(found) < count:
        for _ in range(ATTEMPTS):
            scenario = _draw(arm, np.asarray(reference, dtype=float), rng, wrist, limits,
                             len(found), free_axis)
            if scenario is not None:
                found.append(scenario)
                break
        else:
            raise TooFewPaths(f'seed {seed}: no reachable path in {ATTEMPTS} draws')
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


def run_set(robot: str, seeds: Sequence[int], count: int = COUNT, servo: bool = True,
            orientation_tolerance: Optional[float] = None) -> List[Summary]:
    """
    Run one shipped arm's random set under scaled, its recommended choice and Servo's rule.

    :param robot: a shipped arm's name (one of :data:`KINDS`)
    :param seeds: the seeds
    :param count: paths per seed
    :param servo: run MoveIt Servo's rule too, where the source tree is at hand
    :param orientation_tolerance: in place of the choice's own (rad), where it sets one; None:
        the choice as recommended
    :returns: one :class:`Summary` per rule
    """
    shipped = ROBOTS[robot]
    description = robot_description(robot)
    arm = Arm(description, shipped.base_link, shipped.tip_link)
    choice = with_tolerance(KINDS[robot][1], orientation_tolerance)
    task_arm = Arm(description, shipped.base_link, shipped.tip_link, choice.free_axes)
    paths = [path for seed in seeds
             for path in random_paths(arm, REFERENCES[robot], seed, count, task_arm.free_axis)]
    rules = [('scaled', arm, lambda: make_policy('scaled', arm_settings(arm))),
             (f'{choice.policy}, {choice.setting}', task_arm,
              lambda: make_policy(choice.policy, arm_settings(task_arm, **choice.settings)))]
    reference = servo_reference() if servo else None
    if reference is not None:
        rules.append((reference[0], arm, lambda: reference[1](arm)))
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
    lines = ['| arm | rule | on time | arrived | worst delay (s) | worst tip error (mm) | '
             'worst tool error (deg) | peak joint rate / limit | smallest singular value |',
             '|---|---|---|---|---|---|---|---|---|']
    for row in summaries:
        delay = 'did not arrive' if row.worst_delay is None else f'{row.worst_delay:.3f}'
        lines.append(f'| {KINDS[row.robot][0]} | {row.rule} | {row.on_time} of {row.paths} | '
                     f'{row.arrived} of {row.paths} | {delay} | {row.tip:.3f} | '
                     f'{row.tool:.3f} | {row.peak:.2f} | {singular_value_text(row.smallest)} |')
    return '\n'.join(lines) + '\n'


def main(args=None) -> int:
    """
    Run the random sets and write ``arm_random_paths.md``.

    :param args: arguments (see ``--help``), or None
    :returns: 0, or 2 when an argument is refused or a seed draws too few paths (the reason
        on standard error)
    """
    parser = argparse.ArgumentParser(prog='arm_random_paths',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--seed', type=arguments.seed, nargs='+', default=list(SEEDS),
                        help=f'seeds of the sets (default: {" ".join(map(str, SEEDS))})')
    parser.add_argument('--count', type=arguments.count, default=COUNT,
                        help=f'paths per seed and arm (default: {COUNT})')
    parser.add_argument('--robots', nargs='+', default=list(KINDS), choices=list(KINDS))
    parser.add_argument('--no-servo', dest='servo', action='store_false',
                        help="leave out MoveIt Servo's rule")
    parser.add_argument('--orientation-tolerance', type=tolerance_argument, default=None,
                        help='orientation_tolerance of the choices that set one, in place of '
                             'the recommended 3 deg, rad (0: none)')
    parser.add_argument('--output', type=Path, default=Path('output'),
                        help='folder for arm_random_paths.md (default: ./output)')
    options = parser.parse_args(args)
    arguments.output_folder(parser, options.output)
    summaries: List[Summary] = []
    try:
        for robot in options.robots:
            print(f'{robot}: {len(options.seed)} seeds of {options.count} paths', flush=True)
            summaries += run_set(robot, options.seed, options.count, options.servo,
                                 options.orientation_tolerance)
    except TooFewPaths as error:
        print(f'arm_random_paths: {error}', file=sys.stderr)
        return 2
    text = table(summaries)
    (options.output / 'arm_random_paths.md').write_text(text)
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
