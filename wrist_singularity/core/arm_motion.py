"""
An arm's motions in the base frame, a follower that commands them, and a run of the loop.

Conventions as in :mod:`~wrist_singularity.core.arm`: positions in m, rotations
as matrices in the base link's frame, twists ``(vx, vy, vz, wx, wy, wz)`` of the
tip link's origin in the base frame.

A motion is followed on the measured pose, as the wrist's command node follows
its path: a feed-forward twist along the motion from the point nearest the
measured pose, plus a correction of the tip toward the motion
(:data:`CORRECTION_GAIN`).  A policy that slows down therefore arrives late
instead of leaving the motion.  The tool's orientation is fed forward only, as a
teleoperator's twist is, so an error a policy leaves in it stays to the motion's
end: along the scenarios' paths the policies that keep it exactly keep it within
a tenth of a degree, but out of an exactly singular start the wrist's first turn
leaves ``scaled`` a few tenths of a degree off at 200 Hz, and more at a lower
rate or under an acceleration limit.  The ``tolerance`` policy feeds back the
commanded orientation itself, which a correction added here would count twice.
:func:`run` is the loop at one rate in lock step: the policy answers each
state, the plant integrates the rates over one period and stops each joint at
its limits.
"""

from dataclasses import dataclass, field
import math
from typing import Any, List, Optional, Tuple, Union

import numpy as np

from wrist_singularity.core.arm import Arm, rotation_error
from wrist_singularity.core.geometry import Vector

CORRECTION_GAIN = 20.0
"""Rate (1/s) at which the follower pulls the tip back to the motion: a tenth of the way per
step at 200 Hz."""

ARRIVAL_TOLERANCE = 1e-4
"""How close (m, or rad for a rotation) to the motion's end counts as arrived."""


def rotation_about(axis: Vector, angle: float) -> np.ndarray:
    """
    Return the rotation matrix of an angle about a unit axis (Rodrigues).

    :param axis: unit vector
    :param angle: rad
    :returns: 3 x 3 numpy array
    """
    x, y, z = (float(c) for c in axis)
    skew = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * skew + (1.0 - math.cos(angle)) * skew @ skew


@dataclass
class Command:
    """
    One step of a follower.

    :param twist: the commanded twist (6,)
    :param done: the motion's end is reached
    :param position_error: distance of the tip from the motion (m)
    :param orientation_error: angle of the tool from the motion's orientation (rad)
    :param rotation: the motion's orientation nearest the tool's, or None (a jog)
    """

    twist: np.ndarray
    done: bool
    position_error: float
    orientation_error: float
    rotation: Optional[np.ndarray] = None


