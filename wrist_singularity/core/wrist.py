"""
Any spherical wrist: its joint axes from first to last, and the tool's axis.

Conventions (``docs/conventions.md``); this module owns the general wrist,
:mod:`~wrist_singularity.core.kinematics` the paper's Z-Y-X wrist, which
is :data:`PAPER_WRIST` here and keeps its own fast formulas:

* Axes: three letters from ``x``, ``y``, ``z``, no letter twice in a row,
  each joint turning about that axis of the frame the joints before it
  left (intrinsic): the six Tait-Bryan sequences (``zyx``, ``xyz``, ...)
  and the six proper Euler sequences (``zyz``, ``yzy``, ...).  A fourth
  letter, not the third again, is the redundant joint about the hand's axis
  of that name: ``zyxz`` is the paper's 4-axis wrist.
  ``R = Rot(a1, q1) Rot(a2, q2) Rot(a3, q3) [Rot(a4, q4)]``, hand to base.
* Joints: ``(q1, q2, q3, q4)``, named ``(psi, theta, phi, alpha)`` on the
  topics whatever the axes; ``q4 = 0`` on a 3-axis wrist.
* Tool: the tip lies on the hand's ``tool_axis`` at ``probe_length``.
* Hand rates: the hand's angular velocity in the hand frame, rad/s.
* Singular case: the 3-axis Jacobian's determinant is ``+-cos(q2)`` for a
  Tait-Bryan sequence and ``+-sin(q2)`` for a proper Euler one;
  :meth:`Wrist.margin` returns ``cos(q2)`` or ``sin(q2)`` (``cos(theta)``
  for the paper's wrist).  At zero the first and third axes line up and the
  hand cannot turn about their common normal with the second (the lost
  direction, :meth:`Wrist.lost_direction`).  :meth:`Wrist.joint_rates`
  divides by the margin in closed form; within
  :data:`~wrist_singularity.core.singular.EXACT` of the singular set, where
  the division has no limit, it takes the pseudo-inverse's limit
  (:mod:`~wrist_singularity.core.singular`), which gives every direction the
  wrist can still turn in and none it cannot.
"""

import math
from typing import Optional, Tuple

import numpy as np

from wrist_singularity.core.euler_parameters import from_matrix, rotate
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.kinematics import (hand_quaternion, hand_rates_from_joint_rates,
                                               hand_rotation, jacobian, JOINT_NAMES,
                                               joint_rate_tuple, lost_direction, rot_x, rot_y,
                                               rot_z)
from wrist_singularity.core.singular import EXACT, inverse_factors

AXIS_INDEX = {'x': 0, 'y': 1, 'z': 2}
"""Index of each axis letter."""

ROTATIONS = {'x': rot_x, 'y': rot_y, 'z': rot_z}
"""Rotation matrix about each axis."""

PAPER_AXES = 'zyxz'
"""The paper's 4-axis wrist; ``zyx`` without the redundant joint."""

TOOL_AXES = tuple(AXIS_INDEX)
"""The hand axes a tool may lie along."""

SEQUENCES = tuple(a + b + c for a in 'xyz' for b in 'xyz' for c in 'xyz' if a != b != c)
"""The twelve Euler and Tait-Bryan sequences."""


def wrist_problem(axes: str, tool_axis: str = 'x') -> Optional[str]:
    """
    Return why axes and a tool axis describe no spherical wrist, or None.

    :param axes: joint axes, first to last, three or four letters
    :param tool_axis: the hand axis the tool lies along
    :returns: the reason, or None
    """
    if not isinstance(axes, str) or len(axes) not in (3, 4) or any(
            a not in AXIS_INDEX for a in axes):
        return ('wrist_axes needs 3 letters (a 3-axis wrist) or 4 (with the redundant joint) '
                'from x, y, z')
    if axes[:3] not in SEQUENCES:
        return (f'wrist_axes {axes!r} turns twice in a row about one axis: the first three '
                f'must be an Euler or Tait-Bryan sequence, e.g. zyx or zyz')
    if len(axes) == 4 and axes[3] == axes[2]:
        return (f"wrist_axes {axes!r}: the redundant joint turns about the third joint's axis "
                'and adds nothing')
    if tool_axis not in TOOL_AXES:
        return 'tool_axis needs x, y or z'
    return None


