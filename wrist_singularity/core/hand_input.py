"""
The commanded hand rates, as the controller holds them between steps.

A command arrives as an angular velocity in one of two frames and one of two
units (``docs/conventions.md``):

* frame: the hand frame {H} (``(p, q, r)``, the package's own), or the
  forearm (base) frame {F}, the frame of ``tip_pose``, in which teleop
  devices and MoveIt Servo usually speak; a base-frame command is turned
  into the hand frame with the orientation measured at each step,
  ``w_H = R^T w_F`` (:meth:`~wrist_singularity.core.wrist.Wrist.rotation`);
* units: rad/s, or unitless, each component in ``[-1, 1]`` and multiplied by
  a scale (rad/s at full deflection), as a joystick gives them.

A command is fresh for ``timeout`` seconds from its stamp (or from its
arrival, for an unstamped command, a stamp of zero, or a stamp ahead of the
node's clock within the tolerance: a command never outlives the stream by
more than ``timeout``); a stale command,
and a command smaller than the deadband, count as zero.  Stamps are judged
by :class:`~wrist_singularity.core.timing.StampCheck`.  Times are integer
nanoseconds.
"""

from typing import NamedTuple, Optional, Tuple

from wrist_singularity.core.arm import Arm
from wrist_singularity.core.geometry import norm, Vector
from wrist_singularity.core.timing import Freshness, StampCheck
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist

HAND, BASE = 'hand', 'base'
"""The frames a command may be given in."""

SPEED_UNITS, UNITLESS = 'speed_units', 'unitless'
"""The units a command may be given in: rad/s, or a fraction of a scale."""

LEAD_WARNING_NS = 50_000_000
"""A command stamped further ahead of the node's clock than this (50 ms) is warned of: the
clocks of its writer and of the controller disagree."""

NO_RATES = (0.0, 0.0, 0.0)
"""Hand rates of zero: what a stale command, or one within the deadband, becomes."""


class Taken(NamedTuple):
    """
    What became of one command.

    :param used: whether it is now the command in force
    :param problem: a sentence to warn with, or None
    """

    used: bool
    problem: Optional[str]


class HandInput:
    """
    The latest hand-rate command, its frame, units and freshness.

    :param timeout: seconds a command stays fresh
    :param deadband: commands smaller than this (rad/s, after scaling) count as zero
    :param units: :data:`SPEED_UNITS` or :data:`UNITLESS`
    :param unitless_scale: rad/s of a unitless component of 1
    :param wrist: the wrist's geometry, for a base-frame command
    """

    none = NO_RATES
    """The command of a robot held still."""

    def __init__(self, timeout: float, deadband: float = 0.0, units: str = SPEED_UNITS,
                 unitless_scale: float = 1.0, wrist: Wrist = PAPER_WRIST):
        self.wrist = wrist
        self.freshness = Freshness(timeout)
        """When the command in force arrived, and whether it is still fresh."""
        self.stamps = StampCheck(timeout, 'hand_rates')
        self._deadband = deadband
        self.units = units
        self.unitless_scale = unitless_scale
        self.forget()

    @property
    def timeout(self) -> float:
        """Return the seconds a command stays fresh."""
        return self.freshness.timeout

    @timeout.setter
    def timeout(self, seconds: float) -> None:
        self.freshness.timeout = seconds
        self.stamps.max_age = seconds

    @property
    def deadband(self) -> float:
        """Return the magnitude (rad/s) below which a command counts as zero."""
        return self._deadband

    @deadband.setter
    def deadband(self, magnitude: float) -> None:
        self._deadband = magnitude
        self._within_deadband = norm(self.rates) < magnitude

    def forget(self) -> None:
        """Drop the command in force (a clock jump, a pause): the wrist waits for a new one."""
        self.rates = self.none
        self._within_deadband = True
        self.frame = HAND
        self.freshness.forget()
        self.stamps.forget()

    def take(self, rates: Vector, frame: str, monotonic_ns: int, node_ns: int,
             stamp_ns: Optional[int] = None) -> Taken:
        """
        Take a command that has just arrived.

        :param rates: the angular velocity's components, finite, in ``units``
        :param frame: :data:`HAND` or :data:`BASE`
        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :param stamp_ns: the command's stamp on the node's clock, or None if unstamped
        :returns: a :class:`Taken`; a refused command leaves the one in force alone
        """
        rates = tuple(float(rate) for rate in rates)
        if self.units == UNITLESS:
            if max(map(abs, rates)) > 1.0:
                return Taken(False, f'unitless hand rates {[round(rate, 6) for rate in rates]} '
                                    'lie outside [-1, 1]: ignored')
            rates = self.from_unitless(rates)
        problem, age_ns = None, 0
        if stamp_ns is not None:
            time_ns, problem = self.stamps.judge(stamp_ns, node_ns)
            if time_ns is None:
                return Taken(False, problem)
            age_ns = node_ns - time_ns
            if age_ns < 0:  # ahead within the tolerance: fresh from its arrival, not its stamp
                if -age_ns > LEAD_WARNING_NS and problem is None:
                    problem = (f'hand_rates stamped {-age_ns * 1e-9:.3g} s ahead of this '
                               "node's clock: taken as arriving now (are the clocks in step?)")
                age_ns = 0
        self.rates, self.frame = rates, frame
        # a turn keeps the magnitude, so a base-frame command is judged here once, not each step
        self._within_deadband = norm(rates) < self._deadband
        self.freshness.arrived(monotonic_ns - age_ns, node_ns - age_ns)
        return Taken(True, problem)

    def from_unitless(self, rates: Vector) -> Tuple[float, ...]:
        """
        Return a unitless command in rad/s.

        :param rates: components in ``[-1, 1]``
        :returns: each times :attr:`unitless_scale`
        """
        return tuple(rate * self.unitless_scale for rate in rates)

    def current(self, joints: Vector, monotonic_ns: int, node_ns: int) -> Optional[Vector]:
        """
        Return the command in force as hand rates, or None when it is stale.

        :param joints: the measured joints (rad), for a base-frame command
        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :returns: ``(p, q, r)`` in {H} (rad/s), zero within the deadband; None
            when no command is fresh
        """
        if not self.freshness.fresh(monotonic_ns, node_ns):
            return None
        if self._within_deadband:
            return NO_RATES
        if self.frame == BASE:
            return self.wrist.rotation(joints).T @ self.rates
        return self.rates


