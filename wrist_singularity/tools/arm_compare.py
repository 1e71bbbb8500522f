"""
The arm's scenarios under every arm policy: through, near and out of its singularities.

``compare --urdf FILE`` (or ``--robot NAME`` for a shipped one) runs, for the
chain from ``--base-link`` to ``--tip-link``, in the core's loop at 200 Hz in
lock step (:func:`~wrist_singularity.core.arm_motion.run`; no ROS):

* ``line``: a straight line of the tip, orientation fixed, 0.2 m at 0.1 m/s,
  through a wrist singularity (``line exact``) and with the tool tilted so
  that the wrist misses it by about a degree (``line near``);
* ``rotation``: a turn of the tool about its point, 0.4 rad at 0.2 rad/s,
  through the same singularity and its near miss;
* ``wrist lost``: a jog from the wrist singularity in the direction it has
  lost (0.1 m/s and 0.2 rad/s in its parts);
* ``start``: a jog from the all-zero pose, in the direction it has lost
  (``start lost``) and in a direction it can make (``start feasible``);
* ``elbow``: a jog from the elbow exactly straight, reaching further
  (``elbow reach``) and retracting (``elbow retract``).

A jog's tip and tool errors are from the jog's own pose: its start moved on by
the commanded twist.

The wrist singularity is found by turning the second-last joint of a
reference pose (``--reference``, or one :func:`default_reference` chooses,
printed) to where the Jacobian's smallest singular value is least, and where
that is not singular (a 7-joint arm), by the wrist's first two joints together
and Newton steps (:func:`wrist_singular`); the
straight elbow by turning the elbow joint (the third of a 6-joint arm, the
fourth of a 7-joint one) to where the tip is farthest from the shoulder,
and where that is not singular (an elbow with offsets, as a Franka's), by
Newton steps on the smallest singular value over every joint from there
(:func:`descended`).  With the package's source tree at hand,
MoveIt Servo's singularity rule (``benchmarks/servo_rule.py``) runs the same
scenarios as ``servo``.  Writes ``arm_comparison.csv``, ``arm_comparison.md`` and
``arm_comparison.png`` into ``--output``.
"""

import csv
import math
from pathlib import Path
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.arm_motion import (ConstantTwist, least_time, Line, rotation_about,
                                               run, ToolRotation, walk_to)
from wrist_singularity.core.policies import make_policy, POLICIES
from wrist_singularity.core.policies.settings import arm_settings, MAX_ORIENTATION_TOLERANCE
from wrist_singularity.core.policies.tolerance import LendsTolerance
from wrist_singularity.core.position_limits import PositionLimits
from wrist_singularity.tools import arguments

RATE = 200.0
LINE_SPEED = 0.1
LINE_HALF_LENGTH = 0.1
TURN_RATE = 0.2
TURN_HALF_ANGLE = 0.2
JOG_DURATION = 1.0
ORIENTATION_TOLERANCE = math.radians(3.0)
"""The ``tolerance`` policy's tolerance in the scenarios (rad), the arm issue's goal's."""
NEAR_MISS_TILT = math.radians(1.0)
"""How far the tool is tilted for a near miss (rad)."""

SINGULAR = 1e-6
"""A smallest singular value at or below this: the start is exactly singular."""

ROUNDING = 1e-15
"""A singular value below this is rounding, and a table prints it as 0: float64 resolves the
Jacobian of an arm, whose largest singular value is about 1-2, to about 4e-16, and the digits
below it varied with the process's history (0 or 1.6e-18 from one run on an exactly singular
pose, as other work had come before it)."""

STOP_CLEARANCE = 0.01
"""A singular pose searched for over several joints stays this far inside their stops (rad)."""

FOLLOWED = 0.9
HELD = 0.1
"""A jog is followed once the tip makes this share of the command for this long (s)."""

ARM_POLICIES = tuple(name for name, policy in POLICIES.items() if policy.runs_on_arm)

REFERENCES: Dict[str, Sequence[float]] = {
    'ur5e': (0.3, -1.3, 1.6, -1.9, 0.5, 0.4),
    'ur5e_torch': (0.3, -1.3, 1.6, -1.9, 0.5, 0.4),
    'kr6': (0.2, -1.2, 1.1, 0.3, 0.5, 0.2),
    'iiwa14': (0.3, 0.6, 0.2, -1.0, 0.3, 0.9, 0.2),
}
"""A pose away from every singularity for each shipped robot, to find the others from."""


class Row(NamedTuple):
    """
    One scenario under one rule.

    :param case: the scenario's name
    :param policy: the rule's name
    :param duration: the commanded duration (s)
    :param time_lost: arrival minus the commanded duration (s), None if it did not arrive
    :param least_lost: the time the velocity limits force on the motion kept exactly (s), or
        None
    :param position_error: the worst distance of the tip from the motion (mm)
    :param orientation_error: the worst angle of the tool from it (deg)
    :param final_orientation_error: the tool's angle from it at the end (deg)
    :param peak_rate: the largest joint rate over its limit
    :param smallest: the smallest singular value met
    :param outcome: what happened, in words
    """

    case: str
    policy: str
    duration: float
    time_lost: Optional[float]
    least_lost: Optional[float]
    position_error: float
    orientation_error: float
    final_orientation_error: float
    peak_rate: float
    smallest: float
    outcome: str


