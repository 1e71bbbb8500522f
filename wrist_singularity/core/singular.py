"""
Joint rates for task rates, up to a singular configuration, at it, and out of it.

Conventions as in ``docs/conventions.md``.  ``J``
(m x k) gives the task rates of the driven joints' rates; with the singular
value decomposition ``J = sum_i s_i u_i v_i^T`` and ``c_i = u_i . w`` the
commanded task rates' part along ``u_i``:

* **The filtered inverse** ``sum_i c_i f(s_i) v_i``, with ``f(s) = 1/s`` for
  ``s >= band`` (the exact inverse: away from the singular set nothing
  changes) and ``f(s) = s / band^2`` below, so that it is continuous, and
  zero at ``s = 0``, where ``1/s`` has no limit.  Damped least squares is
  ``f(s) = s / (s^2 + lambda^2)``.
* **What is lost**: the part of ``w`` that ``f`` leaves out,
  ``c_i (1 - s_i f(s_i))`` along each ``u_i`` with ``s_i < band``.  A
  first-order rule cannot produce it: it lies outside the Jacobian's range.
* **The escape** (:class:`Escape`): a joint motion that makes the lost part
  producible.  Near the singular set (``s_i`` above :data:`EXACT`) it is
  ``sign(c_i) v_i``, the direction the time-scaled inverse takes as ``s_i``
  falls to zero; the hand hardly moves (``J v_i = s_i u_i``), the way the
  paper's time scaling turns the wrist at its corner.  On the singular set
  itself that direction has no sign, and the escape is the null-space motion
  along which the lost part becomes producible fastest (a finite difference
  of ``J^T w``), its sign kept from step to step; on an arm whose null
  motion keeps it on the set, the direction that raises the smallest
  singular value fastest (:func:`away_from_the_set`).  It moves the joints at up
  to their rate limits, in proportion to the share of the command lost, and
  more slowly for commands smaller than :data:`ESCAPE_RAMP`.
* **Leaving the set** (an arm): once a path-keeping solve has escaped from a
  singular set where two or more singular values are lost at once (an iiwa
  straight up: its elbow straight and four axes in line), with a part of the
  command lost, it keeps the filtered inverse and the escape, at full speed
  (the rate limit then slows them as one), until the exact inverse is within
  the rate limits or no singular value is in the band: the exact inverse
  slowed down there takes the direction of the smallest value, which leads
  along the set, not off it.
* **Beyond the reach** (an arm): a lost part that every way off the set
  takes the task away from (:func:`beyond_reach`: a straight elbow, an arm
  stretched) is not escaped for.  On the set, and near it where the exact
  inverse would have to slow down for it (judged at the nearest singular
  configuration), the rest of the command goes on, or, half or more of it
  beyond, the chain stops; :attr:`Escape.beyond_reach` says why.  On a chain
  with no null space of its own the judgement then holds for the same command
  (:data:`SAME_COMMAND`) while a singular value is in the band
  (:meth:`Escape.holds_beyond`): the part within the reach creeps the arm off
  the edge, and the test, read again there, said "within" at one step in a
  few, the exact inverse then chasing the lost part back onto the set.

Commands smaller than :data:`MIN_TASK_RATE` count as zero: at a singular
configuration float residue would otherwise become joint motion.
"""

import math
from typing import Callable, NamedTuple, Optional, Protocol, Sequence, Tuple

import numpy as np

from wrist_singularity.core.geometry import Vector

EXACT = 1e-6
"""Singular values at or below this count as exactly zero: their vectors' pairing, and so the
escape's sign, is arbitrary there."""

DEFAULT_BAND = 0.01
"""Singular values below this are filtered (hand rad/s per joint rad/s on a wrist): 0.57 deg of
a wrist's singularity."""

MIN_TASK_RATE = 1e-6
"""Task rates smaller than this in magnitude (rad/s on a wrist) count as zero in every policy."""

ESCAPE_RAMP = 0.01
"""A lost command smaller than this (rad/s on a wrist) turns the joints off the singular
configuration in proportion, so a tiny command moves them slowly."""

AHEAD = 1e-3
"""How far along the rest of the motion (rad) the escape looks for the sense the time-scaled
inverse will take once off the singular set."""

DIFFERENCE = 1e-6
"""Joint step (rad) of the finite differences that find the escape on the singular set."""

NEGLIGIBLE = 1e-9
"""A command's part along a singular direction below this share of its largest part is float
residue, not a part of the command."""

LEAVING_SCALE = 0.02
"""The time scale of what a path-keeping solve can still make on the singular set itself, with
a part of the command lost: enough to leave the set along the path in a step, after which the
exact inverse's time scaling takes over (on an arm leaving a set of two or more lost values, the
filtered inverse until the exact one is within the limits: :attr:`Escape.leaving`)."""


class Chain(Protocol):
    """
    What the solver needs of a robot's kinematics: a wrist, or an arm.

    Optionally also ``exact_inverse(joints, task_rates, band)`` (a closed
    form where nothing is filtered, else None) and
    ``least_singular_value(joints)`` (a cheap lower bound of the smallest
    singular value of ``task_jacobian``'s primary columns).
    """

    joint_names: Sequence[str]
    """One name per joint, first to last."""

    primary_joints: Sequence[int]
    """The joints a non-redundant policy drives, by index."""

    task_size: int
    """Components of the task rates: a policy's step refuses any other number."""

    task_words: str
    """What those components are, in words, for the refusal."""

    def task_jacobian(self, joints: Vector) -> np.ndarray:
        """Return the task rates' Jacobian over every joint (rows: task rates)."""


class Solved(NamedTuple):
    """
    The driven joints' rates for a command, and what is lost at a singular configuration.

    :param rates: the driven joints' rates (rad/s): the filtered (or damped) inverse
    :param escape: the joint rates of the escape (rad/s), driven joints only, or None
    :param smallest: the smallest singular value of the driven joints' Jacobian
    :param lost: the share of the command the inverse leaves out near the singular set, 0 to 1
    :param null: the right singular vectors beyond the Jacobian's rows (rows): its null space
        where it has more columns than rows
    :param scale: the time scale a path-keeping solve put on ``rates`` on the singular set
    """

    rates: np.ndarray
    escape: Optional[np.ndarray]
    smallest: float
    lost: float
    null: np.ndarray
    scale: float = 1.0


