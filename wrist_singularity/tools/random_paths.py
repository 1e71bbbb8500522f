"""
The policies side by side on a seeded set of random paths at the singularity.

Each path is two or three waypoints on the probe's sphere, about one of the
two singular points of the paper's wrist (the tip at ``(0, 0, -6)``,
theta = 90 deg, or at ``(0, 0, 6)``, theta = -90 deg), of one of three
kinds:

* ``through``: one great-circle arc straight through the singular point;
* ``near``: an arc that passes 1-10 deg from it;
* ``turning``: two arcs that meet at the singular point at a corner of
  30-150 deg, as the paper's path does.

The wrist starts with the tip on the first waypoint, a random roll and the
fourth joint at 0.  Every run is the ROS-free loop
(:func:`~wrist_singularity.core.simulation.simulate`).  A run is on time
when it arrives within :data:`ON_TIME` of the path's nominal time.  Per run
it records the peak joint rate, the smallest ``|cos(theta)|`` (the 3-axis
margin) and the smallest singular value of the 4-joint Jacobian (the
4-axis wrist's own margin: zero where its fourth axis lines up with its
second, at theta = +-90 deg and phi = +-90 deg).

Usage::

    python -m wrist_singularity.tools.random_paths --output docs/results
    python -m wrist_singularity.tools.random_paths --seed 1 2 3 4 5 --name fresh_seeds
"""

import argparse
import math
from pathlib import Path
import statistics
import sys
from typing import List, NamedTuple

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.analysis import nominal_duration
from wrist_singularity.core.geometry import normalize
from wrist_singularity.core.path import PathFollower, rotate
from wrist_singularity.core.policies import PolicySettings
from wrist_singularity.core.simulation import simulate
from wrist_singularity.core.wrist import PAPER_WRIST
from wrist_singularity.core.wrist_model import WristModel
from wrist_singularity.tools import arguments
from wrist_singularity.tools.report import write_csv

SEED = 20261215
"""The seed of the shipped set."""

COUNT = 80
"""Paths in the shipped set."""

HAND_RATES_DEG = (30.0, 45.0)
"""The two hand rates the set is run at (deg/s)."""

POLICIES = ('redundant', 'gradient', 'pinv', 'nullspace')
"""The 4-axis policies compared."""

ON_TIME = 0.1
"""Seconds late a run may arrive and count as on time: three control periods."""


class RandomPath(NamedTuple):
    """
    One path of the set.

    :param kind: ``through``, ``near`` or ``turning``
    :param side: +1 for the singular point at theta = 90 deg, -1 for -90 deg
    :param waypoints: tip positions (probe length 6)
    :param start: initial joints ``(psi, theta, phi, alpha)`` (rad)
    """

    kind: str
    side: int
    waypoints: list
    start: tuple


def _turned(vector, axis, angle):
    return rotate(vector, angle * normalize(axis))


def _start_joints(tip, roll):
    direction = normalize(tip)
    theta = -math.asin(max(-1.0, min(1.0, float(direction[2]))))
    psi = math.atan2(float(direction[1]), float(direction[0]))
    return (psi, theta, roll, 0.0)