def _turn(index, c, s, v, inverse):
    # Rot(axis, q) v, or its transpose, by the other two axes in cyclic order
    b, d = (index + 1) % 3, (index + 2) % 3
    if inverse:
        s = -s
    w = [v[0], v[1], v[2]]
    w[b] = c * v[b] - s * v[d]
    w[d] = s * v[b] + c * v[d]
    return w


def _cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _unit(index):
    return tuple(1.0 if i == index else 0.0 for i in range(3))


class Wrist:
    """
    A spherical wrist: its joint axes and the tool's axis.

    :param axes: joint axes, first to last (``zyxz``: the paper's)
    :param tool_axis: the hand axis the probe or tool lies along
    :raises ValueError: for axes or a tool axis that describe no wrist
    """

    joint_names = JOINT_NAMES
    """The joints, in the order of every joint vector: four, ``alpha`` still on a 3-axis wrist."""

    primary_joints = (0, 1, 2)
    """The joints a policy without the redundant joint turns: the first three."""

    task_size = 3
    """Components of the task: the hand's angular rates ``(p, q, r)``."""

    task_words = 'the hand rates (p, q, r)'
    """What the task's components are, for a refusal of the wrong number of them."""

    def __init__(self, axes: str = PAPER_AXES, tool_axis: str = 'x'):
        problem = wrist_problem(axes, tool_axis)
        if problem:
            raise ValueError(problem)
        self.axes = axes
        self.tool_axis = tool_axis
        self.redundant = len(axes) == 4
        self.proper_euler = axes[0] == axes[2]
        self.paper = axes in ('zyx', 'zyxz')
        self._index = tuple(AXIS_INDEX[a] for a in axes)
        self._units = tuple(_unit(i) for i in self._index)
        self._tool = np.array(_unit(AXIS_INDEX[tool_axis]))
        self.margin_name = 'sin(theta)' if self.proper_euler else 'cos(theta)'
        """The margin in words, ``theta`` being ``q2``."""
        self.margin_of_q2 = math.sin if self.proper_euler else math.cos
        """The margin as a function of ``q2`` alone, for loops that integrate the joints."""
        self._zero_column = np.zeros((3, 1))

    def __repr__(self):
        """Return the wrist as its constructor call."""
        return f'Wrist({self.axes!r}, {self.tool_axis!r})'

    def __eq__(self, other):
        """Say whether two wrists have the same axes and tool axis."""
        return isinstance(other, Wrist) and (self.axes, self.tool_axis) == (other.axes,
                                                                            other.tool_axis)

    def __hash__(self):
        """Return a hash of the axes and the tool axis."""
        return hash((self.axes, self.tool_axis))

    @property
    def three_axis(self) -> 'Wrist':
        """Return the same wrist without its redundant joint."""
        return Wrist(self.axes[:3], self.tool_axis)

    def rotation(self, joints: Vector) -> np.ndarray:
        """
        Return the hand orientation, hand to base.

        :param joints: ``(q1, q2, q3[, q4])`` (rad); ``q4`` ignored on a 3-axis wrist
        :returns: 3x3 rotation matrix
        """
        if self.paper:
            return hand_rotation(joints if self.redundant else joints[:3])
        matrix = np.eye(3)
        for letter, angle in zip(self.axes, joints):
            matrix = matrix @ ROTATIONS[letter](float(angle))
        return matrix

    def quaternion(self, joints: Vector) -> Tuple[float, float, float, float]:
        """
        Return the hand orientation as Euler parameters ``(w, x, y, z)``.

        :param joints: joint angles (rad)
        :returns: unit quaternion, either sign
        """
        if self.paper:
            return hand_quaternion(joints if self.redundant else joints[:3])
        return tuple(float(c) for c in from_matrix(self.rotation(joints)))

    def orientation(self, joints: Vector) -> np.ndarray:
        """
        Return the hand orientation as Euler parameters with ``w >= 0``, as ``tip_pose`` has it.

        :param joints: joint angles (rad)
        :returns: numpy array ``(w, x, y, z)``, unit length
        """
        e = np.array(self.quaternion(joints))
        return -e if e[0] < 0.0 else e

    def tip(self, joints: Vector, probe_length: float) -> np.ndarray:
        """
        Return the tool tip in the base frame.

        :param joints: joint angles (rad)
        :param probe_length: distance of the tip from the wrist centre
        :returns: 3-vector
        """
        if not self.paper:
            return probe_length * (self.rotation(joints) @ self._tool)
        # the paper's closed-form quaternion turns the tool axis at a quarter of the matrices' cost
        return probe_length * rotate(self.quaternion(joints), self._tool)

    def pose(self, joints: Vector,
             probe_length: float) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
        """
        Return the tool tip and the orientation together, as ``tip_pose`` carries them.

        The same values as :meth:`tip` and :meth:`orientation`, in floats,
        from one quaternion: the plant publishes both every step.

        :param joints: joint angles (rad)
        :param probe_length: distance of the tip from the wrist centre
        :returns: ``(tip, e)``: the tip's 3 coordinates, and ``(w, x, y, z)`` with ``w >= 0``
        """
        if not self.paper:
            return tuple(self.tip(joints, probe_length).tolist()), tuple(
                self.orientation(joints).tolist())
        e = self.quaternion(joints)
        tip = rotate(e, self._tool)
        if e[0] < 0.0:
            e = tuple(-c for c in e)
        return (probe_length * float(tip[0]), probe_length * float(tip[1]),
                probe_length * float(tip[2])), tuple(float(c) for c in e)

    def margin(self, joints: Vector) -> float:
        """
        Return the singularity margin: ``cos(q2)`` (Tait-Bryan) or ``sin(q2)`` (proper Euler).

        Its magnitude is the 3-axis Jacobian's determinant's.

        :param joints: joint angles (rad)
        :returns: in ``[-1, 1]``, zero exactly at the singularity
        """
        return self.margin_of_q2(joints[1])

    def _columns(self, joints):
        # the first three joints' axes in the frame after the third: hand rates before q4
        i, j, k = self._index[:3]
        c2, s2 = math.cos(joints[1]), math.sin(joints[1])
        c3, s3 = math.cos(joints[2]), math.sin(joints[2])
        third = self._units[2]
        second = _turn(k, c3, s3, self._units[1], True)
        first = _turn(k, c3, s3, _turn(j, c2, s2, self._units[0], True), True)
        return first, second, third

    def jacobian3(self, joints: Vector) -> np.ndarray:
        """
        Return the 3-axis Jacobian: hand rates before ``q4`` from the first three joint rates.

        :param joints: joint angles (rad)
        :returns: 3x3 numpy array, one column per joint
        """
        if self.paper:
            return jacobian(float(joints[1]), float(joints[2]))
        return np.array(self._columns(joints)).T

    def jacobian(self, joints: Vector) -> np.ndarray:
        """
        Return the whole wrist's Jacobian: hand rates in the hand frame from all joint rates.

        :param joints: joint angles (rad), four of them
        :returns: 3 x 3 (3-axis) or 3 x 4 numpy array
        """
        first = self.jacobian3(joints)
        if not self.redundant:
            return first
        last = ROTATIONS[self.axes[3]](float(joints[3]))
        return np.column_stack([last.T @ first, self._units[3]])

    def before_last(self, joints: Vector, hand_rates: Vector, last_rate: float = 0.0) -> list:
        """
        Return the hand rates in the frame before the fourth joint, its own share taken off.

        :param joints: joint angles (rad)
        :param hand_rates: ``(p, q, r)`` in the hand frame (rad/s)
        :param last_rate: the fourth joint's rate (rad/s)
        :returns: the three rates the first three joints must give (rad/s)
        """
        w = [float(hand_rates[0]), float(hand_rates[1]), float(hand_rates[2])]
        if not self.redundant:
            return w
        if self.paper:
            alpha = float(joints[3])
            ca, sa = math.cos(alpha), math.sin(alpha)
            return [w[0] * ca - w[1] * sa, w[0] * sa + w[1] * ca, w[2] - last_rate]
        index = self._index[3]
        angle = float(joints[3])
        if angle != 0.0:
            w = _turn(index, math.cos(angle), math.sin(angle), w, False)
        w = list(w)
        w[index] -= last_rate
        return w

    def joint_rates(self, joints: Vector, hand_rates: Vector,
                    last_rate: float = 0.0) -> Tuple[float, float, float, float]:
        """
        Return joint rates that give the hand rates, with the redundant joint at ``last_rate``.

        Eq. 2 (and eq. 6 with the redundant joint) for any sequence: the
        hand rates are turned into the frame before the fourth joint, its
        share taken off, and the 3-axis Jacobian inverted in closed form (its
        adjugate over its determinant).  Within
        :data:`~wrist_singularity.core.singular.EXACT` of the singular set
        the pseudo-inverse's limit is taken instead: every hand rate the
        wrist can still make is made, and the lost one gives nothing.

        :param joints: joint angles (rad)
        :param hand_rates: ``(p, q, r)`` in the hand frame (rad/s)
        :param last_rate: the fourth joint's rate (rad/s); 0 on a 3-axis wrist
        :returns: tuple of four rates (rad/s)
        """
        last = float(last_rate) if self.redundant else 0.0
        if abs(self.margin_of_q2(joints[1])) < SINGULAR_SET:
            w = np.array(self.before_last(joints, hand_rates, last_rate))
            u, sigma, vt = np.linalg.svd(self.jacobian3(joints))
            rates = vt.T @ (inverse_factors(sigma, EXACT, 0.0) * (u.T @ w))
            return (float(rates[0]), float(rates[1]), float(rates[2]), last)
        if self.paper:
            return joint_rate_tuple(joints if self.redundant else joints[:3], hand_rates,
                                    last_rate)
        first, second, third = self._columns(joints)
        w = self.before_last(joints, hand_rates, last_rate)
        across = _cross(second, third)
        determinant = _dot(first, across)
        return (_dot(across, w) / determinant, _dot(_cross(third, first), w) / determinant,
                _dot(_cross(first, second), w) / determinant, last)

    def least_singular_value(self, joints: Vector) -> float:
        """
        Return a lower bound of the smallest singular value of the 3-axis Jacobian.

        With the three axes unit vectors the two larger singular values
        multiply to at most 1.5 (their squares sum to at most 3), and the three
        to ``|det| = |margin|``; so the smallest is at least ``|margin| / 1.5``.
        The 4-axis Jacobian's, with a column more, is at least as large.

        :param joints: joint angles (rad)
        :returns: the bound, ``|margin| / 1.5``
        """
        return abs(self.margin_of_q2(joints[1])) / 1.5

    def exact_inverse(self, joints: Vector, hand_rates: Vector,
                      band: float) -> Optional[Tuple[float, float, float, float]]:
        """
        Return eq. 2's joint rates where they are what a filtered inverse gives, else None.

        Where :meth:`least_singular_value` is at least ``band`` no singular
        value is filtered, and the closed form is exact.

        :param joints: joint angles (rad)
        :param hand_rates: ``(p, q, r)`` (rad/s)
        :param band: the filter's band (:func:`~wrist_singularity.core.singular.solve`)
        :returns: four rates, ``alpha`` still, or None inside the band
        """
        if self.least_singular_value(joints) < band:
            return None
        return self.joint_rates(joints, hand_rates, 0.0)

    def task_jacobian(self, joints: Vector) -> np.ndarray:
        """
        Return the hand rates' Jacobian over all four joints, ``alpha``'s column zero on 3 axes.

        :param joints: joint angles (rad)
        :returns: 3 x 4 numpy array
        """
        matrix = self.jacobian(joints)
        return matrix if self.redundant else np.hstack([matrix, self._zero_column])

    def hand_rates(self, joints: Vector, rates: Vector) -> Tuple[float, float, float]:
        """
        Return the hand rates the joint rates give (the forward Jacobian).

        :param joints: joint angles (rad)
        :param rates: joint rates (rad/s), three or four
        :returns: ``(p, q, r)`` in the hand frame (rad/s), floats
        """
        if self.paper:
            return hand_rates_from_joint_rates(joints if self.redundant else joints[:3],
                                               rates if self.redundant else rates[:3])
        matrix = self.jacobian(joints)
        return tuple((matrix @ np.asarray(rates[:matrix.shape[1]], dtype=float)).tolist())

    def lost_direction(self, joints: Vector) -> np.ndarray:
        """
        Return the direction in the base frame the wrist loses at its singularity.

        The first joint's axis crossed with the second's: both always
        perpendicular, and at the singularity the third lines up with the
        first.

        :param joints: joint angles (rad); only ``q1`` matters
        :returns: unit 3-vector
        """
        if self.paper:
            return lost_direction(joints)
        first = self._units[0]
        angle = float(joints[0])
        second = _turn(self._index[0], math.cos(angle), math.sin(angle), self._units[1], False)
        return np.array(_cross(first, second))


SINGULAR_SET = 1.5 * EXACT
"""The 3-axis margin below which :meth:`Wrist.joint_rates` takes the pseudo-inverse's limit: the
smallest singular value may then be :data:`~wrist_singularity.core.singular.EXACT` or less."""

PAPER_WRIST = Wrist()
"""The paper's 4-axis Z-Y-X wrist, tool on the hand's x axis."""