def magnitude(task_rates: Vector) -> float:
    """
    Return the size of a command.

    :param task_rates: the task rates
    :returns: their Euclidean norm
    """
    if isinstance(task_rates, np.ndarray):
        task_rates = task_rates.tolist()  # Python floats: numpy's scalars cost more per sum
    return math.sqrt(sum(float(rate) * float(rate) for rate in task_rates))


def still(task_rates: Vector) -> bool:
    """
    Say whether a command counts as no command: smaller than :data:`MIN_TASK_RATE`.

    :param task_rates: the task rates
    :returns: True when it is
    """
    return magnitude(task_rates) < MIN_TASK_RATE


def inverse_factors(singular_values: np.ndarray, band: float, damping: float) -> np.ndarray:
    """
    Return ``f(s)`` for each singular value: the exact, filtered or damped inverse's gain.

    :param singular_values: ``s_i >= 0``
    :param band: below this the exact inverse is filtered to zero at ``s = 0``
    :param damping: lambda of damped least squares; 0: none
    :returns: numpy array of ``f(s_i)``, finite for every ``s_i``
    """
    s = np.asarray(singular_values, dtype=float)
    if damping > 0.0:
        return s / (s * s + damping * damping)
    gain = np.empty_like(s)
    outside = s >= band
    gain[outside] = 1.0 / s[outside]
    gain[~outside] = s[~outside] / (band * band)
    return gain


class Escape:
    """
    The joint motion that turns a chain off a singular configuration, the sign kept step to step.

    :param jacobian: callable of the joints returning the driven joints' Jacobian (m x k)
    :param centre: each driven joint's preferred angle (the middle of its range), for the
        sign of the first escape on the singular set
    """

    def __init__(self, jacobian: Callable[[np.ndarray], np.ndarray], centre: Sequence[float],
                 bounded: bool = False):
        self._jacobian = jacobian
        self._centre = np.asarray(centre, dtype=float)
        self.bounded = bounded
        """Whether the task has a reach (an arm's tip position): a lost part beyond it is
        refused, not escaped for."""
        self.previous: Optional[np.ndarray] = None
        self.leaving = False
        """Whether a path-keeping solve on a bounded task is leaving the singular set: it
        escaped from the set itself, two or more singular values lost there and a part of the
        command, and the exact inverse is not yet within the rate limits, some singular value
        still inside the band."""
        self.beyond_reach = False
        """Whether the last direction asked for lay beyond the task's reach."""
        self._held_beyond: Optional[np.ndarray] = None

    def reset(self) -> None:
        """Forget the last escape: the next one chooses its sign afresh."""
        self.previous = None
        self.leaving = False
        self._held_beyond = None

    def holds_beyond(self, task_rates: Vector) -> bool:
        """
        Say whether a lost part of this command was judged beyond the reach, a judgement held.

        It is held after a step that judged it so on a chain with no null space of
        its own, for a command within :data:`SAME_COMMAND` of that step's, until a
        step with no singular value in the band, another command or a reset.

        :param task_rates: the command
        :returns: True while the judgement holds for it
        """
        if self._held_beyond is None:
            return False
        w = np.asarray(task_rates, dtype=float)
        return (float(np.linalg.norm(w - self._held_beyond))
                <= SAME_COMMAND * float(np.linalg.norm(w)))

    def hold_beyond(self, task_rates: Optional[np.ndarray]) -> None:
        """
        Hold the judgement that a lost part of this command lies beyond the reach, or let it go.

        :param task_rates: the command judged so; None: no judgement held
        """
        self._held_beyond = None if task_rates is None else np.array(task_rates, dtype=float)

    def direction(self, joints: np.ndarray, lost_task: np.ndarray, u: np.ndarray,
                  s: np.ndarray, vt: np.ndarray, coefficients: np.ndarray,
                  lost: np.ndarray, kept_rates: np.ndarray,
                  task_rates: np.ndarray, beyond: Optional[bool] = None) -> Optional[np.ndarray]:
        """
        Return the unit joint direction that regains the lost part, or None when none does.

        :param joints: the driven joints (rad)
        :param lost_task: the task rates lost, as a task vector
        :param u: left singular vectors (columns)
        :param s: singular values
        :param vt: right singular vectors (rows)
        :param coefficients: the command's part along each ``u_i``
        :param lost: which singular values lie below the band
        :param kept_rates: the joint rates that make the rest of the command (rad/s)
        :param task_rates: the whole command
        :param beyond: whether the lost part lies beyond the reach, where the caller has judged
            it (:func:`lost_beyond_reach`) at this pose already; None: judged here
        :returns: unit vector over the driven joints
        """
        self.beyond_reach = False
        paired = lost & (s > EXACT)
        if beyond is None and self.bounded:
            beyond = lost_beyond_reach(self._jacobian, joints, u, s, vt, lost, lost_task)
        if self.bounded and beyond:
            self.beyond_reach = True
            self.previous = None
            return None
        if np.any(paired):
            # near the singular set: the direction the time-scaled inverse takes as s falls to 0
            direction = vt[:len(s)][paired].T @ (coefficients[paired] / s[paired])
        else:
            direction = self._on_the_singular_set(joints, lost_task, s, vt)
            if direction is None:
                # on the set, and no motion of the joints regains the lost part: beyond the
                # reach as well (a UR's all-zero pose, stretched with its wrist in line, asked
                # to roll the tool about the arm's own line: the arm held still, reporting 2 %
                # of the command made and no reason)
                self.beyond_reach = self.bounded
                self.previous = None
                return None
            ahead = self._ahead(joints, kept_rates, task_rates)
            if ahead is not None:
                # the sign the inverse takes once the rest of the motion has left the set
                if float(direction @ ahead) < 0.0:
                    direction = -direction
            elif self.previous is not None:
                if float(direction @ self.previous) < 0.0:
                    direction = -direction
            else:
                dominant = int(np.argmax(np.abs(direction)))
                toward = self._centre[dominant] - joints[dominant]
                if (toward < 0.0) != (direction[dominant] < 0.0) and toward != 0.0:
                    direction = -direction
                elif toward == 0.0 and direction[dominant] < 0.0:
                    direction = -direction
        length = float(np.linalg.norm(direction))
        if length < 1e-12:
            return None
        self.previous = direction / length
        return self.previous

    def _ahead(self, joints, kept_rates, task_rates):
        # the time-scaled inverse's direction a little way along the rest of the motion
        size = float(np.linalg.norm(kept_rates))
        if size < 1e-12:
            return None
        return natural_direction(self._jacobian(joints + AHEAD * kept_rates / size), task_rates)

    def _on_the_singular_set(self, joints, lost_task, s, vt):
        # the null space: right singular vectors of zero singular values, and those the matrix
        # has no singular value for (more joints than task rates)
        null = np.vstack([vt[:len(s)][s <= EXACT], vt[len(s):]])
        if not len(null):
            return None
        base = self._jacobian(joints)
        slopes = [(self._jacobian(joints + DIFFERENCE * n) - base) / DIFFERENCE for n in null]
        lost = lost_task / float(np.linalg.norm(lost_task))
        # moving by t along x in the null space makes y ~ M^T x the near-null direction,
        # M_ab = lost . (dJ/dn_a) n_b.  Along an eigenvector of M^T (eigenvalue l) the
        # near-null direction stays x, with J x ~ t l lost, so the time-scaled inverse's
        # direction there is sign(t l) x: with l > 0 it carries on away from the set in
        # either sense; with l < 0 it turns back to the set in both
        bilinear = np.array([[float(lost @ slope @ n) for n in null] for slope in slopes])
        values, vectors = np.linalg.eig(bilinear.T)
        leaving = (np.abs(values.imag) < 1e-9) & (values.real > 1e-6)
        if np.any(leaving):
            best = int(np.argmax(np.where(leaving, values.real, -1.0)))
            return null.T @ np.real(vectors[:, best])
        if self.bounded:
            # an arm with no null direction off the set (a wrist's two parallel axes turning
            # against each other, which keeps the joint between them at 0): off the null space,
            # the way the smallest singular value rises fastest. The null motion instead turned
            # a UR5e-class wrist 100 deg before the jog could be followed, after 0.62 s
            _, away = away_from_the_set(self._jacobian, joints, self.previous)
            if away is not None:
                return away
        # no such direction (a single null direction that keeps the chain on the set): the one
        # along which the lost part becomes producible fastest, J^T (lost part) growing
        growth = np.column_stack([slope.T @ lost_task for slope in slopes])
        if float(np.max(np.abs(growth))) < 1e-9:
            return None
        _, _, combination = np.linalg.svd(growth)
        return null.T @ combination[0]


