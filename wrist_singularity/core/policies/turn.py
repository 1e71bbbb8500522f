"""
A 6-joint arm's turn off its wrist singularity under ``max_joint_accel``, braked in time.

Jogged in the direction a 6-joint arm's wrist lost, the two aligned wrist joints spin
against each other until the third is square to that direction.  The answer, planned at
the full rate limits, spins them until the turn is done; the acceleration limit then takes
``r^2 / (2 a)`` more of the turn to stop them, and the turn overshoots.  :class:`BrakedTurn`
brakes it at the step where the time-scaled inverse would turn it back at its stopping
distance.  Conventions as in :mod:`~wrist_singularity.core.policies.settings`.
"""

import math
from typing import Optional

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.singular import mostly_lost, natural_direction, SAME_COMMAND

NEAR_THE_SET = 0.02
"""A jog that begins at rest with the arm's smallest singular value below this is a turn off
the set (tolerance's crossing band, :data:`~wrist_singularity.core.policies.tolerance.
CROSSING_BAND`)."""


class BrakedTurn:
    """
    Mixin of an arm policy: under ``max_joint_accel`` its turn off the set is braked in time.

    The policy hands its rates to :meth:`_turn_braked` before it limits them.  A turn is
    braked where it began at rest within :data:`NEAR_THE_SET`, with the command at least 90 %
    along its lost directions (a jog in the direction lost out of a singular start or one
    near it), for the same command, until it has been braked to a stop; and, where
    :attr:`brakes_in_band` says so, anywhere within :data:`NEAR_THE_SET` (a passage near the
    set).  It uses the policy's ``chain`` (an arm: ``margin``, ``decomposition``,
    ``task_jacobian``, ``task_size``) and its ``limits``.
    """

    brakes_in_band = False
    """Whether a turn within :data:`NEAR_THE_SET` that did not begin at rest is braked too."""

    _from_rest: Optional[np.ndarray] = None
    """The command for which the arm began at rest near the set, while its turn goes on."""

    def reset(self) -> None:
        """Start again from rest: no turn goes on."""
        super().reset()
        self._from_rest = None

    def _passing_through(self) -> bool:
        """Say whether the policy keeps a passage through the set, which is not braked."""
        return False

    def _turn_braked(self, joints: np.ndarray, rates: Vector, twist: Vector,
                     dt: float) -> Vector:
        """
        Return the step's rates, under ``max_joint_accel`` on an arm with its turn braked.

        :param joints: the measured joints (rad)
        :param rates: the policy's rates for the step (rad/s)
        :param twist: the command
        :param dt: the control period (s)
        :returns: the rates, braked along the near-null direction where the turn overshoots
        """
        if (self.limits.acceleration.max_accel <= 0.0
                or getattr(self.chain, 'kind', 'wrist') != 'arm'):
            return rates
        self._note_a_start_from_rest(joints, twist)
        return self._turn_braked_in_time(joints, rates, twist, dt)

    def _note_a_start_from_rest(self, joints: np.ndarray, twist: Vector) -> None:
        # a jog from rest near the set, or on it, in the direction lost: no passage (the arm
        # did not enter the band), but a turn off the set, for this command
        command = np.asarray(twist, dtype=float)
        if not any(command.tolist()):
            self._from_rest = None
        elif self.chain.margin(joints) < NEAR_THE_SET and not any(self.limits.previous):
            u, values, _ = self.chain.decomposition(joints)
            if mostly_lost(u.T[:len(values)] @ command, values < NEAR_THE_SET, command):
                self._from_rest = command
        elif self._from_rest is not None and (
                float(np.linalg.norm(command - self._from_rest))
                > SAME_COMMAND * float(np.linalg.norm(command))):
            self._from_rest = None  # another command: another turn

    def _turn_braked_in_time(self, joints: np.ndarray, rates: Vector, twist: Vector,
                             dt: float) -> np.ndarray:
        """
        Return the rates, the turn along the near-null direction braked where it would overshoot.

        On a square Jacobian, where the turn is one :class:`BrakedTurn` brakes: the
        joints turning along the near-null direction need ``r^2 / (2 a)`` of that
        direction to stop from their rate ``r``, ``a`` the acceleration that direction
        can take.  Where the time-scaled inverse, there, would turn them back, they are
        braked now.  From a KR 6's all-zero pose the answer of ``tolerance``, planned at
        the full rate limits, wanted the spin until the turn was done, and the limit then
        took a further 1.1 rad to stop it: A4 went on to 2.4 rad against the 1.4 rad the
        turn needs, and the jog was made at 74 % at the end of its second.  A UR5e-class
        wrist's turn goes on past the band, where it overshot as well: 4 of 12 random
        lost jogs ended at 82-87 % of the command.  Braked past the band on a passage
        instead, the near misses' tips went 0.8-15.6 mm off their lines.
        """
        rates = np.asarray(rates, dtype=float)
        if self._passing_through() or (self._from_rest is None and not (
                self.brakes_in_band and self.chain.margin(joints) < NEAR_THE_SET)):
            return rates
        if len(rates) != self.chain.task_size:
            return rates  # a null space of its own: no turn of two aligned joints to brake
        # the arm's own decomposition, kept for the pose: the margin and the crossing read it
        turn = self.chain.decomposition(joints)[2][-1]
        rate = float(np.asarray(self.limits.previous, dtype=float) @ turn)
        if rate == 0.0:
            return rates
        # the fastest change of the rate along the turn with no joint over the limit
        change = self.limits.acceleration.max_accel / float(np.max(np.abs(turn)))
        stopping = rate * rate / (2.0 * change) + abs(rate) * dt
        ahead = joints + math.copysign(stopping, rate) * turn
        decomposition = self.chain.decomposition(ahead)
        onward = natural_direction(self.chain.task_jacobian(ahead),
                                   np.asarray(twist, dtype=float), decomposition)
        if onward is None:
            return rates
        turn_there = decomposition[2][-1]
        if float(onward @ turn_there) * float(turn_there @ turn) * rate >= 0.0:
            return rates
        braked = rate - math.copysign(min(abs(rate), change * dt), rate)
        if braked == 0.0:
            self._from_rest = None
        wanted = float(rates @ turn)
        if abs(wanted) <= abs(braked) and wanted * rate >= 0.0:
            return rates
        return rates + (braked - wanted) * turn
