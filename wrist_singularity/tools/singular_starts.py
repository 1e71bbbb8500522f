"""
Every wrist geometry started on its singularity, under every policy it runs, in every direction.

For each of the package's wrists (the 12 three-axis sequences and the 24
four-axis ones), each policy the wrist supports, and each command, a ROS-free
run (:class:`~wrist_singularity.core.wrist_model.WristModel` as the plant,
the policy at 30 Hz, 3 s) starts exactly on the singular configuration, and
again 1e-9 rad off it:

* the 3-axis singularity: the second joint at 0 (proper Euler) or 90 deg
  (Tait-Bryan), the others at 0;
* on a four-axis wrist also its own singularity, where the fourth axis lines
  up with the second as well (found by search along the third joint).

The commands are constant hand rates of 30 deg/s in the hand frame: along
the direction the wrist loses there (``lost``), along one it can still make
(``kept``), and along three seeded random ones (``random``).

A run is judged by what issue-free motion looks like (:func:`judge`):

* ``error``: the hand-rate error ``|s w - J q_dot| / |w|``, ``s`` the
  policy's time scale: below 10 % by 0.5 s for a kept direction, by 2 s for
  the others, and from then on;
* ``reversals``: no joint's rate above 1 deg/s changes sign on three steps
  in a row (``+ - + -``: a rate that reverses step after step; one step
  that corrects and then carries on, ``+ - +``, is not that);
* ``spin``: no joint turns above 1 deg/s for more than 0.2 s while the hand
  moves at under 1 % of a command the wrist can make, that is one with less
  than 1 % of it along the directions whose singular value does not let it
  make 1 % of the command within the joints' rate limit (``s < 0.01 |w| /
  max_joint_rate``).  With a part of the command it cannot make, the wrist
  may turn with the hand waiting: that is how it gets out, and ``error``
  bounds how long it may take;
* ``moving``: by the end the hand turns as commanded at a tenth of the
  commanded speed or more (the time scaling may still slow it).

Usage::

    python -m wrist_singularity.tools.singular_starts [--axes zyz zyzy] [--policies scaled]
        [--seed 34]
"""

import argparse
from dataclasses import dataclass
import math
import sys
from typing import List, Optional, Tuple
import warnings

import numpy as np

from wrist_singularity.core import paper
from wrist_singularity.core.policies import make_policy, PolicySettings, WRIST_POLICIES
from wrist_singularity.core.wrist import SEQUENCES, Wrist, wrist_problem
from wrist_singularity.core.wrist_model import WristModel
from wrist_singularity.tools import arguments

GEOMETRIES = SEQUENCES + tuple(axes + last for axes in SEQUENCES for last in 'xyz'
                               if last != axes[2])
"""Every wrist the package takes: 12 three-axis sequences, 24 with a fourth joint."""

HAND_RATE = math.radians(30.0)
"""The commanded hand rate (rad/s)."""

DURATION = 3.0
"""Simulated seconds of each run."""

OFFSETS = (0.0, 1e-9)
"""How far the second joint starts from its singular value (rad)."""

DIRECTIONS = ('lost', 'kept', 'random')
"""The kinds of command."""

RANDOM_COMMANDS = 3
"""Random directions per start."""

CHATTER = 3
"""A joint's rate changing sign on this many steps in a row reverses step after step."""

SEED = 33
"""The random directions' seed."""


@dataclass
class Run:
    """
    One run's verdicts and figures.

    :param axes: the wrist's axes
    :param policy: the policy's name
    :param start: ``3-axis`` or ``4-axis`` singularity
    :param offset: how far off it the run started (rad)
    :param direction: ``lost``, ``kept`` or ``random``
    :param settled: the time from which the hand-rate error stays under 10 % (s), or None
    :param reversals: the longest run of steps on which one joint's rate changed sign
    :param spin: the longest time (s) a joint turned while the hand did not
    :param moving: the hand's speed along the command at the end, over the command's
    :param peak: the largest joint rate commanded (rad/s)
    :param warned: numpy or Python warned during the run
    """

    axes: str
    policy: str
    start: str
    offset: float
    direction: str
    settled: Optional[float]
    reversals: int
    spin: float
    moving: float
    peak: float
    warned: bool


