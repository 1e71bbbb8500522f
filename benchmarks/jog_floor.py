"""
How little a jog out of a singular pose can lag, whatever the rule: an offline optimisation.

``python -m benchmarks.jog_floor --robot ur5e --case 'wrist lost' --minimize tool --bound 5``

A rule that steps a jog sees one command at a time. This sees the whole jog at
once: it looks for the joint rates of every step of the jog's second, within
the URDF's rate limits, that keep the worst tool error (``--minimize tool``,
the tip held within ``--bound`` mm) or the worst tip error (``--minimize tip``,
the tool within ``--bound`` degrees) as small as it can, both measured from the
jog's own pose as ``compare`` measures them. It starts from a policy's run
(``--start``) and improves it by sequential linear programming: the errors
linearised along the run, a linear programme (HiGHS, through scipy) within a
trust region, a line search on the true errors. It finds a local optimum: a
rate schedule the arm can follow, so what it prints is a bound no rule needs to
beat, and a rule that does better than it has found another optimum.
"""

import argparse
import math
import sys
from typing import NamedTuple, Tuple

import numpy as np

from wrist_singularity.core.arm import Arm, rotation_error
from wrist_singularity.core.policies import make_policy
from wrist_singularity.core.policies.settings import arm_settings
from wrist_singularity.core.robots import robot_description, ROBOTS
from wrist_singularity.tools.arm_compare import RATE, REFERENCES, scenarios

DIRECTIONS = np.array(list(np.eye(3)) + list(-np.eye(3))
                      + [np.array([x, y, z]) / math.sqrt(3.0)
                         for x in (1, -1) for y in (1, -1) for z in (1, -1)])
"""Directions whose planes bound a 3-vector's length, with the vector's own direction."""

PENALTY = 100.0
"""The line search's measure grows by this share of the minimised error per share of its bound
by which the other error exceeds it: 1 % over doubles it."""


class Jog(NamedTuple):
    """One jog of ``compare``'s scenarios, step by step."""

    arm: Arm
    start: np.ndarray
    tips: np.ndarray
    """The jog's own tip position at the end of each step (m), one row per step."""
    tools: Tuple[np.ndarray, ...]
    """The jog's own tool rotation at the end of each step."""
    dt: float


def jog(robot: str, case: str) -> Tuple[Jog, np.ndarray]:
    """
    Return one of a shipped robot's jogs, and its twist.

    :param robot: a shipped robot's name
    :param case: a jog of ``compare``'s scenarios (``wrist lost``, ``start lost``, ...)
    :returns: ``(Jog, twist)``
    :raises KeyError: for a case the robot has not
    """
    shipped = ROBOTS[robot]
    arm = Arm(robot_description(robot), shipped.base_link, shipped.tip_link)
    found = {scenario.case: scenario for scenario in scenarios(arm, REFERENCES[robot])}
    scenario = found[case]
    motion = scenario.motion
    dt = 1.0 / RATE
    steps = int(round(motion.duration * RATE))
    start = np.asarray(scenario.start, dtype=float)
    position, rotation = arm.pose(start)
    poses = [motion.moved(position, rotation, dt * step) for step in range(1, steps + 1)]
    tips = np.array([tip for tip, _ in poses])
    tools = tuple(tool for _, tool in poses)
    return Jog(arm, start, tips, tools, dt), np.asarray(motion.twist, dtype=float)


def policy_rates(problem: Jog, twist: np.ndarray, policy: str, tolerance: float) -> np.ndarray:
    """
    Return a policy's joint rates along the jog, in lock step as ``compare`` runs it.

    :param problem: the jog
    :param twist: its twist
    :param policy: an arm policy's name
    :param tolerance: its orientation tolerance (rad)
    :returns: one row of rates per step (rad/s)
    """
    rule = make_policy(policy, arm_settings(problem.arm, orientation_tolerance=tolerance))
    joints, rates = problem.start.copy(), []
    for _ in range(len(problem.tips)):
        step = np.array(rule.step(joints, twist, problem.dt).joint_rates)
        rates.append(step)
        joints = joints + problem.dt * step
    return np.array(rates)