def smallest_singular_value(arm: Arm, joints) -> float:
    """
    Return the task Jacobian's smallest singular value.

    :param arm: the arm
    :param joints: its joints
    :returns: sigma_min
    """
    return float(arm.singular_values(joints)[-1]) if len(arm.joint_names) >= 6 else 0.0


def turned_to_least(arm: Arm, reference: np.ndarray, joint: int, lower: float = -math.pi,
                    upper: float = math.pi) -> np.ndarray:
    """
    Return the reference with one joint turned to where the smallest singular value is least.

    :param arm: the arm
    :param reference: a pose
    :param joint: the joint to turn, by index
    :param lower: the least angle to try (rad), within the joint's limits
    :param upper: the largest
    :returns: the pose found (a grid, then golden-section refinement)
    """
    lower = max(arm.actuated[joint].lower, lower)
    upper = min(arm.actuated[joint].upper, upper)

    def value(angle):
        pose = reference.copy()
        pose[joint] = angle
        return smallest_singular_value(arm, pose)

    grid = np.linspace(lower, upper, 181)
    best = int(np.argmin([value(angle) for angle in grid]))
    low, high = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(80):
        a, b = high - ratio * (high - low), low + ratio * (high - low)
        if value(a) < value(b):
            high = b
        else:
            low = a
    pose = reference.copy()
    pose[joint] = 0.5 * (low + high)
    return pose


def stretched(arm: Arm, reference: np.ndarray, joint: int) -> np.ndarray:
    """
    Return the reference with the elbow exactly straight.

    The elbow is turned to where the joint after it is farthest from the
    shoulder, then, within 10 deg of there, to where the smallest singular
    value is least.

    :param arm: the arm
    :param reference: a pose
    :param joint: the elbow joint, by index
    :returns: the pose
    """
    shoulder = arm.pose_of_joint(reference, joint - 1)
    lower = max(arm.actuated[joint].lower, -math.pi)
    upper = min(arm.actuated[joint].upper, math.pi)
    grid = np.linspace(lower, upper, 361)
    found = []
    # the wrist centre is the origin of the joint after the elbow, or of the one after that
    # (a KR 6's forearm roll sits between)
    for far in range(joint + 1, min(joint + 3, len(arm.joint_names))):
        def reach(angle):
            pose = reference.copy()
            pose[joint] = angle
            return float(np.linalg.norm(arm.pose_of_joint(pose, far) - shoulder))

        best = grid[int(np.argmax([reach(angle) for angle in grid]))]
        found.append(turned_to_least(arm, reference, joint,
                                     max(lower, best - math.radians(10.0)),
                                     min(upper, best + math.radians(10.0))))
    nearest = min(found, key=lambda pose: smallest_singular_value(arm, pose))
    if smallest_singular_value(arm, nearest) <= SINGULAR:
        return nearest
    # an elbow with offsets, whose wrist is not one point (a Franka's): straight at no angle of
    # the elbow alone, it is a few thousandths of a rad of the others away
    return descended(arm, nearest)


def descended(arm: Arm, start: np.ndarray, steps: int = 100) -> np.ndarray:
    """
    Return a pose near a start on the singular set, by Newton steps on the smallest singular value.

    ``s`` changes at ``u^T dJ v`` per unit of a joint's motion (``u``, ``v``
    its singular vectors, ``dJ`` the task Jacobian's derivative along the
    joint): each step moves the joints along that gradient to where ``s``
    would be zero, at most 0.05 rad, within the stops.

    :param arm: the arm
    :param start: a pose near the singular set
    :param steps: at most this many steps
    :returns: the last pose reached: on the set within :data:`SINGULAR` where the steps got
        there; the start where the smallest singular value does not change with the joints
    """
    limits = PositionLimits(arm.position_limits, arm.joint_names)
    low = np.where(limits.continuous, -np.inf, limits.lower + STOP_CLEARANCE)
    high = np.where(limits.continuous, np.inf, limits.upper - STOP_CLEARANCE)
    pose = np.array(start, dtype=float)
    for _ in range(steps):
        u, values, vt = np.linalg.svd(arm.task_jacobian(pose))
        smallest = len(values) - 1
        if values[smallest] <= 1e-3 * SINGULAR:
            break
        gradient = arm.singular_value_slope(pose, u[:, smallest], vt[smallest])
        slope = float(gradient @ gradient)
        if slope <= 0.0:
            break  # no joint moves it (a chain of prismatic joints): no way to the set from here
        step = -values[smallest] * gradient / slope
        pose = np.clip(pose + step * min(1.0, 0.05 / float(np.linalg.norm(step))), low, high)
    return pose


class Scenario(NamedTuple):
    """
    A start and a motion.

    :param case: its name
    :param start: the first joints
    :param motion: a Line, ToolRotation or ConstantTwist
    """

    case: str
    start: np.ndarray
    motion: object


def _wrist_direction(arm, singular, joint, rows):
    bent = singular.copy()
    bent[joint] += math.radians(3.0)
    direction = np.linalg.pinv(arm.task_jacobian(bent))[joint, rows]
    return direction / np.linalg.norm(direction)


def square_to_free_axis(axis: np.ndarray, rotation: np.ndarray, free_axis: int) -> np.ndarray:
    """
    Return a turn's axis made square to the tool's free axis: a turn about that is no command.

    :param axis: unit axis in the base frame
    :param rotation: the tool's orientation
    :param free_axis: the free axis of the tool's frame (0, 1, 2: x, y, z)
    :returns: the unit axis of the turn's part square to the free axis
    """
    free = rotation[:, free_axis]
    square = axis - (axis @ free) * free
    return square / np.linalg.norm(square)