def beyond_reach(jacobian: Callable[[np.ndarray], np.ndarray], joints: np.ndarray,
                 near_null: np.ndarray, lost_task: np.ndarray,
                 redundant: Optional[np.ndarray] = None) -> bool:
    """
    Say whether a lost part of a command points out of the task's reach, as at a straight elbow.

    Moving by ``t x`` along the (near-)null directions ``x`` moves the task to
    second order by ``t^2 / 2 H[x, x]``, whichever the sign of ``t``; with
    ``lost . H[x, x] < 0`` for every ``x`` (the form negative definite), every
    way off the set takes the task away from the lost part: it lies beyond the
    edge of the workspace and no escape can make it.  A chain with more joints
    than its task moves along its own null space as well (``redundant``): where
    some ``x`` of the whole null space has ``lost . H[x, x] > 0``, that motion
    regains the lost part, and it is within the reach.  (A 7-joint arm at its
    wrist singularity: the lost direction alone reads a negative form, while the
    elbow's self-motion with it regains the lost part.)

    :param jacobian: callable of the driven joints returning their Jacobian
    :param joints: the driven joints
    :param near_null: right singular vectors (rows) of the singular values in the band
    :param lost_task: the lost part of the command, a task vector
    :param redundant: right singular vectors (rows) beyond the task's size, spanning the
        null space a redundant chain has everywhere; None or none: a chain without one
    :returns: True when it lies beyond the reach
    """
    size = float(np.linalg.norm(lost_task))
    if not len(near_null) or size == 0.0:
        return False
    base = jacobian(joints)
    lost = lost_task / size
    slopes = [(jacobian(joints + DIFFERENCE * a) - base) / DIFFERENCE for a in near_null]

    def largest_motion(directions):
        # the largest eigenvalue of the lost part's second-order form over the directions,
        # the first of which have their slopes taken
        form = np.array([[float(lost @ slope @ b) for b in directions] for slope in slopes])
        return float(np.max(np.linalg.eigvalsh(0.5 * (form + form.T))))

    if largest_motion(near_null) >= -CURVATURE:
        return False
    if redundant is None or not len(redundant):
        return True
    # with the redundant null space, only a form that regains the lost part counts: one of
    # its directions may move nothing at all (an iiwa's straight elbow, A3 and A5 in line,
    # turning against each other), a zero the lost rows alone do not have
    slopes += [(jacobian(joints + DIFFERENCE * a) - base) / DIFFERENCE for a in redundant]
    return largest_motion(np.vstack((near_null, redundant))) <= CURVATURE


CURVATURE = 1e-3
"""A second-order task motion (task unit per joint unit squared) below this counts as none."""


