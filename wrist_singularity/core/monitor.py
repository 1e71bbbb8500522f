"""
What the nodes report once a second, kept without ROS.

A :class:`Report` is a level, a sentence and named values; the nodes turn
it into a ``diagnostic_msgs/DiagnosticStatus`` (``nodes/conversions.py``).
The levels are the numbers that message uses.

* :class:`ControlMonitor`: the controller's side: the singularity level with
  hysteresis (:mod:`~wrist_singularity.core.status`), the slow-down, the
  peak joint rate against the limit, a joint at its position stop, and
  ``hand_rate_error``, the largest ``|s w - J q_dot|`` (rad/s): how far the
  hand's turn leaves the commanded direction; and ``orientation_deviation``, the
  largest angle of an arm's tool from the commanded orientation (rad) under the
  ``tolerance`` policy.
* :class:`PathMonitor`: the command node's side: the tip's angle from the
  path, the time since the start against the nominal time.

Units: rad, rad/s, s.
"""

from dataclasses import dataclass, field
import math
from typing import List, NamedTuple, Optional, Sequence

import numpy as np

from wrist_singularity.core.analysis import nominal_duration
from wrist_singularity.core.geometry import ArcChain, normalize, Vector
from wrist_singularity.core.policies import PolicyStep, RateLimit
from wrist_singularity.core.status import (APPROACHING, AT_SINGULARITY, OK, SingularityStatus,
                                           THRESHOLDS)
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist

LEVEL_OK, LEVEL_WARN, LEVEL_ERROR, LEVEL_STALE = 0, 1, 2, 3
"""Report levels, the numbers of ``diagnostic_msgs/DiagnosticStatus``."""

SINGULARITY_LEVEL = {OK: LEVEL_OK, APPROACHING: LEVEL_WARN, AT_SINGULARITY: LEVEL_WARN}
"""A controlled passage is a warning; ERROR is kept for what needs a person."""
SINGULARITY_MESSAGE = {OK: 'clear of the singularity',
                       APPROACHING: 'approaching the singularity',
                       AT_SINGULARITY: 'at the singularity'}
LEVEL_ORDER = (OK, APPROACHING, AT_SINGULARITY)


class Report(NamedTuple):
    """
    One status report.

    :param level: one of ``LEVEL_OK``, ``LEVEL_WARN``, ``LEVEL_ERROR``, ``LEVEL_STALE``
    :param message: one sentence for an operator
    :param values: named values, in the order they are reported
    """

    level: int
    message: str
    values: dict


class LogLine(NamedTuple):
    """
    A line for the node's log.

    :param severity: ``'info'``, ``'warning'`` or ``'error'``
    :param text: the line
    :param kind: for a line of which many alike may come (bad inputs), a short name of its
        kind: the node logs one of a kind at most every few seconds; '' for a line logged
        each time
    """

    severity: str
    text: str
    kind: str = ''


RATE_TOLERANCE = 1e-9
"""Relative excess over a rate limit that counts as rounding, not as a rate beyond it."""

BEYOND_REACH = ('the command points beyond the reach (the arm is stretched): stopped while '
                'most of it does, else that part dropped')
"""What the controller says while a part of the command lies out of the arm's reach."""

REACH_CLEAR_TIME = 0.5
"""Time (s) the command must stay within the reach before the controller says it is again."""