class Line:
    """
    A straight line of the tip at constant speed, the tool's orientation fixed.

    :param start: the tip's first position (m)
    :param end: its last position (m)
    :param rotation: the tool's orientation all along
    :param speed: m/s, above 0
    """

    def __init__(self, start: Vector, end: Vector, rotation: np.ndarray, speed: float):
        self.start = np.asarray(start, dtype=float)
        self.end = np.asarray(end, dtype=float)
        self.rotation = np.asarray(rotation, dtype=float)
        self.length = float(np.linalg.norm(self.end - self.start))
        self.direction = (self.end - self.start) / self.length
        self.speed = speed
        self.duration = self.length / speed

    def pose_at(self, time: float) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the commanded pose at a time from the start, at the commanded speed.

        :param time: s, within ``[0, duration]``
        :returns: ``(position, rotation)``
        """
        along = min(max(time * self.speed, 0.0), self.length)
        return self.start + along * self.direction, self.rotation

    def command(self, position: np.ndarray, rotation: np.ndarray) -> Command:
        """
        Return the twist that follows the line from the measured pose.

        :param position: measured tip (m)
        :param rotation: measured tool orientation
        :returns: a :class:`Command`
        """
        along = float(self.direction @ (position - self.start))
        nearest = self.start + min(max(along, 0.0), self.length) * self.direction
        done = along >= self.length - ARRIVAL_TOLERANCE
        feed = np.zeros(3) if done else self.speed * self.direction
        turn = rotation_error(self.rotation, rotation)
        twist = np.concatenate((feed + CORRECTION_GAIN * (nearest - position), np.zeros(3)))
        return Command(twist, done, float(np.linalg.norm(nearest - position)),
                       float(np.linalg.norm(turn)), self.rotation)


class ToolRotation:
    """
    A rotation of the tool about a fixed axis through its point, the point still.

    :param position: the tip's position all along (m)
    :param start: the tool's first orientation
    :param axis: unit axis in the base frame
    :param angle: how far it turns (rad), above 0
    :param rate: rad/s, above 0
    :param tool_axis: for a tool free to turn about one of its axes (0, 1, 2 for x, y, z),
        square to ``axis``: the turn is measured by that axis alone
    """

    def __init__(self, position: Vector, start: np.ndarray, axis: Vector, angle: float,
                 rate: float, tool_axis: Optional[int] = None):
        self.position = np.asarray(position, dtype=float)
        self.start = np.asarray(start, dtype=float)
        self.axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        self.angle = angle
        self.speed = rate
        self.duration = angle / rate
        self.tool_axis = tool_axis

    def pose_at(self, time: float) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the commanded pose at a time from the start, at the commanded rate.

        :param time: s, within ``[0, duration]``
        :returns: ``(position, rotation)``
        """
        turned = min(max(time * self.speed, 0.0), self.angle)
        return self.position, rotation_about(self.axis, turned) @ self.start

    def command(self, position: np.ndarray, rotation: np.ndarray) -> Command:
        """
        Return the twist that follows the rotation from the measured pose.

        :param position: measured tip (m)
        :param rotation: measured tool orientation
        :returns: a :class:`Command`
        """
        if self.tool_axis is None:
            turned = float(self.axis @ rotation_error(rotation, self.start))
        else:
            first, now = self.start[:, self.tool_axis], rotation[:, self.tool_axis]
            turned = math.atan2(float(self.axis @ np.cross(first, now)), float(first @ now))
        nearest = rotation_about(self.axis, min(max(turned, 0.0), self.angle)) @ self.start
        done = turned >= self.angle - ARRIVAL_TOLERANCE
        feed = np.zeros(3) if done else self.speed * self.axis
        turn = rotation_error(nearest, rotation)
        twist = np.concatenate((CORRECTION_GAIN * (self.position - position),
                                feed))
        return Command(twist, done, float(np.linalg.norm(self.position - position)),
                       float(np.linalg.norm(turn)), nearest)