def solve(matrix: np.ndarray, task_rates: Vector, band: float, escape: Escape,
          joints: np.ndarray, damping: float = 0.0,
          caps: Optional[Sequence[float]] = None,
          decomposition: Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]] = None) -> Solved:
    """
    Return the driven joints' rates for a command, and the escape where a part of it is lost.

    With ``caps`` the solve keeps the path: it is the exact inverse wherever
    that exists (the rate limit then slows it down, the paper's time
    scaling), and on the singular set itself, with a part of the command
    lost, the part the wrist can make goes on at :data:`LEAVING_SCALE` and
    the escape turns the joints; one step later the exact inverse exists
    again.

    :param matrix: the driven joints' Jacobian (m x k)
    :param task_rates: the command (m)
    :param band: singular values below this are filtered to zero at 0
    :param escape: the chain's :class:`Escape`, which keeps its sign from step to step
    :param joints: the driven joints (rad), for the escape
    :param damping: lambda of damped least squares; 0: none
    :param caps: the driven joints' rate limits, to keep the path inside the band; None: not
    :param decomposition: ``numpy.linalg.svd(matrix)``, where the caller has it already
    :returns: a :class:`Solved`
    """
    w = np.asarray(task_rates, dtype=float)
    beyond = None  # whether the lost part lies beyond the reach, once judged
    u, s, vt = np.linalg.svd(matrix) if decomposition is None else decomposition
    coefficients = u.T[:len(s)] @ w
    lost = s < band
    if np.any(lost) and escape.holds_beyond(w):
        beyond = True
    else:
        escape.hold_beyond(None)
    size = float(np.linalg.norm(w))
    smallest = float(s[-1]) if len(s) == matrix.shape[1] or len(s) == matrix.shape[0] else 0.0
    if not np.any(lost):
        escape.leaving = False
    # leaving the set, the filtered inverse rather than the exact one: an iiwa's exact inverse
    # led it along its straight-up set, the smallest singular value falling from 7.7e-4 to
    # 1.2e-6, while it made 7 % of a jog in the lost direction in 1 s
    leaving = caps is not None and escape.leaving
    if caps is not None and np.any(lost) and size >= MIN_TASK_RATE:
        exact = exact_scale(s, vt, coefficients, caps)
        if leaving and exact >= 1.0:
            # the exact inverse within the rate limits: the path kept from here (the filtered
            # one, kept on, let an iiwa's tip sink 5.2 mm in its band in 1 s; now 1.3 mm)
            leaving = escape.leaving = False
        takes_exact = exact > 0.0 and not leaving and not (
            escape.bounded and exact < LEAVING_SCALE and _filtered_share(
                s, coefficients, lost, band, damping, size) < ARM_LEAVING_SHARE)
        if takes_exact and escape.bounded:
            # near an edge of the reach, not the exact inverse for a lost part beyond it:
            # slowed down for that part, it crept to the edge, and the filtered inverse took
            # the arm off it again, step after step (a KR 6 stretched, making 0.999 and 0.001
            # of a jog by turns). Within the rate limits as well: a KR 6 turning its tool with
            # the tip held, stretched, chased the 1.6 % of the command beyond the reach, A3
            # kicked across the straight elbow at up to 0.99 of its limit and back, 8 times in
            # the jog's last 0.47 s. Judged once: the escape below takes this answer
            if beyond is None:
                unproduced = _unproduced(s, coefficients, lost,
                                         inverse_factors(s, band, damping))
                beyond = lost_beyond_reach(escape._jacobian, joints, u, s, vt, lost,
                                           u[:, :len(s)] @ unproduced)
            takes_exact = not beyond
        if takes_exact:
            # the exact inverse, which the rate limit then slows down: the path is kept (on an
            # arm, unless it would crawl for a sliver the filter drops: an iiwa straight up)
            gain = np.where(s > EXACT, 1.0 / np.maximum(s, EXACT), 0.0)
            return Solved(vt[:len(s)].T @ (gain * coefficients), None, smallest, 0.0,
                          vt[len(s):])
    gain = inverse_factors(s, band, damping)
    rates = vt[:len(s)].T @ (gain * coefficients)
    unproduced = _unproduced(s, coefficients, lost, gain)
    share = float(np.linalg.norm(unproduced)) / size if size > 0.0 else 0.0
    direction = None
    if share > 1e-9 and size >= MIN_TASK_RATE:
        direction = escape.direction(np.asarray(joints, dtype=float), u[:, :len(s)] @ unproduced,
                                     u, s, vt, coefficients, lost, rates, w, beyond)
    else:
        escape.reset()
        escape.beyond_reach = False
    if (caps is not None and escape.bounded and direction is not None
            and share >= ARM_LEAVING_SHARE and bool(np.any(lost & (s <= EXACT)))
            and np.count_nonzero(lost) >= 2):
        # on a set where several singular values are lost at once: leaving it (see
        # Escape.leaving); where one is, the exact inverse leaves along the path (a UR's wrist;
        # the filtered inverse straightened the elbow of example-robot-data's UR5 from
        # compare's own reference, crawling along it at 65 %, where the exact one stopped it
        # there with beyond_reach)
        escape.leaving = True
    if escape.beyond_reach and escape.bounded and matrix.shape[1] <= matrix.shape[0]:
        # held for this command (a redundant chain's self-motion changes what its reach is as
        # it moves: an iiwa straight up, its lost jog read beyond for one step and within after,
        # and held it fell 5.2 mm behind, against 1.3 mm)
        escape.hold_beyond(w)
    if escape.beyond_reach and share >= REACH_STOP_SHARE and (
            caps is not None or np.all(s[lost] <= EXACT)):
        # at the edge, the part within the reach of a command mostly beyond it crept along it
        # in a cycle (the step off the set, the inverse back onto it), turning the tool: stop.
        # (Near the set, damped least squares, which drops much of the command there, judged
        # a wrist's near miss so and halted: it stops on the set only.)
        return Solved(np.zeros(matrix.shape[1]), None, smallest, share, vt[len(s):], 0.0)
    scale = 1.0
    if (caps is not None and np.any(lost) and size >= MIN_TASK_RATE and share >= SLIGHT_LOSS
            and not escape.beyond_reach):
        # a lost part beyond the task's reach is dropped: the rest goes on at its speed.
        # On the singular set with a part of the command lost: the rest goes on slowly, which
        # takes the wrist off the set along its path, while the escape turns the joints
        scale = LEAVING_SCALE
        if leaving:
            # off the set already: the rest at its speed, the escape regaining the lost part
            scale = 1.0
        elif escape.bounded:
            # an arm: slowed in proportion to the share lost, so a few thousandths lost as it
            # moves along the set (an iiwa's straight-up pose) cost as little; at 2 % it crept
            scale = 1.0 - (1.0 - LEAVING_SCALE) * min(1.0, share / ARM_LEAVING_SHARE)
        rates = rates * scale
    return Solved(rates, direction, smallest, share, vt[len(s):], scale)


REACH_STOP_SHARE = 0.5
"""A command whose share beyond the task's reach is at least this stops a chain on its
singular set, with :attr:`Escape.beyond_reach` set to say why; less of it beyond, the rest is
followed."""

SAME_COMMAND = 0.05
"""A command within this share of its own size of one whose lost part was judged beyond the
reach is the same command: the judgement holds for it (:meth:`Escape.holds_beyond`)."""