@dataclass
class ControlMonitor:
    """
    The controller's report: what happened in each period, and the running status.

    :param status: the singularity level with hysteresis, the delay and the
        limiting joint, kept across periods
    :param wrist: the wrist's geometry, for its margin
    """

    status: SingularityStatus = field(default_factory=SingularityStatus)
    wrist: Wrist = PAPER_WRIST

    def __post_init__(self):
        self.joint_at_stop = ''
        self.was_beyond_reach = False
        self.within_reach_for = 0.0
        self.names = tuple(self.wrist.joint_names)
        self.status.thresholds = getattr(self.wrist, 'status_thresholds', THRESHOLDS)
        self.start_period()

    def start_period(self) -> None:
        """Forget the period's peaks and start a new one."""
        self.peak_rate = 0.0
        self.peak_joint = self.names[0]
        # floats, not an array: record updates them on every control step
        self.peak_rates = [0.0] * len(self.names)
        self.min_scale = 1.0
        self.min_margin: Optional[float] = None
        self.worst_level = self.status.level
        self.stopped_joint = ''
        self.hand_rate_error = 0.0
        self.peak_deviation = 0.0
        self.beyond_reach = False

    def restart(self) -> None:
        """Start the singularity status again, as for a new policy."""
        self.status = SingularityStatus(thresholds=self.status.thresholds)

    def record(self, joints: Vector, rates: Vector, step: PolicyStep, hand_rates: Vector,
               dt: float) -> List[LogLine]:
        """
        Take one control step into account.

        :param joints: the measured joints (rad)
        :param rates: the joint rates commanded (rad/s)
        :param step: the policy's step, for its scale and stopped joint
        :param hand_rates: the commanded hand rates (rad/s)
        :param dt: the step's length (s)
        :returns: what to log: each change of level and of the joint at its stop, once
        """
        lines = []
        produced = self.wrist.hand_rates(joints, rates)
        scale = step.scale
        # plain floats: this runs on every control step
        error = math.sqrt(sum((scale * float(w) - float(p)) ** 2
                              for w, p in zip(hand_rates, produced)))
        self.hand_rate_error = max(self.hand_rate_error, error)
        if step.deviation > self.peak_deviation:
            self.peak_deviation = step.deviation
        if step.beyond_reach:
            if not self.was_beyond_reach:
                lines.append(LogLine('warning', BEYOND_REACH))
            self.was_beyond_reach, self.within_reach_for = True, 0.0
        elif self.was_beyond_reach:
            # said once the command has been within reach for a while: jogging along an edge
            # of the reach, the flag came and went ten times a second, and each change was logged
            self.within_reach_for += dt
            if self.within_reach_for >= REACH_CLEAR_TIME:
                self.was_beyond_reach = False
                lines.append(LogLine('info', 'the command is within reach again'))
        self.beyond_reach = self.beyond_reach or step.beyond_reach
        if step.stopped_joint != self.joint_at_stop:
            if step.stopped_joint:
                lines.append(LogLine('warning',
                                     f'{step.stopped_joint} at its position limit: slowing down'))
            else:
                lines.append(LogLine('info', f'{self.joint_at_stop} clear of its position limit'))
            self.joint_at_stop = step.stopped_joint
        self.stopped_joint = step.stopped_joint or self.stopped_joint
        margin = self.wrist.margin(joints)
        magnitudes = [abs(float(rate)) for rate in rates]
        peaks = self.peak_rates
        for index, magnitude in enumerate(magnitudes):
            if magnitude > peaks[index]:
                peaks[index] = magnitude
        peak_index = magnitudes.index(max(magnitudes))
        if magnitudes[peak_index] >= self.peak_rate:
            self.peak_rate = magnitudes[peak_index]
            self.peak_joint = self.names[peak_index]
        self.min_scale = min(self.min_scale, step.scale)
        self.min_margin = margin if self.min_margin is None else min(self.min_margin, margin)
        change = self.status.update(abs(margin), step.scale, dt, self.names[peak_index])
        if LEVEL_ORDER.index(self.status.level) > LEVEL_ORDER.index(self.worst_level):
            self.worst_level = self.status.level
        if change:
            lines.append(LogLine('info' if change == OK else 'warning',
                                 f'singularity status: {change} '
                                 f'({self.wrist.margin_name} = {margin:.3g})'))
        return lines

    def report(self, policy: str, max_joint_rate: RateLimit,
               lost_states: Optional[str] = None, paused: bool = False) -> Report:
        """
        Return the period's report.

        The level is the worst singularity level of the period (OK clear,
        WARN approaching or at the singularity: a passage the policy
        controls), or ERROR for what needs a person: a commanded rate beyond
        the limit, lost joint states, a second writer; STALE before the
        first joint state; OK while paused, which is asked for.

        :param policy: the policy's name
        :param max_joint_rate: the rate limit each joint's peak is judged
            against (rad/s): one for all, or a sequence of one per joint
        :param lost_states: why joint states count as lost, or None while they arrive
        :param paused: whether the controller is paused and commanding zero
        :returns: a :class:`Report`
        """
        peaks = np.array(self.peak_rates)
        limits = np.broadcast_to(np.asarray(max_joint_rate, dtype=float), peaks.shape)
        if lost_states:
            level, message = LEVEL_ERROR, lost_states
        elif paused:
            level, message = LEVEL_OK, 'paused: commanding zero until ~/pause false'
        elif self.min_margin is None:
            level, message = LEVEL_STALE, 'no joint states'
        elif np.any(peaks > limits * (1.0 + RATE_TOLERANCE)):
            beyond = int(np.argmax(peaks / limits))
            level = LEVEL_ERROR
            message = (f'{self.names[beyond]} commanded at '
                       f'{math.degrees(peaks[beyond]):.0f} deg/s, beyond its limit '
                       f'of {math.degrees(limits[beyond]):.0f} deg/s')
        else:
            level = SINGULARITY_LEVEL[self.worst_level]
            message = SINGULARITY_MESSAGE[self.worst_level]
            if self.stopped_joint:
                message += (f', hand slowed to {self.min_scale:.3g} by '
                            f"{self.stopped_joint}'s position limit")
            elif self.min_scale < 1.0:
                message += (f', hand slowed to {self.min_scale:.3g} by '
                            f'{self.status.limiting_joint}')
            if self.beyond_reach:
                message += f', {BEYOND_REACH}'
        values = {
            'policy': policy,
            'paused': paused,
            'singularity_status': self.status.level,
            'scale_factor': self.min_scale,
            'singularity_margin': self.min_margin,
            'accumulated_delay': self.status.delay,
            'limiting_joint': self.status.limiting_joint,
            'position_limited_joint': self.stopped_joint,
            'hand_rate_error': self.hand_rate_error,
            'orientation_deviation': self.peak_deviation,
            'beyond_reach': self.beyond_reach,
            'peak_joint_rate': self.peak_rate,
            'peak_joint': self.peak_joint,
            'max_joint_rate': float(np.max(limits)),
        }
        values.update(self.wrist.report_values() if hasattr(self.wrist, 'report_values')
                      else {'wrist_axes': self.wrist.axes})
        return Report(level, message, values)