class TwistInput(HandInput):
    """
    The latest twist of an arm's tip: ``(vx, vy, vz, wx, wy, wz)``, m/s then rad/s.

    A command names its frame: :data:`BASE` (the base link's; an unstamped
    ``Twist``), or any link of the chain (a ``TwistStamped``'s ``frame_id``), whose
    components are turned into the base frame with the pose measured at each
    step, as MoveIt Servo does.  Unitless, the linear components are times
    ``unitless_linear_scale`` (m/s) and the angular ones times ``unitless_scale``
    (rad/s), as Servo's ``scale.linear`` and ``scale.rotational``.

    :param timeout: seconds a command stays fresh
    :param deadband: commands smaller than this (the twist's norm) count as zero
    :param units: :data:`SPEED_UNITS` or :data:`UNITLESS`
    :param unitless_scale: rad/s of a unitless angular component of 1
    :param arm: the :class:`~wrist_singularity.core.arm.Arm`
    :param unitless_linear_scale: m/s of a unitless linear component of 1
    """

    def __init__(self, timeout: float, deadband: float = 0.0, units: str = SPEED_UNITS,
                 unitless_scale: float = 1.0, arm: Optional[Arm] = None,
                 unitless_linear_scale: float = 1.0):
        self.unitless_linear_scale = unitless_linear_scale
        self.none = (0.0,) * (6 if arm is None else arm.task_size)
        """No command: the task's components at zero."""
        super().__init__(timeout, deadband, units, unitless_scale)
        self.wrist = arm

    def from_unitless(self, rates: Vector) -> Tuple[float, ...]:
        """
        Return a unitless twist in m/s and rad/s.

        :param rates: six components in ``[-1, 1]``
        :returns: the linear ones times ``unitless_linear_scale``, the angular ones times
            ``unitless_scale``
        """
        return (tuple(rate * self.unitless_linear_scale for rate in rates[:3])
                + tuple(rate * self.unitless_scale for rate in rates[3:]))

    def current(self, joints: Vector, monotonic_ns: int, node_ns: int) -> Optional[Vector]:
        """
        Return the command in force in the base frame, or None when it is stale.

        :param joints: the measured chain joints, for a command in another link's frame
        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :returns: the task's components of the twist (the twist itself, less the rotations
            about the arm's free axes: :meth:`~wrist_singularity.core.arm.Arm.task_rates`),
            zero within the deadband; None when no command is fresh
        """
        if not self.freshness.fresh(monotonic_ns, node_ns):
            return None
        if self._within_deadband:
            return self.none
        twist = self.rates
        if self.frame != BASE and self.frame != self.wrist.base_link:
            rotation = self.wrist.link_rotation(joints, self.frame)
            twist = (rotation @ self.rates[:3]).tolist() + (rotation @ self.rates[3:]).tolist()
        return self.wrist.task_rates(joints, twist) if self.wrist.free_axes else twist