def errors(problem: Jog, rates: np.ndarray):
    """
    Return the poses a rate schedule reaches and their errors from the jog's own.

    :param problem: the jog
    :param rates: one row of rates per step (rad/s)
    :returns: ``(joints, tip errors (m), tool errors (rad, rotation vectors))``, a row per step
    """
    joints = problem.start + problem.dt * np.cumsum(rates, axis=0)
    tip, tool = [], []
    for pose, target_tip, target_tool in zip(joints, problem.tips, problem.tools):
        position, rotation = problem.arm.pose(pose)
        tip.append(position - target_tip)
        tool.append(rotation_error(target_tool, rotation))
    return joints, np.array(tip), np.array(tool)


def worst(problem: Jog, rates: np.ndarray) -> Tuple[float, float]:
    """
    Return a rate schedule's worst tip (m) and tool (rad) errors.

    :param problem: the jog
    :param rates: one row of rates per step (rad/s)
    :returns: ``(tip, tool)``
    """
    _, tip, tool = errors(problem, rates)
    return (float(np.linalg.norm(tip, axis=1).max()),
            float(np.linalg.norm(tool, axis=1).max()))


def _planes(vector):
    length = float(np.linalg.norm(vector))
    if length < 1e-12:
        return DIRECTIONS
    return np.vstack([DIRECTIONS, vector / length])


def linear_step(problem: Jog, rates: np.ndarray, minimize: str, bound: float,
                radius: float) -> np.ndarray:
    """
    Return the change of rates that the linearised problem finds best within a trust region.

    :param problem: the jog
    :param rates: the present schedule (rad/s)
    :param minimize: ``tool`` or ``tip``: the worst error minimised; the other one is bounded
    :param bound: the other one's bound (m for the tip, rad for the tool)
    :param radius: the largest change of any rate (rad/s)
    :returns: the change, shaped as ``rates``; zero where the programme has no answer
    """
    from scipy.optimize import linprog
    steps, count = rates.shape
    size = steps * count
    joints, tip, tool = errors(problem, rates)
    rows, limits = [], []
    for k in range(steps):
        jacobian = problem.arm.jacobian(joints[k])
        # the pose after step k moves by dt times the sum of the changes of steps 0..k
        sensitivity = np.zeros((6, size))
        sensitivity[:, :count * (k + 1)] = np.tile(problem.dt * jacobian, (1, k + 1))
        # the tip error grows by J_v dq; the tool's rotation vector shrinks by J_w dq
        moved = {'tip': (tip[k], sensitivity[:3]), 'tool': (tool[k], -sensitivity[3:])}
        value, slope = moved[minimize]
        for plane in _planes(value):
            rows.append(np.append(plane @ slope, -1.0))
            limits.append(-float(plane @ value))
        value, slope = moved['tool' if minimize == 'tip' else 'tip']
        for plane in _planes(value):
            rows.append(np.append(plane @ slope, 0.0))
            limits.append(bound - float(plane @ value))
    caps = np.tile(problem.arm.velocity_limits, steps)
    flat = rates.reshape(-1)
    low = np.maximum(-caps - flat, -radius)
    high = np.minimum(caps - flat, radius)
    bounds = list(zip(low, high)) + [(0.0, None)]
    cost = np.zeros(size + 1)
    cost[size] = 1.0
    answer = linprog(cost, A_ub=np.array(rows), b_ub=np.array(limits), bounds=bounds,
                     method='highs')
    if answer.x is None:
        return np.zeros_like(rates)
    return answer.x[:size].reshape(rates.shape)