class ConstantTwist:
    """
    A constant twist for a while, with no path: a jog, as a spacemouse sends it.

    :param twist: (6,) in the base frame
    :param duration: s
    """

    def __init__(self, twist: Vector, duration: float):
        self.twist = np.asarray(twist, dtype=float)
        self.duration = duration
        self.speed = float(np.linalg.norm(self.twist))

    def moved(self, position: np.ndarray, rotation: np.ndarray,
              time: float) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the jog's own pose after ``time`` from a start pose.

        The tip moves on along the linear part, the tool turns by the angular part.

        :param position: the start's tip (m)
        :param rotation: the start's orientation
        :param time: s from the start
        :returns: ``(position, rotation)``
        """
        angular = self.twist[3:]
        rate = float(np.linalg.norm(angular))
        axis = angular / rate if rate > 0.0 else np.array([0.0, 0.0, 1.0])
        return (np.asarray(position) + time * self.twist[:3],
                rotation_about(axis, rate * time) @ np.asarray(rotation))

    def command(self, position: np.ndarray, rotation: np.ndarray) -> Command:
        """
        Return the jog's twist, whatever the pose.

        :param position: measured tip (unused)
        :param rotation: measured orientation (unused)
        :returns: a :class:`Command` that is never done
        """
        return Command(self.twist, False, 0.0, 0.0)


Motion = Union[Line, ToolRotation, ConstantTwist]
"""What :func:`run` follows."""


@dataclass
class ArmRun:
    """
    One run of the loop, sampled once per step (one row per step).

    :param time: s
    :param joints: measured joints
    :param rates: commanded joint rates
    :param twist_cmd: the follower's twist
    :param twist_out: the twist the commanded rates make
    :param position_error: m
    :param orientation_error: rad
    :param smallest: the Jacobian's smallest singular value
    :param scale: the policy's slow-down (1 as commanded)
    :param arrival: time the motion's end was reached (s), or None
    :param stopped_joint: a joint a position limit stopped, or ''
    :param beyond_reach: the last step's command pointed out of the arm's reach
    """

    time: np.ndarray
    joints: np.ndarray
    rates: np.ndarray
    twist_cmd: np.ndarray
    twist_out: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    smallest: np.ndarray
    scale: np.ndarray
    arrival: Optional[float] = None
    stopped_joint: str = ''
    beyond_reach: bool = False
    notes: List[str] = field(default_factory=list)


def step_plant(arm: Arm, joints: np.ndarray, rates: Vector, dt: float) -> np.ndarray:
    """
    Return the joints one period on, each stopped at its position limits.

    :param arm: the arm
    :param joints: joints now
    :param rates: commanded rates
    :param dt: period (s)
    :returns: the next joints
    """
    moved = joints + dt * np.asarray(rates, dtype=float)
    lower = np.array([joint.lower for joint in arm.actuated])
    upper = np.array([joint.upper for joint in arm.actuated])
    return np.clip(moved, lower, upper)


def run(arm: Arm, policy: Any, start: Vector, motion: Motion, rate: float = 200.0,
        timeout: Optional[float] = None) -> ArmRun:
    """
    Run the loop in lock step: state, command from the measured pose, policy, plant.

    :param arm: the arm
    :param policy: anything with ``step(joints, twist, dt)`` returning a
        :class:`~wrist_singularity.core.policies.PolicyStep` (a policy, or a reference rule)
    :param start: the first joints
    :param motion: a :class:`Line`, :class:`ToolRotation` or :class:`ConstantTwist`
    :param rate: the loop's rate (Hz)
    :param timeout: s; default three times the motion's duration plus 2 s
    :returns: an :class:`ArmRun`
    """
    dt = 1.0 / rate
    limit = motion.duration * 3.0 + 2.0 if timeout is None else timeout
    steps = int(round(limit * rate))
    if isinstance(motion, ConstantTwist):
        steps = int(round(motion.duration * rate))
    joints = np.array(start, dtype=float)
    rows: Tuple[list, ...] = tuple([] for _ in range(9))
    arrival, stopped, beyond = None, '', False
    for k in range(steps):
        position, rotation = arm.pose(joints)
        command = motion.command(position, rotation)
        if command.done:
            arrival = k * dt
            break
        result = policy.step(joints, arm.task_rates(joints, command.twist), dt)
        stopped = stopped or result.stopped_joint
        beyond = bool(getattr(result, 'beyond_reach', False))
        rates = np.asarray(result.joint_rates, dtype=float)
        orientation_error = command.orientation_error
        if arm.free_axes and command.rotation is not None:
            orientation_error = arm.orientation_deviation(command.rotation, rotation)
        for row, value in zip(rows, (k * dt, joints.copy(), rates, command.twist,
                                     arm.twist(joints, rates), command.position_error,
                                     orientation_error, arm.margin(joints), result.scale)):
            row.append(value)
        joints = step_plant(arm, joints, rates, dt)
    arrays = [np.array(row) for row in rows]
    return ArmRun(*arrays, arrival=arrival, stopped_joint=stopped, beyond_reach=beyond)


def solve_pose(arm: Arm, position: Vector, rotation: np.ndarray, guess: Vector,
               tolerance: float = 1e-10, iterations: int = 100) -> Optional[np.ndarray]:
    """
    Return joints that put the tip at a pose, from a nearby guess (damped Newton).

    :param arm: the arm
    :param position: tip position wanted (m)
    :param rotation: tool orientation wanted
    :param guess: joints to start from, near the answer
    :param tolerance: largest error left (m and rad)
    :param iterations: most Newton steps
    :returns: the joints, or None when it does not converge
    """
    joints = np.array(guess, dtype=float)
    target = np.asarray(position, dtype=float)
    for _ in range(iterations):
        here, turned = arm.pose(joints)
        error = np.concatenate((target - here, rotation_error(rotation, turned)))
        if float(np.linalg.norm(error)) < tolerance:
            return joints
        jacobian = arm.jacobian(joints)
        step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + 1e-9 * np.eye(6), error)
        longest = float(np.max(np.abs(step)))
        joints = joints + (step * (0.2 / longest) if longest > 0.2 else step)
    return None


def walk_to(arm: Arm, joints: Vector, position: Vector, rotation: np.ndarray,
            steps: int = 50) -> Optional[np.ndarray]:
    """
    Return the joints at a pose reached from the joints' own pose in small steps.

    The pose is moved there on a straight line and a slerp, and solved at each
    step from the last: the answer is on the same branch of the inverse
    kinematics as the start.

    :param arm: the arm
    :param joints: where to start
    :param position: tip position wanted (m)
    :param rotation: tool orientation wanted
    :param steps: how many intermediate poses
    :returns: the joints, or None when a step does not converge
    """
    here, turned = arm.pose(joints)
    axis_angle = rotation_error(rotation, turned)
    angle = float(np.linalg.norm(axis_angle))
    axis = axis_angle / angle if angle > 0.0 else np.array([0.0, 0.0, 1.0])
    current = np.array(joints, dtype=float)
    for k in range(1, steps + 1):
        share = k / steps
        current = solve_pose(arm, here + share * (np.asarray(position) - here),
                             rotation_about(axis, share * angle) @ turned, current)
        if current is None:
            return None
    return current


MOTIONS = ('line', 'tool_rotation')
"""The arm motions the command node runs from the tip's pose at the start."""