def random_paths(seed: int = SEED, count: int = COUNT) -> List[RandomPath]:
    """
    Return the seeded set of paths.

    :param seed: the generator's seed
    :param count: how many paths
    :returns: list of :class:`RandomPath`, kinds and sides in turn
    """
    rng = np.random.default_rng(seed)
    kinds = ('through', 'near', 'turning')
    paths = []
    for index in range(count):
        kind, side = kinds[index % 3], (1, -1)[(index // 3) % 2]
        singular = np.array([0.0, 0.0, -side * 1.0])
        heading = rng.uniform(0.0, 2.0 * math.pi)
        tangent = np.array([math.cos(heading), math.sin(heading), 0.0])
        normal = np.cross(singular, tangent)
        before, after = rng.uniform(math.radians(40), math.radians(80), 2)
        if kind == 'near':
            offset = math.radians(rng.uniform(1.0, 10.0)) * rng.choice((-1.0, 1.0))
            centre = _turned(singular, tangent, offset)
            normal = np.cross(centre, tangent)
            points = [_turned(centre, normal, -before), _turned(centre, normal, after)]
        elif kind == 'through':
            points = [_turned(singular, normal, -before), _turned(singular, normal, after)]
        else:
            corner = math.radians(rng.uniform(30.0, 150.0))
            out_tangent = _turned(tangent, singular, math.pi - corner)
            points = [_turned(singular, normal, -before), singular,
                      _turned(singular, np.cross(singular, out_tangent), after)]
        waypoints = [tuple(float(c) for c in paper.PROBE_LENGTH * normalize(p)) for p in points]
        roll = rng.uniform(-math.pi / 2, math.pi / 2)
        paths.append(RandomPath(kind, side, waypoints, _start_joints(waypoints[0], roll)))
    return paths


class Result(NamedTuple):
    """
    One run's figures.

    :param on_time: arrived within :data:`ON_TIME` of the nominal time
    :param delay: arrival minus nominal time (s), or None when it did not arrive
    :param peak_rate_deg: the largest commanded joint rate (deg/s)
    :param min_cos_theta: the smallest ``|cos(theta)|``
    :param min_singular_value: the smallest singular value of the 4-joint Jacobian
    """

    on_time: bool
    delay: object
    peak_rate_deg: float
    min_cos_theta: float
    min_singular_value: float


def run_path(policy: str, path: RandomPath, hand_rate: float,
             settings: PolicySettings = PolicySettings()) -> Result:
    """
    Run one policy on one path.

    :param policy: the policy's name
    :param path: a :class:`RandomPath`
    :param hand_rate: the hand's angular speed (rad/s)
    :param settings: the policies' settings
    :returns: a :class:`Result`
    """
    nominal = nominal_duration(path.waypoints, hand_rate)
    trajectory = simulate(policy, settings, WristModel(path.start),
                          PathFollower(path.waypoints, hand_rate), duration=nominal + 6.0)
    delay = (None if trajectory.arrival_time is None
             else trajectory.arrival_time - paper.PERIOD - nominal)
    singular_values = [np.linalg.svd(PAPER_WRIST.jacobian(joints), compute_uv=False)[-1]
                       for joints in trajectory.joints]
    return Result(delay is not None and delay <= ON_TIME, delay,
                  math.degrees(float(np.max(np.abs(trajectory.joint_rate_cmd)))),
                  float(np.min(np.abs(np.cos(trajectory.joints[:, 1])))),
                  float(np.min(singular_values)))


def compare(paths: List[RandomPath], policies=POLICIES, hand_rates_deg=HAND_RATES_DEG,
            seeds=None):
    """
    Run every policy on every path at each hand rate and summarise.

    :param paths: the set, or the sets of several seeds one after the other
    :param policies: policy names
    :param hand_rates_deg: hand rates (deg/s)
    :param seeds: for paths from several seeds, the seed of each path: the rows
        then also count the paths on time seed by seed
    :returns: list of dict rows, one per policy and hand rate
    """
    rows = []
    for rate in hand_rates_deg:
        for policy in policies:
            results = [run_path(policy, path, math.radians(rate)) for path in paths]
            delays = [r.delay for r in results]
            row = {
                'hand rate (deg/s)': rate,
                'policy': policy,
                'on time': f'{sum(r.on_time for r in results)} of {len(results)}',
                'worst delay (s)': ('never arrives' if None in delays else max(delays)),
                'median peak joint rate (deg/s)': statistics.median(
                    r.peak_rate_deg for r in results),
                'largest peak joint rate (deg/s)': max(r.peak_rate_deg for r in results),
                'worst smallest singular value of J4': min(r.min_singular_value
                                                           for r in results),
                'median smallest singular value of J4': statistics.median(
                    r.min_singular_value for r in results),
                'worst min \\|cos(theta)\\|': min(r.min_cos_theta for r in results),
            }
            if seeds is not None:
                row['on time per seed'] = ', '.join(
                    str(sum(r.on_time for r, s in zip(results, seeds) if s == seed))
                    for seed in dict.fromkeys(seeds))
            rows.append(row)
    return rows


def markdown(rows):
    """
    Return rows as a Markdown table.

    :param rows: list of dicts with the same keys
    :returns: text
    """
    keys = list(rows[0])
    lines = ['| ' + ' | '.join(keys) + ' |', '|' + '---|' * len(keys)]
    for row in rows:
        lines.append('| ' + ' | '.join(f'{v:.3g}' if isinstance(v, float) else str(v)
                                       for v in row.values()) + ' |')
    return '\n'.join(lines) + '\n'


def main(args=None):
    """
    Run the set and write the table.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--seed', type=arguments.seed, nargs='+', default=[SEED],
                        help=f'one seed, or several: their sets together (default {SEED})')
    parser.add_argument('--count', type=arguments.count, default=COUNT, help='paths per seed')
    parser.add_argument('--output', type=Path, default=Path('output'),
                        help='folder for the .md and .csv tables')
    parser.add_argument('--name', default='random_paths', help="the tables' file name")
    options = parser.parse_args(args)
    arguments.output_folder(parser, options.output)
    paths, seeds = [], []
    for seed in options.seed:
        paths += random_paths(seed, options.count)
        seeds += [seed] * options.count
    rows = compare(paths, seeds=seeds if len(options.seed) > 1 else None)
    text = markdown(rows)
    (options.output / f'{options.name}.md').write_text(text)
    write_csv(rows, options.output / f'{options.name}.csv')
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