def singular_joints(wrist: Wrist, four_axis: bool) -> Optional[Tuple[float, ...]]:
    """
    Return the wrist's singular configuration: the 3-axis one, or the 4-axis wrist's own.

    :param wrist: the wrist
    :param four_axis: the 4-axis wrist's own singularity (its 3 x 4 Jacobian loses rank)
    :returns: four joint angles (rad), or None when the wrist has no such configuration
    """
    q2 = 0.0 if wrist.proper_euler else math.pi / 2.0
    if not four_axis:
        return (0.0, q2, 0.0, 0.0)
    if not wrist.redundant:
        return None

    def smallest(q3):
        return float(np.linalg.svd(wrist.jacobian((0.0, q2, q3, 0.0)), compute_uv=False)[-1])

    grid = np.linspace(-math.pi, math.pi, 73)
    best = min(grid, key=smallest)
    for width in (0.1, 0.01, 0.001, 1e-4, 1e-5):
        best = min(np.linspace(best - width, best + width, 21), key=smallest)
    if smallest(best) > 1e-6:
        return None
    # snap to the nearest multiple of pi/2, where these configurations lie exactly
    snapped = round(best / (math.pi / 2.0)) * (math.pi / 2.0)
    return (0.0, q2, snapped if smallest(snapped) < 1e-12 else best, 0.0)


def commands(axes: str, start: str, joints, seed: int = SEED) -> List[Tuple[str, np.ndarray]]:
    """
    Return the commands of one start: the lost direction, a kept one, random ones.

    :param axes: the wrist's axes
    :param start: ``3-axis`` or ``4-axis``
    :param joints: the singular configuration
    :param seed: the random directions' seed, with the wrist and the start
    :returns: ``(kind, hand rates)`` pairs at :data:`HAND_RATE`
    """
    wrist = Wrist(axes)
    u, _, _ = np.linalg.svd(wrist.jacobian(joints))
    lost, kept = u[:, -1], u[:, 0]
    found = [('lost', HAND_RATE * lost), ('kept', HAND_RATE * kept)]
    rng = np.random.default_rng([seed, GEOMETRIES.index(axes), 0 if start == '3-axis' else 1])
    for _ in range(RANDOM_COMMANDS):
        direction = rng.normal(size=3)
        found.append(('random', HAND_RATE * direction / np.linalg.norm(direction)))
    return found


def cases(geometries=GEOMETRIES, policies=None) -> List[Tuple[str, str, str, float]]:
    """
    Return every wrist, policy, start and offset of the audit.

    :param geometries: the wrists' axes
    :param policies: policy names, or None for every one a wrist supports
    :returns: ``(axes, policy, start, offset)`` tuples
    """
    found = []
    for axes in geometries:
        wrist = Wrist(axes)
        names = [name for name in (policies or WRIST_POLICIES)
                 if WRIST_POLICIES[name].unsupported(wrist) is None]
        for start, four_axis in (('3-axis', False), ('4-axis', True)):
            if singular_joints(wrist, four_axis) is None:
                continue
            found.extend((axes, name, start, offset) for name in names for offset in OFFSETS)
    return found


def runs(axes: str, policy_name: str, start: str, offset: float,
         seed: int = SEED) -> List['Run']:
    """
    Run one policy from one start, under each of the start's commands.

    :param axes: the wrist's axes
    :param policy_name: the policy
    :param start: ``3-axis`` or ``4-axis``
    :param offset: added to the second joint (rad)
    :param seed: the random directions' seed (:func:`commands`)
    :returns: one :class:`Run` per command
    """
    joints = singular_joints(Wrist(axes), start == '4-axis')
    return [run(axes, policy_name, start, offset, kind, hand_rates, joints)
            for kind, hand_rates in commands(axes, start, joints, seed)]


def run(axes: str, policy_name: str, start: str, offset: float, direction: str,
        hand_rates: np.ndarray, joints) -> Run:
    """
    Run one policy from one start under one constant command, and judge it.

    :param axes: the wrist's axes
    :param policy_name: the policy
    :param start: ``3-axis`` or ``4-axis``
    :param offset: added to the second joint (rad)
    :param direction: the command's kind
    :param hand_rates: the command (rad/s, hand frame)
    :param joints: the singular configuration
    :returns: a :class:`Run`
    """
    wrist = Wrist(axes)
    policy = make_policy(policy_name, PolicySettings(chain=wrist))
    start_joints = list(joints)
    start_joints[1] += offset
    model = WristModel(start_joints, wrist=wrist)
    period = paper.PERIOD
    errors, rates, produced, feasible = [], [], [], []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        for _ in range(int(round(DURATION / period))):
            step = policy.step(model.joints, hand_rates, period)
            matrix = wrist.task_jacobian(model.joints)
            made = matrix @ np.asarray(step.joint_rates)
            errors.append(float(np.linalg.norm(step.scale * hand_rates - made)) / HAND_RATE)
            rates.append(step.joint_rates)
            produced.append(float(np.linalg.norm(made)))
            # what the wrist can make with the joints the policy turns
            u, s, _ = np.linalg.svd(matrix[:, list(policy.solver.driven)])
            # a direction along which 1 % of the command stays within the rate limit
            unreachable = u[:, :len(s)][:, s * paper.MAX_JOINT_RATE < 0.01 * HAND_RATE]
            feasible.append(float(np.linalg.norm(unreachable.T @ hand_rates)) < 0.01 * HAND_RATE)
            model.step(step.joint_rates, period)
    rates = np.array(rates)
    settled = next((k * period for k in range(len(errors))
                    if all(error < 0.1 for error in errors[k:])), None)
    along = float(np.asarray(hand_rates) @ (wrist.task_jacobian(model.joints)
                                            @ rates[-1])) / HAND_RATE ** 2
    return Run(axes, policy_name, start, offset, direction, settled, reversals(rates),
               spin(rates, produced, feasible, period), along,
               float(np.max(np.abs(rates))), bool(caught))