def wrist_miss(angles: np.ndarray, singular_angle: float) -> float:
    """
    Return how near a wrist joint came to its singular angle, or to that angle plus a half turn.

    :param angles: the joint's angles over a run (rad)
    :param singular_angle: where the wrist is singular (rad)
    :returns: the least distance (rad)
    """
    offsets = np.mod(np.asarray(angles) - singular_angle + 0.5 * math.pi, math.pi) - 0.5 * math.pi
    return float(np.min(np.abs(offsets), initial=math.pi))


def _least_wrist_angle(arm, scenario, joint, singular_angle):
    result = run(arm, make_policy('raw', arm_settings(arm)), scenario.start, scenario.motion,
                 RATE)
    return wrist_miss(result.joints[:, joint], singular_angle) if len(result.joints) else 0.0


def _near_miss(arm, singular, joint, build):
    """Tilt the tool 1 deg about the axis, of five, that keeps the wrist farthest away."""
    direction = _wrist_direction(arm, singular, joint, slice(0, 3))
    candidates = list(np.eye(3)) + [direction, np.cross(direction, [0.0, 0.0, 1.0])]
    best, best_angle = None, -1.0
    for axis in candidates:
        if np.linalg.norm(axis) < 1e-9:
            continue
        tilt = rotation_about(axis / np.linalg.norm(axis), NEAR_MISS_TILT)
        scenario = build(tilt)
        if scenario is None:
            continue
        angle = _least_wrist_angle(arm, scenario, joint, singular[joint])
        if angle > best_angle:
            best, best_angle = scenario, angle
    return best


def wrist_singular(arm: Arm, reference: np.ndarray):
    """
    Return the wrist joint and the reference with it turned to the wrist's singular pose.

    The second-last joint is turned, within a quarter turn either way, to where
    the task Jacobian's smallest singular value is least.  Where that finds no
    singular pose (a 7-joint arm: an iiwa's wrist is singular with A6 at 0 only
    when A5 is at 90 deg, a Franka's with joint 5 at 90 deg and joint 6 near
    192 deg), the wrist's first two joints are searched together, on a grid over
    their ranges, and Newton steps (:func:`descended`) take the best point onto
    the singular set; it is kept if the set is the wrist's there
    (:meth:`~wrist_singularity.core.arm.Arm.singularity_in_wrist`).

    :param arm: the arm
    :param reference: a pose
    :returns: ``(joint index, pose)``
    """
    joint = len(arm.joint_names) - 2
    turned = turned_to_least(arm, reference, joint, reference[joint] - 0.5 * math.pi,
                             reference[joint] + 0.5 * math.pi)
    if smallest_singular_value(arm, turned) <= SINGULAR:
        return joint, turned
    first = joint - 1
    grids = []
    for index in (first, joint):
        # the joint's range, or one turn of it
        lower = max(arm.actuated[index].lower, -math.pi)
        upper = min(arm.actuated[index].upper, lower + 2.0 * math.pi)
        grids.append(np.linspace(lower + STOP_CLEARANCE, upper - STOP_CLEARANCE, WRIST_GRID))
    best, least = None, math.inf
    for a in grids[0]:
        for b in grids[1]:
            pose = reference.copy()
            pose[first], pose[joint] = a, b
            value = smallest_singular_value(arm, pose)
            # the first of the least: a wrist is singular at several points of the grid (a
            # Franka's joint 5 near -90 and +90 deg), and which of them read least was
            # rounding's choice, and the SVD's
            if value < least - ROUNDING:
                best, least = pose, value
    found = descended(arm, best)
    if smallest_singular_value(arm, found) <= SINGULAR and arm.singularity_in_wrist(found):
        return joint, found
    return joint, turned


WRIST_GRID = 73
"""Angles of each of the wrist's first two joints :func:`wrist_singular` tries together."""


