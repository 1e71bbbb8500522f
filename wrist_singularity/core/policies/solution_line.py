"""
The line of exact solutions of a wrist with one joint more than it needs.

Conventions as in :mod:`~wrist_singularity.core.policies.settings`.  The
4-joint Jacobian ``J`` (3 x 4) of a 4-axis wrist has rank 3 except at the
wrist's own singularity, so the joint rates that give the commanded hand
rates exactly form a line ``particular + c null``: ``particular`` is the
minimum-norm one, ``pinv(J) w``, and ``null`` spans ``J``'s null space.
Moving along the line changes no hand rate, which is what the 4-axis
policies use their fourth joint for.  The particular solution is the
policy's :class:`~wrist_singularity.core.singular.Solver`'s: the filtered
pseudo-inverse, with the escape from the wrist's own singularity where the
line loses a direction (:mod:`~wrist_singularity.core.singular`).
"""

import functools
import math
from typing import NamedTuple, Optional, Sequence, Tuple

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.singular import Solver

NULL_FLOOR = 1e-12
"""Components of a unit null direction below this count as zero."""


class SolutionLine(NamedTuple):
    """
    Every joint-rate vector of the 4-axis wrist that gives the commanded hand rates.

    :param particular: the minimum-norm solution (rad/s)
    :param null: unit null-space direction of ``J``
    :param smallest_singular_value: the 4-axis wrist's distance from its own
        singularity (0 there), in hand rad/s per joint rad/s
    """

    particular: np.ndarray
    null: np.ndarray
    smallest_singular_value: float


def solution_line(solver: Solver, joints: Vector, hand_rates: Vector) -> SolutionLine:
    """
    Return the line of exact solutions for the hand rates.

    :param solver: the policy's solver over all four joints
    :param joints: joint angles (rad)
    :param hand_rates: ``(p, q, r)`` in the hand frame (rad/s)
    :returns: a :class:`SolutionLine`
    """
    particular = np.array(solver.rates(joints, hand_rates))
    solved = solver.last
    if solved is None:  # the exact inverse, or no command: the decomposition at this pose
        decomposition = getattr(solver.chain, 'decomposition', None)
        if decomposition is not None:
            _, sigma, vt = decomposition(joints)
        else:
            _, sigma, vt = np.linalg.svd(solver.chain.task_jacobian(joints))
        rows = len(sigma)
        return SolutionLine(particular, vt[rows], float(sigma[rows - 1]))
    return SolutionLine(particular, solved.null[0], solved.smallest)


def band(line: SolutionLine, lowest: Sequence[float],
         highest: Sequence[float]) -> Optional[Tuple[float, float]]:
    """
    Return the range of ``c`` for which every ``particular_i + c null_i`` is within bounds.

    :param line: a :class:`SolutionLine`
    :param lowest: each joint's lowest rate (rad/s)
    :param highest: each joint's highest rate (rad/s)
    :returns: ``(low, high)``, or None when no point of the line is within the bounds
    """
    low, high = -math.inf, math.inf
    # Python floats: numpy's scalars cost several times as much per operation, for the same sums
    starts = np.asarray(line.particular, dtype=float).tolist()
    alongs = np.asarray(line.null, dtype=float).tolist()
    for start, along, bottom, top in zip(starts, alongs, lowest, highest):
        if abs(along) < NULL_FLOOR:
            if not bottom <= start <= top:
                return None
            continue
        a, b = (bottom - start) / along, (top - start) / along
        low, high = max(low, min(a, b)), min(high, max(a, b))
    return (low, high) if low <= high else None


def least_peak(line: SolutionLine, limits: Sequence[float]) -> float:
    """
    Return the ``c`` whose rates have the smallest largest ratio to their limits.

    The largest ratio is convex and piecewise linear in ``c``; its minimum
    lies where two joints' ratios meet, or where one is zero.

    :param line: a :class:`SolutionLine`
    :param limits: each joint's rate limit (rad/s)
    :returns: ``c``
    """
    limits = np.asarray(limits, dtype=float)
    starts = np.asarray(line.particular, dtype=float) / limits
    alongs = np.asarray(line.null, dtype=float) / limits
    moving = np.abs(alongs) > NULL_FLOOR
    # each pair of joints, where their ratios meet with the same sign and with opposite signs:
    # one fancy index per side, as two stacks of the pairs cost as much as the rest together
    first, second, signs = _meeting_pairs(len(starts))
    slopes = alongs[first] + signs * alongs[second]
    meets = -(starts[first] + signs * starts[second])
    meeting = np.abs(slopes) > NULL_FLOOR
    candidates = np.concatenate(([0.0], -starts[moving] / alongs[moving],
                                 meets[meeting] / slopes[meeting]))
    peaks = np.abs(starts + candidates[:, None] * alongs).max(axis=1)
    return float(candidates[peaks.argmin()])


@functools.lru_cache(maxsize=None)
def _meeting_pairs(count):
    # each pair (i, j), i < j, twice: j's ratio taken with the sign -1, then +1
    first, second = np.triu_indices(count, 1)
    return np.repeat(first, 2), np.repeat(second, 2), np.tile([-1.0, 1.0], len(first))


def on_line(line: SolutionLine, c: float) -> np.ndarray:
    """
    Return the point ``c`` of a solution line.

    :param line: a :class:`SolutionLine`
    :param c: the coordinate along ``null``
    :returns: joint rates (rad/s)
    """
    return line.particular + c * line.null