ARM_LEAVING_SHARE = 0.05
"""On an arm, the share of the command lost on the singular set at which the rest goes on at
:data:`LEAVING_SCALE`; less lost, less slowed (its path error grows with the share dropped)."""

SLIGHT_LOSS = 1e-4
"""A path-keeping solve on the singular set slows down only for a lost share at least this: a
feasible jog moving along the set (an arm's all-zero pose) loses a few millionths by the
turning of the lost direction, and slowing it all to :data:`LEAVING_SCALE` for that froze it."""


def lost_beyond_reach(jacobian: Callable[[np.ndarray], np.ndarray], joints: np.ndarray,
                      u: np.ndarray, s: np.ndarray, vt: np.ndarray, lost: np.ndarray,
                      lost_task: np.ndarray) -> bool:
    """
    Say whether a lost part points beyond an edge of the reach, on the singular set or near it.

    An edge of the reach is a fold: each lost direction ``v`` leads onto the set
    (the smallest singular value changes along it at first order, ``u^T (dJ/dv) v``)
    within :data:`NEAREST_SET`.  There, one Newton step along each, the second-order
    test of :func:`beyond_reach` says on which side the lost part lies.  At a wrist's
    near miss ``v`` runs along the set instead (on the UR5e-class arm's 1 deg miss the
    value changes by 0.008 or less per rad of it): no edge, and the test taken at the
    pose itself read the sign of that slope as one.  On the set the test is taken at the
    pose.

    :param jacobian: callable of the driven joints returning their Jacobian
    :param joints: the driven joints (rad)
    :param u: left singular vectors (columns) at ``joints``
    :param s: singular values at ``joints``
    :param vt: right singular vectors (rows) at ``joints``
    :param lost: which singular values count as lost
    :param lost_task: the lost part of the command, a task vector
    :returns: True when it lies beyond the reach
    """
    here = np.asarray(joints, dtype=float)
    near = np.flatnonzero(lost & (s > EXACT))
    if not len(near):
        return beyond_reach(jacobian, here, vt[:len(s)][lost], lost_task, vt[len(s):])
    base = jacobian(here)
    on_the_set = here.copy()
    for index in near:
        direction = vt[index]
        slope = float(u[:, index] @ (jacobian(here + DIFFERENCE * direction) - base)
                      @ direction) / DIFFERENCE
        if abs(slope) * NEAREST_SET < s[index]:
            return False  # the lost direction runs along the set: no edge near
        on_the_set -= (s[index] / slope) * direction
    _, values, rows = np.linalg.svd(jacobian(on_the_set))
    count = int(np.count_nonzero(lost))
    return beyond_reach(jacobian, on_the_set, rows[:len(values)][-count:], lost_task,
                        rows[len(values):])


NEAREST_SET = 0.05
"""How far (rad) along a lost direction the singular set may lie for an edge of the reach to be
judged there."""


def _unproduced(s, coefficients, lost, gain):
    # the command's part along each u_i that the filtered (or damped) inverse, of gains
    # inverse_factors, leaves out
    kept = np.where(lost, s * gain, 1.0)
    return np.where(lost, coefficients * (1.0 - kept), 0.0)


def _filtered_share(s, coefficients, lost, band, damping, size):
    unproduced = _unproduced(s, coefficients, lost, inverse_factors(s, band, damping))
    return float(np.linalg.norm(unproduced)) / size


def exact_scale(s: np.ndarray, vt: np.ndarray, coefficients: np.ndarray,
                caps: Sequence[float]) -> float:
    """
    Return the time scale the exact inverse needs to stay within the rate limits.

    :param s: singular values
    :param vt: right singular vectors (rows)
    :param coefficients: the command's part along each left singular vector
    :param caps: the rate limits (rad/s)
    :returns: in ``[0, 1]``: 0 where the exact inverse does not exist
    """
    # Python floats: on six values numpy's calls cost more than their arithmetic
    parts = np.asarray(coefficients, dtype=float).tolist()
    # a part of the command below float noise is no part of it
    floor = NEGLIGIBLE * max(abs(part) for part in parts)
    gains = []
    for part, value in zip(parts, np.asarray(s, dtype=float).tolist()):
        present = abs(part) > floor
        if present and value <= EXACT:
            return 0.0
        gains.append(part / value if present else 0.0)
    exact = (vt[:len(s)].T @ np.array(gains)).tolist()
    peak = max(abs(rate) / cap for rate, cap in zip(exact, caps))
    return 1.0 if peak <= 1.0 else 1.0 / peak


def escape_rates(direction: np.ndarray, share: float, size: float,
                 caps: Sequence[float]) -> np.ndarray:
    """
    Return the escape's joint rates: at the driven joints' rate limits for a command wholly lost.

    :param direction: the unit escape direction over the driven joints
    :param share: the share of the command lost, 0 to 1
    :param size: the command's magnitude
    :param caps: the driven joints' rate limits (rad/s)
    :returns: joint rates (rad/s)
    """
    reach = min(cap / abs(component) for cap, component in zip(caps, direction)
                if abs(component) > 1e-12)
    return direction * (reach * share * min(1.0, size / ESCAPE_RAMP))


def combined(solved: Solved, size: float, caps: Sequence[float]) -> Tuple[float, ...]:
    """
    Return the inverse's rates with the escape added, as floats.

    :param solved: a :class:`Solved`
    :param size: the command's magnitude
    :param caps: the driven joints' rate limits (rad/s)
    :returns: the driven joints' rates (rad/s)
    """
    rates = solved.rates
    if solved.escape is not None:
        rates = rates + escape_rates(solved.escape, solved.lost, size, caps)
    return tuple(rates.tolist())


def drives_every_joint(chain: Chain, driven: Sequence[int]) -> bool:
    """
    Say whether a policy drives every joint of its chain, in order.

    :param chain: the chain, with ``joint_names``
    :param driven: the joints the policy turns, by index
    :returns: True where the driven joints' Jacobian is the chain's own
    """
    names = getattr(chain, 'joint_names', None)
    return names is not None and tuple(driven) == tuple(range(len(names)))