def scenarios(arm: Arm, reference: Sequence[float], notes: Optional[List[str]] = None,
              free_axis: Optional[int] = None) -> List[Scenario]:
    """
    Return the four scenarios' runs for an arm, each exact and its counterpart.

    :param arm: the arm
    :param reference: a pose away from its singularities
    :param notes: a list to append the reason each left-out scenario was left out to
    :param free_axis: for a tool free about one of its axes (0, 1, 2: x, y, z), the wrist
        cases alone, the rotation's axis made square to the tool's free one
    :returns: the scenarios that could be built: one the arm cannot reach is left out, and
        so are the starts where the all-zero pose is outside the limits or not singular, and
        the elbow's where it cannot be straight within its limits
    """
    count = len(arm.joint_names)
    reference = np.array(reference, dtype=float)
    wrist_joint, singular = wrist_singular(arm, reference)
    position, rotation = arm.pose(singular)
    found: List[Scenario] = []
    limits = PositionLimits(arm.position_limits, arm.joint_names)

    line_direction = _wrist_direction(arm, singular, wrist_joint, slice(0, 3))

    def line(tilt):
        turned = tilt @ rotation
        start = walk_to(arm, singular, position - LINE_HALF_LENGTH * line_direction, turned)
        if start is None or limits.outside(start) is not None:
            return None
        return Scenario('line', start, Line(position - LINE_HALF_LENGTH * line_direction,
                                            position + LINE_HALF_LENGTH * line_direction,
                                            turned, LINE_SPEED))

    turn_axis = _wrist_direction(arm, singular, wrist_joint, slice(3, 6))
    if free_axis is not None:
        turn_axis = square_to_free_axis(turn_axis, rotation, free_axis)

    def rotation_case(tilt):
        first = rotation_about(turn_axis, -TURN_HALF_ANGLE) @ tilt @ rotation
        start = walk_to(arm, singular, position, first)
        if start is None or limits.outside(start) is not None:
            return None
        return Scenario('rotation', start, ToolRotation(position, first, turn_axis,
                                                        2.0 * TURN_HALF_ANGLE, TURN_RATE,
                                                        free_axis))

    notes = [] if notes is None else notes
    if smallest_singular_value(arm, singular) > SINGULAR:
        notes.append(f'line, rotation: turning {arm.joint_names[wrist_joint]} alone finds no '
                     'singular pose (smallest singular value '
                     f'{smallest_singular_value(arm, singular):.2g}): they pass near it')
    for build, name in ((line, 'line'), (rotation_case, 'rotation')):
        exact = build(np.eye(3))
        if exact is not None:
            found.append(exact._replace(case=f'{name} exact'))
        else:
            notes.append(f'{name} exact: its start is out of reach or beyond a joint limit')
        near = _near_miss(arm, singular, wrist_joint, build)
        if near is not None:
            found.append(near._replace(case=f'{name} near'))
        else:
            notes.append(f'{name} near: its start is out of reach or beyond a joint limit')
    if free_axis is not None:
        notes.append('start, elbow: run on the whole twist (compare without --free-axes)')
        return found
    if smallest_singular_value(arm, singular) <= SINGULAR:
        lost = jogs(arm, singular)[0][1]
        found.append(Scenario('wrist lost', singular, ConstantTwist(lost, JOG_DURATION)))

    zero = np.zeros(count)
    if limits.outside(zero) is not None:
        notes.append('start: the all-zero pose is beyond the limits of '
                     f'{arm.joint_names[limits.outside(zero)]}')
    elif smallest_singular_value(arm, zero) > SINGULAR:
        notes.append('start: the all-zero pose is not singular')
    else:
        found += [Scenario(f'start {kind}', zero, ConstantTwist(twist, JOG_DURATION))
                  for kind, twist in jogs(arm, zero)]
    elbow_index = elbow_joint(arm)
    elbow = stretched(arm, reference, elbow_index)
    if smallest_singular_value(arm, elbow) > SINGULAR:
        notes.append(f'elbow: {arm.joint_names[elbow_index]} cannot straighten the arm within '
                     'its limits')
        return found
    outward = arm.pose(elbow)[0] - arm.pose_of_joint(elbow, elbow_index - 1)
    outward = LINE_SPEED * outward / np.linalg.norm(outward)
    found += [Scenario('elbow reach', elbow,
                       ConstantTwist(np.concatenate((outward, np.zeros(3))), JOG_DURATION)),
              Scenario('elbow retract', elbow,
                       ConstantTwist(np.concatenate((-outward, np.zeros(3))), JOG_DURATION))]
    return found


LEAST_JOINTS = 6
"""Joints the scenarios need: a shoulder, an elbow and a wrist (a shorter chain is refused)."""

REFERENCE_OFFSETS = (0.4, 0.8, 1.2, 1.6)
"""Distances (rad) from the middle of the limits of the poses :func:`default_reference` tries."""

REFERENCE_MARGIN = 0.2
"""Least distance (rad) of a tried reference from a joint's stops."""


def elbow_joint(arm: Arm) -> int:
    """
    Return the elbow's index: the third joint of a 6-joint arm, the fourth of a 7-joint one.

    :param arm: the arm
    :returns: a joint index
    """
    return 2 if len(arm.joint_names) <= 6 else 3


def reach_margin(arm: Arm, joints: np.ndarray, rank: int = 1) -> float:
    """
    Return how far the arm is from losing its reach: a singular value of the tip's linear rows.

    Over the joints before the wrist (all but the last three), the tip's
    linear velocity loses a direction at a straight elbow and where the wrist
    is over the shoulder.

    :param arm: the arm
    :param joints: its joints
    :param rank: 1 for the smallest singular value, 2 for the next
    :returns: m/s per rad/s
    """
    arm_columns = len(arm.joint_names) - 3
    values = np.linalg.svd(arm.task_jacobian(joints)[:3, :arm_columns], compute_uv=False)
    return float(values[-rank])


def reference_score(arm: Arm, reference: np.ndarray, limits: PositionLimits) -> float:
    """
    Return how well a reference keeps the scenarios' arm clear of its other singularities.

    The least of: the reach margin at the wrist-singular pose and at the two
    ends of the line through it (walked to, within the limits), and the next
    reach margin at the straight elbow (its smallest is 0 there: the one that
    stays is the shoulder's).  0 when a line end cannot be reached.

    :param arm: the arm
    :param reference: a pose
    :param limits: the arm's position limits
    :returns: m/s per rad/s
    """
    joint, singular = wrist_singular(arm, reference)
    position, rotation = arm.pose(singular)
    direction = _wrist_direction(arm, singular, joint, slice(0, 3))
    poses = [singular]
    for side in (1.0, -1.0):
        end = walk_to(arm, singular, position + side * LINE_HALF_LENGTH * direction, rotation)
        if end is None or limits.outside(end) is not None:
            return 0.0
        poses.append(end)
    elbow = stretched(arm, reference, elbow_joint(arm))
    return min(min(reach_margin(arm, pose) for pose in poses), reach_margin(arm, elbow, 2))