def measure(problem: Jog, rates: np.ndarray, minimize: str, bound: float) -> float:
    """
    Return the line search's measure: the minimised error, grown by the other's excess.

    :param problem: the jog
    :param rates: a schedule (rad/s)
    :param minimize: ``tool`` or ``tip``
    :param bound: the other error's bound (m or rad)
    :returns: a number to make small
    """
    value, other = _split(worst(problem, rates), minimize)
    return value * (1.0 + PENALTY * max(0.0, other / bound - 1.0))


def _split(worst_errors, minimize):
    tip, tool = worst_errors
    return (tool, tip) if minimize == 'tool' else (tip, tool)


def improve(problem: Jog, rates: np.ndarray, minimize: str, bound: float, iterations: int,
            report=None) -> np.ndarray:
    """
    Improve a rate schedule by sequential linear programming.

    The planes that bound the other error in each programme lie outside its
    ball, so an answer can exceed the bound a little: the programmes' bound is
    drawn in by the share it was exceeded, and the best schedule within the
    bound is the one returned.

    :param problem: the jog
    :param rates: the schedule to start from (rad/s)
    :param minimize: ``tool`` or ``tip``
    :param bound: the other error's bound (m or rad)
    :param iterations: linear programmes to solve
    :param report: called with ``(iteration, best rates)`` after each, or None
    :returns: the best schedule found within the bound (the start, if none is)
    """
    caps = np.asarray(problem.arm.velocity_limits)
    radius, planned = 0.5, bound
    present = measure(problem, rates, minimize, bound)
    best, least = rates, math.inf
    for iteration in range(iterations):
        change = linear_step(problem, rates, minimize, planned, radius)
        for share in (1.0, 0.5, 0.25, 0.1, 0.04):
            candidate = np.clip(rates + share * change, -caps, caps)
            value = measure(problem, candidate, minimize, bound)
            if value < present:
                rates, present = candidate, value
                radius = min(1.0, 1.5 * radius) if share == 1.0 else radius
                break
        else:
            radius *= 0.4
        value, other = _split(worst(problem, rates), minimize)
        if other <= bound and value < least:
            best, least = rates, value
        elif other > bound:
            planned *= bound / other
        if report is not None:
            report(iteration, best)
    return best


def main(args=None) -> int:
    """
    Print the least worst error found for a jog, against a policy's own.

    :param args: arguments (see ``--help``), or None
    :returns: 0
    """
    parser = argparse.ArgumentParser(prog='jog_floor', description=__doc__.split('\n\n')[1])
    parser.add_argument('--robot', choices=list(ROBOTS), default='ur5e')
    parser.add_argument('--case', default='wrist lost', help="a jog of compare's scenarios")
    parser.add_argument('--minimize', choices=('tool', 'tip'), default='tool')
    parser.add_argument('--bound', type=float, default=5.0,
                        help='the other error held within: mm for the tip, deg for the tool')
    parser.add_argument('--start', default='tolerance', help='the policy whose run starts it')
    parser.add_argument('--orientation-tolerance', type=float, default=math.radians(3.0),
                        help="the starting policy's, rad (default 3 deg)")
    parser.add_argument('--iterations', type=int, default=40,
                        help='linear programmes to solve (default 40, one to three minutes)')
    options = parser.parse_args(args)
    problem, twist = jog(options.robot, options.case)
    bound = (1e-3 * options.bound if options.minimize == 'tool'
             else math.radians(options.bound))
    rates = policy_rates(problem, twist, options.start, options.orientation_tolerance)

    def show(label, schedule):
        tip, tool = worst(problem, schedule)
        print(f'{label}: tip within {1e3 * tip:.3f} mm, tool within {math.degrees(tool):.3f} '
              'deg', flush=True)

    show(f'{options.start}', rates)
    rates = improve(problem, rates, options.minimize, bound, options.iterations,
                    lambda iteration, schedule: show(f'iteration {iteration + 1}', schedule)
                    if (iteration + 1) % 10 == 0 else None)
    show('least found', rates)
    return 0


if __name__ == '__main__':
    sys.exit(main())