def whole_decomposition(chain: Chain, driven: Sequence[int]) -> Optional[
        Callable[[Vector], Tuple[np.ndarray, np.ndarray, np.ndarray]]]:
    """
    Return the chain's own ``decomposition(joints)``, where the driven joints are all of them.

    :param chain: the chain; an arm keeps one decomposition per pose
    :param driven: the joints the policy turns, by index
    :returns: the callable, or None where the chain has none or columns would be picked
    """
    if not drives_every_joint(chain, driven):
        return None
    return getattr(chain, 'decomposition', None)


CLIMB_SHARE = 0.9
"""Under an acceleration limit, a path-keeping solve on a square Jacobian climbs off its set
for a command at least this much along its lost directions (a jog in the direction lost);
less (a near miss of the set) it keeps the path and pays time."""


def mostly_lost(coefficients: np.ndarray, lost: np.ndarray, task_rates: Vector) -> bool:
    """
    Say whether a command lies at least :data:`CLIMB_SHARE` along its lost directions.

    :param coefficients: the command's part along each left singular vector
    :param lost: which singular values count as lost
    :param task_rates: the command
    :returns: True for a jog in the direction lost, False for a near miss of the set
    """
    return (float(np.linalg.norm(coefficients[lost]))
            >= CLIMB_SHARE * float(np.linalg.norm(task_rates)))


CLIMB_ALONG = 0.5
"""The climb is left out where the direction off the set lies at least this much along the
near-null direction: the time-scaled inverse itself leaves the set there."""


class Solver:
    """
    One policy's joint rates for task rates through its chain's singular set.

    Where the chain says its exact inverse is as good (``exact_inverse``,
    away from the band of the singular set) that is used as it is: on a
    wrist, eq. 2 in closed form; elsewhere :func:`solve`.

    :param chain: the robot's kinematics: ``joint_names``, ``task_jacobian``, and
        optionally ``exact_inverse(joints, task_rates, band)``
    :param driven: the joints the policy turns, by index; the others stand still
    :param band: singular values below this are filtered (see :func:`solve`)
    :param caps: every joint's rate limit (rad/s), for the escape's speed
    :param centre: every joint's preferred angle, for the first escape's sign
    :param escapes: turn off the singular set for what the inverse loses (the escape); False
        leaves the lost part out, for a policy with a way out of its own
    :param keep_path: inside the band, slow down rather than leave the path (see :func:`solve`)
    """

    def __init__(self, chain: Chain, driven: Sequence[int], band: float, caps: Sequence[float],
                 centre: Sequence[float], escapes: bool = True, keep_path: bool = False):
        self.chain = chain
        self.escapes = escapes
        self.keep_path = keep_path
        self.scale = 1.0
        """The time scale the last solve put on its rates (1 outside the band)."""
        self.driven = tuple(driven)
        self.band = band
        self._caps = [caps[i] for i in self.driven]
        self._rate_limits = list(self._caps)
        self._count = len(chain.joint_names)
        self._joints = None
        self._every_joint = drives_every_joint(chain, self.driven)
        # an arm's decomposition of its Jacobian, one per pose, which the exact inverse took
        self._decomposition = whole_decomposition(chain, self.driven)
        self.escape = Escape(self._driven_jacobian, [centre[i] for i in self.driven],
                             bool(getattr(chain, 'bounded_task', False)))
        # the chain's own exact inverse, where the policy drives the joints it is for
        self._exact = (getattr(chain, 'exact_inverse', None)
                       if self.driven == tuple(chain.primary_joints) else None)
        self.last: Optional[Solved] = None
        """The last step's :class:`Solved`, or None after the exact inverse."""
        self._climb: Optional[np.ndarray] = None
        """The last direction climbed off the singular set under an acceleration limit."""

    def _driven_jacobian(self, driven_joints):
        if self._every_joint:
            return self.chain.task_jacobian(driven_joints)
        joints = list(self._joints)
        for index, angle in zip(self.driven, driven_joints):
            joints[index] = float(angle)
        return self.chain.task_jacobian(joints)[:, self.driven]

    def reset(self) -> None:
        """Forget the escape's sign."""
        self.escape.reset()
        self._climb = None

    def plan_within(self, caps: Sequence[float]) -> None:
        """
        Plan the next solve's escape and slow-down within these rates instead of the limits.

        :param caps: every joint's largest rate this step (rad/s): under an acceleration
            limit, what the joints can reach from their last rates
        """
        self._caps = [caps[i] for i in self.driven]

    def _climbing(self, matrix, task_rates, driven_joints, decomposition):
        # under an acceleration limit a path-keeping solve on a square Jacobian just off its
        # set, with a command almost wholly lost (a 6-joint arm's wrist in line, jogged along
        # the direction it lost): the escape's first step reached only a few thousandths of a
        # radian off the set. There the exact inverse spins the two aligned joints against
        # each other, which never raises the smallest singular value, so the arm crawled (a
        # KR 6 made 0 % of the jog in 1 s; from its all-zero pose it wound A4 to its stop and
        # ended moving against the command). The time-scaled inverse goes on within what the
        # joints can reach, and the joints climb off the set as well, at what they can reach,
        # until the exact inverse fits the rate limits
        u, s, vt = np.linalg.svd(matrix) if decomposition is None else decomposition
        last = self.last
        if float(s[-1]) >= self.band or last.scale == 0.0 or self.escape.beyond_reach:
            return last
        w = np.asarray(task_rates, dtype=float)
        coefficients = u.T[:len(s)] @ w
        if not mostly_lost(coefficients, s < self.band, w):
            return last
        exact = exact_scale(s, vt, coefficients, self._rate_limits)
        if exact >= 1.0:
            return last
        _, away = away_from_the_set(self._driven_jacobian, driven_joints, self._climb)
        if away is None or abs(float(away @ vt[len(s) - 1])) > CLIMB_ALONG:
            # the near-null direction takes the chain off the set by itself (an elbow's fold)
            return last
        self._climb = away
        within = exact_scale(s, vt, coefficients, self._caps)
        return last._replace(rates=last.rates * within, escape=away, lost=1.0 - exact,
                             scale=last.scale * within)

    @property
    def stopped(self) -> bool:
        """Whether the last solve stopped the chain: its command lay mostly beyond the reach."""
        return self.scale == 0.0 and self.escape.beyond_reach

    def rates(self, joints: Vector, task_rates: Vector, damping: float = 0.0) -> Tuple[float, ...]:
        """
        Return every joint's rate for the command: the driven ones solved, the others zero.

        :param joints: the measured joints (rad)
        :param task_rates: the command
        :param damping: lambda of damped least squares; 0: none
        :returns: one rate per joint (rad/s)
        """
        self.scale = 1.0
        if still(task_rates):
            self.escape.reset()
            self.last = None
            return (0.0,) * self._count
        if damping == 0.0 and self._exact is not None:
            rates = self._exact(joints, task_rates, self.band)
            if rates is not None:
                self.escape.reset()
                self.last = None
                return rates
        self._joints = [float(joint) for joint in joints]
        driven_joints = np.array([self._joints[i] for i in self.driven])
        matrix = self.chain.task_jacobian(self._joints)[:, self.driven]
        decomposition = (None if self._decomposition is None
                         else self._decomposition(self._joints))
        self.last = solve(matrix, task_rates, self.band, self.escape, driven_joints, damping,
                          self._caps if self.keep_path else None, decomposition)
        if (self.keep_path and self.escape.bounded and self.last.escape is None
                and self._caps != self._rate_limits and matrix.shape[1] <= matrix.shape[0]):
            self.last = self._climbing(matrix, task_rates, driven_joints, decomposition)
        self.scale = self.last.scale
        if not self.escapes:
            self.last = self.last._replace(escape=None)
        solved = combined(self.last, magnitude(task_rates), self._caps)
        if len(self.driven) == self._count:
            return solved
        rates = [0.0] * self._count
        for index, rate in zip(self.driven, solved):
            rates[index] = rate
        return tuple(rates)