def default_reference(arm: Arm) -> np.ndarray:
    """
    Return a pose from which the scenarios keep clear of the arm's other singularities.

    Of the poses 0.4-1.6 rad from the middle of the limits (every joint the
    same way, or alternate ones the other way), 0.2 rad inside the stops, the
    one with the best :func:`reference_score`.  Before, the pose whose own
    smallest singular value was largest was taken: on a UR-class arm, one whose
    passages straightened the elbow.

    :param arm: the arm
    :returns: the pose
    """
    limits = PositionLimits(arm.position_limits, arm.joint_names)
    lower = np.maximum(limits.lower, -math.pi) + REFERENCE_MARGIN
    upper = np.minimum(limits.upper, math.pi) - REFERENCE_MARGIN
    middle = 0.5 * (lower + upper)
    alternate = np.array([(-1.0) ** index for index in range(len(middle))])
    candidates = [np.clip(middle + size * pattern, lower, upper)
                  for size in REFERENCE_OFFSETS
                  for pattern in (1.0, -1.0, alternate, -alternate)]
    return max(candidates, key=lambda pose: reference_score(arm, pose, limits))


def jogs(arm: Arm, joints: np.ndarray):
    """
    Return a jog in a lost direction of a pose and one it can make.

    :param arm: the arm
    :param joints: the pose
    :returns: ``[('lost', twist), ('feasible', twist)]``; linear parts 0.1 m/s, angular
        parts 0.2 rad/s
    """
    u, values, _ = np.linalg.svd(arm.task_jacobian(joints))
    lost = u[:, -1]
    units = np.array([LINE_SPEED] * 3 + [TURN_RATE] * 3)
    lost_twist = lost * units / np.linalg.norm(lost * units) * LINE_SPEED
    lost_space = u[:, [i for i in range(6) if i >= len(values) or values[i] <= SINGULAR]]
    shares = [float(np.linalg.norm(lost_space.T @ np.eye(6)[k])) for k in range(6)]
    chosen = np.eye(6)[int(np.argmin(shares))]
    # what is left of it once its lost part is taken out: a command the pose can make exactly
    feasible = chosen - lost_space @ (lost_space.T @ chosen)
    feasible = feasible * units / np.linalg.norm(feasible * units) * float(units @ chosen)
    return [('lost', lost_twist), ('feasible', feasible)]


def measure(arm: Arm, scenario: Scenario, rule, name: str, least_lost=None) -> Row:
    """
    Run one scenario under one rule and sum it up.

    :param arm: the arm
    :param scenario: the scenario
    :param rule: a policy or the Servo reference
    :param name: the rule's name
    :param least_lost: the time the limits force on this motion, if known
    :returns: a :class:`Row`
    """
    result = run(arm, rule, scenario.start, scenario.motion, RATE)
    motion = scenario.motion
    lost = None if result.arrival is None else result.arrival - motion.duration
    position_error, orientation_error = result.position_error, result.orientation_error
    status = getattr(rule, 'status', '') or ('beyond the reach' if result.beyond_reach else '')
    if isinstance(motion, ConstantTwist):
        outcome = jog_outcome(result, motion, status)
        lost = None
        position_error, orientation_error = jog_errors(arm, result, motion)
    elif result.arrival is None:
        outcome = 'halted: ' + (status or (
            f'{result.stopped_joint} at its limit' if result.stopped_joint
            else 'did not arrive'))
    else:
        outcome = 'arrived'
    return Row(scenario.case, name, motion.duration, lost, least_lost,
               1e3 * float(np.max(position_error, initial=0.0)),
               math.degrees(float(np.max(orientation_error, initial=0.0))),
               math.degrees(float(orientation_error[-1]) if len(result.rates) else 0.0),
               peak_ratio(arm, result), float(np.min(result.smallest, initial=math.inf)),
               outcome)


def peak_ratio(arm: Arm, result) -> float:
    """
    Return a run's largest joint rate over that joint's limit.

    :param arm: the arm
    :param result: the run
    :returns: the ratio (0 for a run of no steps)
    """
    if not len(result.rates):
        return 0.0
    return float(np.max(np.abs(result.rates) / np.array(arm.velocity_limits)))


def jog_errors(arm: Arm, result, motion: ConstantTwist):
    """
    Return how far a jog's tip and tool were from the jog's own pose at each step.

    The jog's pose is its start moved on by the commanded twist: the tip along
    the linear part, the tool turned by the angular part.

    :param arm: the arm
    :param result: the run
    :param motion: the jog
    :returns: ``(tip distance (m), tool angle (rad))``, one per step
    """
    if not len(result.joints):
        return np.zeros(0), np.zeros(0)
    position, rotation = arm.pose(result.joints[0])
    tips, tools = [], []
    for time, joints in zip(result.time, result.joints):
        here, turned = arm.pose(joints)
        tip, tool = motion.moved(position, rotation, time)
        tips.append(float(np.linalg.norm(here - tip)))
        tools.append(arm.orientation_deviation(tool, turned))
    return np.array(tips), np.array(tools)