def motion_from(kind: str, position: Vector, rotation: np.ndarray, line_offset: Vector,
                line_speed: float, rotation_axis: Vector, rotation_angle: float,
                rotation_rate: float) -> Motion:
    """
    Return an arm motion that starts at the tip's pose: a line, or a turn about the tool point.

    :param kind: one of :data:`MOTIONS`
    :param position: the tip at the start (m, base frame)
    :param rotation: the tool's orientation at the start
    :param line_offset: where the line ends, from the start (m, base frame)
    :param line_speed: m/s
    :param rotation_axis: the turn's axis (base frame), any length above 0
    :param rotation_angle: how far it turns (rad)
    :param rotation_rate: rad/s
    :returns: a :class:`Line` or a :class:`ToolRotation`
    :raises ValueError: for an unknown kind, a zero offset or a zero axis
    """
    if kind == 'line':
        offset = np.asarray(line_offset, dtype=float)
        if not float(np.linalg.norm(offset)) > 0.0:
            raise ValueError('line_offset needs a length above 0')
        return Line(position, np.asarray(position) + offset, rotation, line_speed)
    if kind == 'tool_rotation':
        axis = np.asarray(rotation_axis, dtype=float)
        if not float(np.linalg.norm(axis)) > 0.0:
            raise ValueError('rotation_axis needs a length above 0')
        return ToolRotation(position, rotation, axis / np.linalg.norm(axis), rotation_angle,
                            rotation_rate)
    raise ValueError(f"unknown arm motion '{kind}'; choose one of: " + ', '.join(MOTIONS))


def least_time(arm: Arm, start: Vector, motion: Motion, rate: float = 200.0
               ) -> Optional[float]:
    """
    Return the time the joints' velocity limits force on a motion kept exactly.

    The motion's poses at the commanded speed are solved for the joints, one
    period apart, each from the last (the branch of the start); each period is
    stretched by the largest ratio of a joint's rate to its limit, where it is
    above 1: the time-optimal slow-down along the path, pointwise.

    :param arm: the arm
    :param start: the joints at the motion's start
    :param motion: a :class:`Line` or :class:`ToolRotation`
    :param rate: samples per second of the motion
    :returns: the least duration (s), or None when a pose does not solve
    """
    dt = 1.0 / rate
    caps = np.array(arm.velocity_limits)
    joints = np.array(start, dtype=float)
    total = 0.0
    steps = int(math.ceil(motion.duration * rate))
    for k in range(1, steps + 1):
        position, rotation = motion.pose_at(min(k * dt, motion.duration))
        following = solve_pose(arm, position, rotation, joints)
        if following is None:
            return None
        span = min(k * dt, motion.duration) - (k - 1) * dt
        ratio = float(np.max(np.abs(following - joints) / span / caps))
        total += span * max(1.0, ratio)
        joints = following
    return total