STOP_REACH = 0.1
"""Singular values below this are watched by :class:`SingularStop`."""

TURNING = 0.5
"""A step counts as the turn along the near-null direction when at least this share of it lies
along that direction (or the rate limit slowed it)."""

STOP_SHARE = 0.5
"""Share of the way to the singular set a stopped step goes."""


def short_of_the_set(chain: Chain, joints: Vector, rates: np.ndarray, dt: float, band: float,
                     caps: Sequence[float],
                     bounds: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> np.ndarray:
    """
    Return rates whose motion along the lost direction stops short of the singular set.

    Within ``band`` of the set (the smallest singular value ``s``, off the set itself),
    a step whose motion would take ``s`` more than :data:`STOP_SHARE` of the way to zero, or
    through it (its sign by this step's pairing, ``u^T J(after) v``), is cut along the lost
    direction ``v`` to :data:`STOP_SHARE` of the way, and clipped to the limits again: the set
    is approached by halves, never in one step that leaves ``s`` too small to read its sign
    by (a KR 6 jogging beyond its reach from its all-zero pose kicked once so).  Along ``v``
    the task hardly moves (``J v = s u``), so the rest of the step goes on as it was; where
    the whole step was cut instead, an arm on a jog along its set crawled at 0 % of it.

    :param chain: an arm: ``decomposition`` and ``task_jacobian``
    :param joints: the measured joints (rad)
    :param rates: the step's joint rates (rad/s), one per joint
    :param dt: the step's length (s)
    :param band: singular values at or above this are left alone
    :param caps: the rate limits (rad/s)
    :param bounds: the stops' rate range ``(low, high)``, or None
    :returns: the rates, cut or as they were
    """
    u, values, vt = chain.decomposition(joints)
    last = len(values) - 1
    smallest = float(values[last])
    if not EXACT < smallest < band:
        return rates
    lost, first = vt[last].copy(), u[:, last].copy()
    after = np.asarray(joints, dtype=float) + dt * rates
    value_after = float(first @ chain.task_jacobian(after) @ lost)
    chain.task_jacobian(joints)  # the cache back at this pose for the steps that follow
    if value_after > (1.0 - STOP_SHARE) * smallest:
        return rates
    along = float(lost @ rates)
    kept = STOP_SHARE * smallest / (smallest - value_after)
    rates = rates - (1.0 - kept) * along * lost
    limits = np.asarray(caps, dtype=float)
    rates = np.clip(rates, -limits, limits)
    if bounds is not None:
        rates = np.clip(rates, np.minimum(bounds[0], 0.0), np.maximum(bounds[1], 0.0))
    return rates


def natural_direction(matrix: np.ndarray, task_rates: np.ndarray,
                      decomposition: Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]] = None
                      ) -> Optional[np.ndarray]:
    """
    Return the direction the time-scaled inverse takes as its smallest singular value falls.

    :param matrix: the driven joints' Jacobian
    :param task_rates: the command
    :param decomposition: ``(u, s, vt)`` of ``matrix``, where the caller has it
    :returns: ``sign(c) v`` of the smallest singular value, or None on the set itself
    """
    u, s, vt = np.linalg.svd(matrix) if decomposition is None else decomposition
    k = len(s) - 1
    if s[k] <= EXACT:
        return None
    return vt[k] * float(u[:, k] @ task_rates)