def reversals(rates: np.ndarray, floor: float = math.radians(1.0)) -> int:
    """
    Return the longest run of steps on which a joint's rate changed sign, above a floor.

    :param rates: joint rates, one row a step
    :param floor: rates under this do not count (rad/s)
    :returns: 0 for none; 1 for a single change; :data:`CHATTER` or more is a joint
        reversing step after step
    """
    longest = 0
    for column in rates.T:
        count = 0
        for before, after in zip(column[:-1], column[1:]):
            if abs(before) > floor and abs(after) > floor and before * after < 0.0:
                count += 1
                longest = max(longest, count)
            else:
                count = 0
    return longest


def spin(rates, produced, feasible, period, floor=math.radians(1.0)) -> float:
    """
    Return the longest time a joint turned while the hand stood still though it could move.

    :param rates: joint rates, one row a step
    :param produced: the hand's speed each step
    :param feasible: whether the wrist could make the command each step
    :param period: the step (s)
    :param floor: a joint turning slower than this does not count (rad/s)
    :returns: seconds
    """
    longest = count = 0
    for row, made, could in zip(rates, produced, feasible):
        if np.max(np.abs(row)) > floor and could and made < 0.01 * HAND_RATE:
            count += 1
            longest = max(longest, count)
        else:
            count = 0
    return longest * period


def judge(result: Run) -> List[str]:
    """
    Return what a run did wrong, in words; an empty list for a run that left as it should.

    :param result: a :class:`Run`
    :returns: list of faults
    """
    faults = []
    limit = 0.5 if result.direction == 'kept' else 2.0
    if result.settled is None or result.settled > limit:
        faults.append(f'hand-rate error not under 10 % by {limit} s (from '
                      f'{result.settled} s)')
    if result.reversals >= CHATTER:
        faults.append(f'a joint reversed {result.reversals} steps in a row')
    if result.spin > 0.2:
        faults.append(f'joints turned {result.spin:.2f} s with the hand still')
    if result.moving < 0.1:
        faults.append(f'hand at {result.moving:.2f} of the command at the end')
    if result.warned:
        faults.append('a warning')
    return faults


def audit(geometries=GEOMETRIES, policies=None, seed: int = SEED) -> List[Run]:
    """
    Run every start, policy and command.

    :param geometries: the wrists' axes
    :param policies: policy names, or None for every one a wrist supports
    :param seed: the random directions' seed (:func:`commands`)
    :returns: the runs
    """
    return [result for case in cases(geometries, policies) for result in runs(*case, seed)]


def main(args=None):
    """
    Run the audit and print every run that did something wrong, and a summary.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status: 1 when a run went wrong
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--axes', nargs='+', default=list(GEOMETRIES))
    parser.add_argument('--policies', nargs='+', choices=list(WRIST_POLICIES))
    parser.add_argument('--seed', type=arguments.seed, default=SEED,
                        help=f'seed of the random directions (default {SEED})')
    options = parser.parse_args(args)
    for axes in options.axes:
        problem = wrist_problem(axes)
        if problem:
            parser.error(f'--axes {axes}: {problem}')
    results = audit(options.axes, options.policies, options.seed)
    bad = [(result, judge(result)) for result in results if judge(result)]
    for result, faults in bad:
        print(f'{result.axes} {result.policy} {result.start} {result.offset:g} '
              f"{result.direction}: {'; '.join(faults)}")
    corrected = sum(1 for result in results if result.reversals == CHATTER - 1)
    slowest = max((result.settled for result in results if result.settled is not None),
                  default=0.0)
    print(f'{len(results) - len(bad)} of {len(results)} runs left their singular start; '
          f'{corrected} with one step that corrected the last (+ - +); the hand-rate error '
          f'settled under 10 % by {slowest:.2f} s at the latest')
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