class PathMonitor:
    """
    The command node's report: how far the tip is from the path, and how late.

    Times are the tip poses' stamps, in integer nanoseconds.
    """

    def __init__(self):
        self.chain: Sequence[Vector] = ()
        self.nominal = 0.0
        self.run_path_error = 0.0
        self._started_ns: Optional[int] = None
        self._arcs: Optional[ArcChain] = None
        self.elapsed = 0.0
        self.period_path_error: Optional[float] = None

    def start(self, tip: Vector, directions: Sequence[Vector], hand_rate: float) -> None:
        """
        Start measuring a run from the tip along the waypoints still ahead.

        :param tip: the measured tip in {F}
        :param directions: the waypoints ahead, first to last
        :param hand_rate: the commanded hand rate (rad/s)
        """
        self.chain = [normalize(tip)] + [normalize(d) for d in directions]
        self._arcs = ArcChain(self.chain)
        self.nominal = nominal_duration(self.chain, hand_rate)
        self.run_path_error = 0.0
        self._started_ns = None

    def measure(self, tip: Vector, stamp_ns: int) -> None:
        """
        Take one tip pose into account.

        :param tip: the measured tip in {F}
        :param stamp_ns: the pose's stamp (ns)
        """
        if self._started_ns is None:
            self._started_ns = stamp_ns
        self.elapsed = (stamp_ns - self._started_ns) * 1e-9
        if len(self.chain) > 1:
            error = self._arcs.distance(tip)
            self.period_path_error = max(error, self.period_path_error or 0.0)
            self.run_path_error = max(error, self.run_path_error)

    def report(self, state: str, target: int, running: bool, max_path_error: float) -> Report:
        """
        Return the period's report and start a new period.

        :param state: what the node is doing, one phrase
        :param target: the waypoint it heads for
        :param running: whether the path is being followed
        :param max_path_error: the path error (rad) above which the level is WARN
        :returns: a :class:`Report`
        """
        level, message = LEVEL_OK, state
        error = self.period_path_error
        if error is not None and error > max_path_error:
            level = LEVEL_WARN
            message += f', tip {error:.3g} rad off the path'
        values = {'path_error': error, 'path_error_since_start': self.run_path_error,
                  'elapsed': self.elapsed, 'nominal_duration': self.nominal,
                  'waypoint': target, 'running': running}
        self.period_path_error = None
        return Report(level, message, values)
