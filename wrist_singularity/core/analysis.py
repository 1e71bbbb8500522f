"""
Figures of merit of one run, the same for a simulated and a recorded run.

Conventions: times in s, angles in rad and rates in rad/s inside; the
:class:`Summary` also carries degrees for human-facing tables.  A run starts
at the last sample before the tip first moves; it arrives when the tip first
comes within ``tolerance`` (rad, seen from the wrist centre) of the last
waypoint.  The nominal duration is the path's total arc divided by the hand
rate (6 s on the paper's path).  The ideal path is the chain of great-circle
arcs between the waypoints.
"""

from dataclasses import asdict, dataclass
import math
from typing import Optional, Sequence

import numpy as np

from wrist_singularity.core.geometry import (arc_angle, ArcChain, chain_angle, distance_to_arcs,
                                             normalize, Vector)
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.simulation import Trajectory
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist

ARRIVAL_TOLERANCE = 2e-3
"""Angle (rad) from the last waypoint that counts as arrived (0.012 on the paper's probe)."""

START_ANGLE = 1e-9
"""Angle (rad) the tip must move for the run to have started."""

LIMIT_SLACK = 1e-9
"""Rates within this (rad/s) of the limit do not count as exceeding it."""


@dataclass
class Summary:
    """
    The comparison table's row for one run.

    :param policy: policy name
    :param arrival_time: from start of motion to arrival (s), or None
    :param delay: arrival time minus the nominal duration (s), or None
    :param peak_joint_rate_deg: largest commanded joint rate (deg/s)
    :param peak_joint: the joint that had it
    :param max_abs_theta_deg: largest ``|theta|`` (deg)
    :param min_cos_theta: smallest ``|margin|`` (``cos(theta)`` on the paper's wrist,
        :meth:`~wrist_singularity.core.wrist.Wrist.margin`)
    :param final_tip_error: distance of the last tip from the last waypoint
    :param max_path_error: largest distance of the tip from the ideal path
    :param limit_exceeded: a commanded joint rate beyond ``max_joint_rate``
    """

    policy: str
    arrival_time: float
    delay: float
    peak_joint_rate_deg: float
    peak_joint: str
    max_abs_theta_deg: float
    min_cos_theta: float
    final_tip_error: float
    max_path_error: float
    limit_exceeded: bool

    def as_dict(self) -> dict:
        """
        Return the row as a plain dict.

        :returns: field name to value
        """
        return asdict(self)


def first_commanded(hand_rate_cmd: Sequence[Vector]) -> Optional[int]:
    """
    Return the first row in which a hand rate is commanded.

    :param hand_rate_cmd: the commanded hand rates, one row per sample
    :returns: the row's index, or None when none is commanded
    """
    commanded = np.flatnonzero(np.any(np.asarray(hand_rate_cmd) != 0.0, axis=1))
    return int(commanded[0]) if len(commanded) else None


def nominal_duration(waypoints: Sequence[Vector], hand_rate: float) -> float:
    """
    Return the time the path takes at the commanded hand rate.

    :param waypoints: tip positions in {F}
    :param hand_rate: hand angular speed (rad/s)
    :returns: duration (s)
    """
    return chain_angle(waypoints) / hand_rate


def path_error(tip: Vector, waypoints: Sequence[Vector]) -> float:
    """
    Return the tip's angular distance from the chain of great-circle arcs.

    :param tip: tip position in {F}
    :param waypoints: tip positions in {F}
    :returns: angle (rad)
    """
    return distance_to_arcs(tip, waypoints)


def summarize(trajectory: Trajectory, waypoints: Sequence[Vector], hand_rate: float,
              probe_length: float, max_joint_rate: float,
              tolerance: float = ARRIVAL_TOLERANCE, wrist: Wrist = PAPER_WRIST) -> Summary:
    """
    Return the figures of merit of a run.

    :param trajectory: a :class:`wrist_singularity.core.simulation.Trajectory`
    :param waypoints: the path's tip positions in {F}
    :param hand_rate: the commanded hand angular speed (rad/s)
    :param probe_length: the probe length, to turn angles into distances
    :param max_joint_rate: the actuator limit (rad/s)
    :param tolerance: arrival angle (rad)
    :param wrist: the wrist's geometry, for its margin
    :returns: a :class:`Summary`
    """
    waypoints = [np.asarray(w, dtype=float) for w in waypoints]
    rates = np.abs(trajectory.joint_rate_cmd)
    commanded = first_commanded(trajectory.hand_rate_cmd)
    if commanded is not None:
        # from the first hand rate commanded: a wrist that cannot move at once is late
        start = trajectory.time[commanded]
    else:
        moved = [k for k, tip in enumerate(trajectory.tip)
                 if arc_angle(tip, trajectory.tip[0]) > START_ANGLE]
        start = trajectory.time[moved[0] - 1] if moved else trajectory.time[0]
    arrived = [k for k, tip in enumerate(trajectory.tip)
               if trajectory.time[k] >= start and arc_angle(tip, waypoints[-1]) <= tolerance]
    arrival = float(trajectory.time[arrived[0]] - start) if arrived else None
    delay = arrival - nominal_duration(waypoints, hand_rate) if arrived else None
    peak_row, peak_column = np.unravel_index(int(np.argmax(rates)), rates.shape)
    peak = float(rates[peak_row, peak_column])
    theta = trajectory.joints[:, 1]
    return Summary(
        policy=trajectory.policy,
        arrival_time=arrival,
        delay=delay,
        peak_joint_rate_deg=math.degrees(peak),
        peak_joint=JOINT_NAMES[peak_column],
        max_abs_theta_deg=math.degrees(float(np.max(np.abs(theta)))),
        min_cos_theta=float(np.min(np.abs([wrist.margin(q) for q in trajectory.joints]))),
        final_tip_error=float(np.linalg.norm(trajectory.tip[-1]
                                             - probe_length * normalize(waypoints[-1]))),
        max_path_error=probe_length * max(map(ArcChain(waypoints).distance, trajectory.tip)),
        limit_exceeded=bool(peak > max_joint_rate + LIMIT_SLACK),
    )