def _made(result, motion):
    # the share of the command the tip and tool made at each step
    command = motion.twist
    return result.twist_out @ command / float(command @ command)


def jog_following(result, motion: ConstantTwist) -> Tuple[Optional[float], float]:
    """
    Return when a jog was first followed, and the share of its command made at its end.

    A jog is followed from the first step after which the share made stays at
    :data:`FOLLOWED` or more for :data:`HELD` s.

    :param result: the run
    :param motion: the jog
    :returns: ``(time (s), or None if never followed; share at the last step)``
    """
    made = _made(result, motion)
    if not len(made):
        return None, 0.0
    held = int(round(HELD * RATE))
    for k in range(len(made) - held + 1):
        if np.all(made[k:k + held] >= FOLLOWED):
            return k / RATE, float(made[-1])
    return None, float(made[-1])


def jog_outcome(result, motion: ConstantTwist, status: str) -> str:
    """
    Return how a jog went: followed (when, at what share), or stopped and how.

    :param result: the run
    :param motion: the jog
    :param status: the rule's status, or why the arm stopped (beyond the reach), if known: said
        of a stop
    :returns: words
    """
    made = _made(result, motion)
    tail = result.rates[len(result.rates) // 2:]
    still_at_end = float(np.max(np.abs(tail), initial=0.0)) < 1e-3
    followed, _ = jog_following(result, motion)
    if result.stopped_joint and not status:
        status = f'{result.stopped_joint} at its limit'
    if followed is not None:
        words = f'followed after {followed:.3f} s'
        if made[-1] < FOLLOWED:
            words += f', {100 * float(made[-1]):.0f} % at the end' + (
                f' ({status})' if status else '')
        return words
    if still_at_end:
        return 'stopped' + (f' ({status})' if status else '') + (
            f', {100 * float(np.max(made)):.0f} % at most')
    return f'moving, {100 * float(np.median(made)):.0f} % of the command'


def least_time_lost(arm: Arm, scenario: Scenario) -> Optional[float]:
    """
    Return the time the rate limits force on a motion kept exactly, beyond its duration.

    :param arm: the arm
    :param scenario: a path scenario
    :returns: s (:func:`~wrist_singularity.core.arm_motion.least_time` less the commanded
        duration), or None for a jog or a motion whose poses do not solve
    """
    if isinstance(scenario.motion, ConstantTwist):
        return None
    least = least_time(arm, scenario.start, scenario.motion, RATE)
    return None if least is None else least - scenario.motion.duration


def compare_arm(arm: Arm, reference: Sequence[float], policies: Sequence[str] = ARM_POLICIES,
                references: Sequence = (), notes: Optional[List[str]] = None,
                task_arm: Optional[Arm] = None,
                orientation_tolerance: float = ORIENTATION_TOLERANCE,
                max_joint_accel: float = 0.0) -> List[Row]:
    """
    Run every scenario under every policy, and under each reference rule.

    :param arm: the arm, its whole twist the task: the scenarios and the references' chain
    :param reference: a pose away from its singularities
    :param policies: arm policy names
    :param references: ``(name, factory(arm))`` pairs of reference rules (Servo's)
    :param notes: a list for the reasons scenarios were left out
    :param task_arm: the same arm with free axes, which the policies run on; None: ``arm``
    :param orientation_tolerance: the ``tolerance`` policy's (rad); ``pinv`` and ``nullspace``
        run without it and with it, in rows of their own
    :param max_joint_accel: the policies' acceleration limit (rad/s^2; 0: none, as the
        controller's ``max_joint_accel``); the references run without one
    :returns: the rows, scenario by scenario
    """
    rows = []
    notes = [] if notes is None else notes
    usable = []
    task_arm = arm if task_arm is None else task_arm
    for name in policies:
        reason = POLICIES[name].unsupported(task_arm)
        if reason:
            notes.append(f'{name}: {reason}')
        else:
            usable.append(name)
    free = task_arm.free_axes
    runs = []
    for name in usable:
        runs.append((name, name, orientation_tolerance if name == 'tolerance' else 0.0))
        if orientation_tolerance > 0.0 and issubclass(POLICIES[name], LendsTolerance):
            # pinv and nullspace with the tolerance too: a row of their own
            runs.append((f'{name} {math.degrees(orientation_tolerance):.3g}°', name,
                         orientation_tolerance))
    if len(free) > 1:
        notes.append(f'free axes {list(free)}: the rotations are not measured for two free axes')
    for scenario in scenarios(arm, reference, notes, task_arm.free_axis):
        if len(free) > 1 and isinstance(scenario.motion, ToolRotation):
            continue
        least = least_time_lost(arm, scenario)
        for label, name, tolerance in runs:
            settings = arm_settings(task_arm, orientation_tolerance=tolerance,
                                    max_joint_accel=max_joint_accel)
            rows.append(measure(task_arm, scenario, make_policy(name, settings), label, least))
        for name, factory in references:
            rows.append(measure(arm, scenario, factory(arm), name, least))
    return rows


def _cell(value, digits):
    if value is None:
        return '—'
    text = f'{value:.{digits}f}'
    # an arrival a rounding error before the commanded end is on time, not "-0.000" early
    return text[1:] if text.startswith('-') and float(text) == 0.0 else text


def table(rows: Sequence[Row]) -> str:
    """
    Return the rows as a Markdown table.

    :param rows: from :func:`compare_arm`
    :returns: Markdown
    """
    lines = ['| case | policy | commanded (s) | time lost (s) | least the limits force (s) | '
             'worst tip error (mm) | worst tool error (deg) | tool error at the end (deg) | '
             'peak joint rate / limit | smallest singular value | outcome |',
             '|---|---|---|---|---|---|---|---|---|---|---|']
    for row in rows:
        lines.append(f'| {row.case} | {row.policy} | {row.duration:.2f} | '
                     f'{_cell(row.time_lost, 3)} | {_cell(row.least_lost, 3)} | '
                     f'{row.position_error:.3f} | {row.orientation_error:.3f} | '
                     f'{row.final_orientation_error:.3f} | {row.peak_rate:.2f} | '
                     f'{singular_value_text(row.smallest)} | {row.outcome} |')
    return '\n'.join(lines) + '\n'


def singular_value_text(value: float) -> str:
    """
    Return a smallest singular value for a table: 0 below :data:`ROUNDING`.

    :param value: the value
    :returns: its text, two significant digits
    """
    return '0' if value < ROUNDING else f'{value:.2g}'


def write(rows: Sequence[Row], output: Path, title: str, notes: Sequence[str] = ()) -> None:
    """
    Write ``arm_comparison.csv`` and ``arm_comparison.md`` into a folder.

    :param rows: from :func:`compare_arm`
    :param output: the folder (made if missing)
    :param title: the CSV's first comment line
    :param notes: why scenarios were left out, as further comment lines
    """
    output.mkdir(parents=True, exist_ok=True)
    with open(output / 'arm_comparison.csv', 'w', newline='') as stream:
        stream.write(f'# {title}\n')
        for note in notes:
            stream.write(f'# left out: {note}\n')
        writer = csv.writer(stream)
        writer.writerow(Row._fields)
        for row in rows:
            writer.writerow(['' if value is None else value for value in row])
    (output / 'arm_comparison.md').write_text(table(rows))


def servo_reference():
    """
    Return MoveIt Servo's rule as a ``(name, factory)`` pair, or None outside the source tree.

    :returns: the pair, or None when ``benchmarks/servo_rule.py`` cannot be imported
    """
    try:
        from benchmarks.servo_rule import ServoRule
    except ImportError:
        return None
    return ('servo', lambda arm: ServoRule(arm, arm.velocity_limits))


def figure(rows: Sequence[Row], path: Path) -> None:
    """
    Draw each policy's time lost and peak joint rate on the path scenarios.

    :param rows: from :func:`compare_arm`
    :param path: the PNG to write
    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    cases = [case for case in dict.fromkeys(row.case for row in rows)
             if case.startswith(('line', 'rotation'))]
    policies = list(dict.fromkeys(row.policy for row in rows))
    figure_, (lost_axes, rate_axes) = pyplot.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / max(len(policies), 1)
    for index, policy in enumerate(policies):
        chosen = {row.case: row for row in rows if row.policy == policy}
        xs = [k + index * width for k in range(len(cases))]
        lost = [chosen[case].time_lost if chosen[case].time_lost is not None else 0.0
                for case in cases]
        bars = lost_axes.bar(xs, lost, width, label=policy)
        for x, case in zip(xs, cases):
            if chosen[case].time_lost is None:
                lost_axes.text(x, 0.02, 'halted', rotation=90, ha='center', va='bottom',
                               fontsize=7, color=bars.patches[0].get_facecolor())
        rate_axes.bar(xs, [chosen[case].peak_rate for case in cases], width, label=policy)
    for axes, label in ((lost_axes, 'time lost (s)'), (rate_axes, 'peak joint rate / limit')):
        axes.set_xticks([k + 0.4 - width / 2 for k in range(len(cases))], cases)
        axes.set_ylabel(label)
    rate_axes.axhline(1.0, color='black', linewidth=0.8)
    longest = max((row.time_lost or 0.0 for row in rows if row.case in cases), default=0.0)
    lost_axes.set_ylim(0.0, max(0.1, 1.1 * longest))
    lost_axes.legend()
    figure_.tight_layout()
    figure_.savefig(path, dpi=90)
    pyplot.close(figure_)


def reference_problem(arm: Arm, reference: Sequence[float]) -> Optional[str]:
    """
    Return why a reference pose cannot be the scenarios' start, or None.

    :param arm: the arm
    :param reference: one angle per chain joint (rad or m)
    :returns: the reason, or None
    """
    if len(reference) != len(arm.joint_names):
        return (f'needs {len(arm.joint_names)} angles ({", ".join(arm.joint_names)}), '
                f'got {len(reference)}')
    for joint, angle in zip(arm.actuated, reference):
        if not joint.lower <= angle <= joint.upper:
            return (f'puts {joint.name} at {angle:g}, beyond its limits '
                    f'[{joint.lower:g}, {joint.upper:g}]')
    return None


def tolerance_argument(text: str) -> float:
    """
    Return ``--orientation-tolerance``: within the controller's range of the parameter.

    :param text: the argument (rad)
    :returns: the tolerance (rad)
    :raises argparse.ArgumentTypeError: outside ``[0, MAX_ORIENTATION_TOLERANCE]``
    """
    import argparse
    value = arguments.non_negative(text)
    if value > MAX_ORIENTATION_TOLERANCE:
        raise argparse.ArgumentTypeError(
            f"must be at most {MAX_ORIENTATION_TOLERANCE:g} rad, as the controller's "
            f'orientation_tolerance, got {text!r}')
    return value


def main(args=None) -> int:
    """
    Run the arm comparison from the command line.

    :param args: arguments (see ``--help``), or None
    :returns: 0 when written, 2 when the robot or the arguments are refused (with the reason)
    """
    import argparse
    import sys
    from wrist_singularity.core.arm import (DEFAULT_BASE_LINK, DEFAULT_TIP_LINK,
                                            DescriptionError, parse_free_axes)
    from wrist_singularity.core.robots import robot_description, ROBOTS
    parser = argparse.ArgumentParser(prog='compare', description=__doc__.split('\n\n')[0])
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument('--urdf', type=Path, help='the robot URDF file')
    source.add_argument('--robot', choices=list(ROBOTS), help='a shipped robot')
    parser.add_argument('--base-link', default=None,
                        help=f"the chain's first link (default: {DEFAULT_BASE_LINK})")
    parser.add_argument('--tip-link', default=None,
                        help=f'its last link (default: {DEFAULT_TIP_LINK})')
    parser.add_argument('--free-axes', default='',
                        help='rotations of the tool left free for the policies, as the '
                             "controller's free_axes (e.g. rz); the scenarios and Servo's "
                             'rule keep the whole twist')
    parser.add_argument('--orientation-tolerance', type=tolerance_argument,
                        default=ORIENTATION_TOLERANCE,
                        help='orientation_tolerance of the tolerance policy, and of pinv and '
                             'nullspace in rows of their own, rad (default: '
                             f'{ORIENTATION_TOLERANCE:.4f}, 3 deg)')
    parser.add_argument('--max-joint-accel', type=arguments.non_negative, default=0.0,
                        help="the policies' limit on every joint's rate change, rad/s^2, as "
                             "the controller's max_joint_accel (default: 0, none; Servo's "
                             'rule runs without one)')
    parser.add_argument('--reference', type=arguments.finite, nargs='+',
                        help='a pose away from singularities, rad (default: near the middle of '
                             'the limits; a shipped robot has its own)')
    parser.add_argument('--policies', nargs='+', default=list(ARM_POLICIES),
                        choices=list(ARM_POLICIES), help='arm policies to run, in order')
    parser.add_argument('--no-servo', dest='servo', action='store_false',
                        help="leave out MoveIt Servo's rule")
    parser.add_argument('--output', type=Path, default=Path('output'),
                        help='folder for the table and figure (default: ./output)')
    options = parser.parse_args(args)
    try:
        if options.robot:
            shipped = ROBOTS[options.robot]
            description = robot_description(options.robot)
            base = options.base_link or shipped.base_link
            tip = options.tip_link or shipped.tip_link
            name = f'{options.robot} ({shipped.summary})'
        else:
            description = options.urdf.read_text()
            base = options.base_link or DEFAULT_BASE_LINK
            tip = options.tip_link or DEFAULT_TIP_LINK
            name = options.urdf.name
        arm = Arm(description, base, tip)
        task_arm = Arm(description, base, tip, parse_free_axes(options.free_axes))
    except (OSError, UnicodeDecodeError, DescriptionError) as error:
        print(f'compare: the robot is refused: {error}', file=sys.stderr)
        return 2
    if len(arm.joint_names) < LEAST_JOINTS:
        count = len(arm.joint_names)
        print(f'compare: the robot is refused: the chain from {base} to {tip} has {count} '
              f'joint{"s" if count != 1 else ""} ({", ".join(arm.joint_names)}); the '
              f'scenarios need a shoulder, an elbow and a wrist: {LEAST_JOINTS} or more',
              file=sys.stderr)
        return 2
    reference = options.reference or REFERENCES.get(options.robot)
    if reference is None:
        reference = default_reference(arm)
        print('reference pose (rad, --reference to choose one): '
              + ' '.join(f'{angle:.4g}' for angle in reference), flush=True)
    problem = reference_problem(arm, reference)
    if problem:
        print(f'compare: --reference {problem}', file=sys.stderr)
        return 2
    arguments.output_folder(parser, options.output)
    references = []
    if options.servo:
        servo = servo_reference()
        if servo is None:
            print("MoveIt Servo's rule lives in the source tree's benchmarks/: run from there "
                  'for it', flush=True)
        else:
            references.append(servo)
    if task_arm.free_axes:
        name += f", free {', '.join(task_arm.free_axes)}"
    print(f'{name}: {len(arm.joint_names)} joints, {base} to {tip}', flush=True)
    notes: List[str] = []
    warning = task_arm.free_axis_problem()
    if warning:
        notes.append(warning)
    rows = compare_arm(arm, reference, options.policies, references, notes, task_arm,
                       options.orientation_tolerance, options.max_joint_accel)
    title = f'{name}: the arm scenarios at {RATE:g} Hz'
    if options.max_joint_accel > 0.0:
        title += f', the policies within {options.max_joint_accel:g} rad/s^2'
    write(rows, options.output, title, notes)
    if rows:
        figure(rows, options.output / 'arm_comparison.png')
    print(table(rows))
    for note in notes:
        print(f'left out: {note}')
    print(f'written to {options.output}/: arm_comparison.md, arm_comparison.csv, '
          'arm_comparison.png')
    return 0