class SingularStop:
    """
    A step near the singular set does not overshoot to come straight back.

    Near its singular set a chain's time-scaled inverse moves along the
    near-null direction ``v`` at the joints' rate limits, in the sense of the
    command's part ``c`` along the nearly lost direction.  A whole step at
    the limits can overshoot in two ways, and the next step comes straight
    back, a joint reversing at its limit step after step:

    * it crosses the set where the motion on the far side turns back (the
      set is a fold of the map from joints to task, and the command points
      out of it): the step is cut to :data:`STOP_SHARE` of the way to the set;
    * it carries ``c`` through zero (the turn that makes the command
      producible again is done within the step): the step is cut to where
      ``c`` is zero, by linear interpolation.

    The cut is one common factor, so the path is kept.  A step whose motion
    carries on past the set (an exact passage through a singularity) is left
    alone, and so is a step the rate limit did not slow down.

    :param chain: the robot's kinematics, with ``task_jacobian``, and optionally
        ``least_singular_value(joints)``, a cheap lower bound that skips the check far
        from the set, and ``stop_reach(dt)``, how near the set a step can reach it (default
        :data:`STOP_REACH`)
    :param driven: the joints the policy turns, by index
    :param band: the policy's filter band
    """

    def __init__(self, chain: Chain, driven: Sequence[int], band: float = DEFAULT_BAND):
        self.chain = chain
        self.driven = list(driven)
        self.band = band
        self._every_joint = drives_every_joint(chain, self.driven)
        """Every joint is driven: the Jacobian is the driven joints', no columns to pick."""
        # the chain's optional parts, looked up once: a step asks for them at every command
        self._stop_reach = getattr(chain, 'stop_reach', None)
        self._bound = getattr(chain, 'least_singular_value', None)
        self._decomposition = whole_decomposition(chain, self.driven)

    def apply(self, rates: Vector, joints: Vector, task_rates: Vector, dt: float,
              saturated: bool = True) -> Tuple[Tuple[float, ...], float]:
        """
        Return the rates scaled so that the step does not overshoot, and the factor.

        :param rates: the step's joint rates (rad/s)
        :param joints: the measured joints (rad)
        :param task_rates: the command
        :param dt: the step's length (s)
        :param saturated: whether the rate limit slowed this step down
        :returns: ``(rates, scale)``
        """
        rates = tuple(rates)
        w = np.asarray(task_rates, dtype=float)
        if not any(w.tolist()):
            return rates, 1.0
        reach = STOP_REACH if self._stop_reach is None else self._stop_reach(dt)
        if self._bound is not None and self._bound(joints) >= reach:
            return rates, 1.0  # cheaply known to be far from the set
        here = np.asarray(joints, dtype=float)
        if self._decomposition is not None:
            # the arm keeps one per pose: a redundant policy's inverse has taken it already
            u, s, vt = self._decomposition(here)
        else:
            u, s, vt = np.linalg.svd(self._driven_jacobian(here))
        k = len(s) - 1
        if not EXACT < s[k] < reach:
            return rates, 1.0
        step = dt * np.asarray(rates, dtype=float)
        after = here + step
        moved = self._driven_jacobian(after)
        driven_step = step if self._every_joint else step[self.driven]
        # the arm's own decomposition of the pose after the step: half numpy's cost
        beyond = natural_direction(moved, w, None if self._decomposition is None
                                   else self._decomposition(after))
        if beyond is None or float(beyond @ driven_step) >= 0.0:
            return rates, 1.0  # the step lands on the set, or carries on past it
        # the smallest singular value after the step, signed by this step's pairing
        crossed = float(u[:, k] @ moved @ vt[k])
        if crossed <= 0.0:
            if (not saturated and getattr(self.chain, 'bounded_task', False)
                    and abs(float(u[:, k] @ w)) < ARM_LEAVING_SHARE * float(np.linalg.norm(w))):
                # an arm's command with hardly a part along the lost direction, within the
                # limits: a passage, not a fold to turn back at (an exact line through a KR 6's
                # wrist singularity lost six steps to halving here, and a jog from an iiwa's
                # straight-up pose two steps in three)
                return rates, 1.0
            share = STOP_SHARE * s[k] / (s[k] - crossed)
        else:
            ahead = float(vt[k] * float(u[:, k] @ w) @ driven_step)
            along = abs(float(vt[k] @ driven_step)) / float(np.linalg.norm(driven_step))
            if ahead <= 0.0 or not (saturated or along >= TURNING):
                return rates, 1.0
            share = ahead / (ahead - float(beyond @ driven_step))
        return tuple(rate * share for rate in rates), share

    def _driven_jacobian(self, joints):
        jacobian = self.chain.task_jacobian(joints)
        return jacobian if self._every_joint else jacobian[:, self.driven]


def away_from_the_set(jacobian: Callable[[np.ndarray], np.ndarray], joints: Vector,
                      previous: Optional[np.ndarray] = None) -> Tuple[float, Optional[np.ndarray]]:
    """
    Return the smallest singular value and the unit joint direction that raises it fastest.

    The gradient of the smallest singular value, signed by its present pairing
    (``u^T J(q) v``, which is smooth where the value itself has a kink at the
    set), by central differences.  On the set both senses raise it: the one
    closer to ``previous`` is taken.

    :param jacobian: callable of the joints returning the Jacobian
    :param joints: the joints (rad)
    :param previous: the last direction taken, or None
    :returns: ``(smallest singular value, direction or None)``
    """
    here = np.asarray(joints, dtype=float)
    u, s, vt = np.linalg.svd(jacobian(here))
    k = len(s) - 1
    first, last = u[:, k], vt[k]
    gradient = np.empty(len(here))
    for j in range(len(here)):
        step = np.zeros(len(here))
        step[j] = DIFFERENCE
        gradient[j] = (first @ jacobian(here + step) @ last
                       - first @ jacobian(here - step) @ last) / (2.0 * DIFFERENCE)
    length = float(np.linalg.norm(gradient))
    if length < 1e-9:
        return float(s[k]), None
    direction = gradient / length
    if s[k] <= EXACT and previous is not None and float(direction @ previous) < 0.0:
        direction = -direction
    return float(s[k]), direction


def least_damping(matrix: np.ndarray, task_rates: Vector, caps: Sequence[float],
                  most: float) -> float:
    """
    Return the least damping that keeps the damped inverse within the rate limits.

    ``q_dot(lambda) = sum_i v_i c_i s_i / (s_i^2 + lambda^2)`` shrinks as
    ``lambda`` grows; the least ``lambda`` in ``[0, most]`` with every
    ``|q_dot_j| <= caps_j`` is found by bisection.

    :param matrix: the driven joints' Jacobian
    :param task_rates: the command
    :param caps: the driven joints' rate limits (rad/s)
    :param most: the largest damping allowed
    :returns: lambda, 0 when the exact inverse is within the limits
    """
    u, s, vt = np.linalg.svd(matrix)
    c = u.T[:len(s)] @ np.asarray(task_rates, dtype=float)
    limits = np.asarray(caps, dtype=float)
    rows = vt[:len(s)].T

    def within(damping):
        gain = inverse_factors(s, EXACT, damping) if damping > 0.0 else np.where(
            s > EXACT, 1.0 / np.maximum(s, EXACT), 0.0)
        return bool(np.all(np.abs(rows @ (gain * c)) <= limits))

    if within(0.0):
        return 0.0
    if not within(most):
        return most
    low, high = 0.0, most
    for _ in range(30):
        middle = 0.5 * (low + high)
        if within(middle):
            high = middle
        else:
            low = middle
    return high
