"""
The paper's figures as PNG files, drawn with matplotlib's object-oriented API.

Human-facing units: degrees and degrees per second on the axes, seconds for
time, the probe's unit for the tip.  Every rate plot draws the actuator
limit, every angle plot the singularity (theta = +-90 deg).

* Fig. 6, the desired output: the hand-rate command and the tip path.
* Figs. 7, 8, 10: per policy, hand rates, joint rates and joint angles
  against time.
* Figs. 9, 11: per policy, the tip's movement in 3-D against the ideal path.
* The Theta sweep: max ``|theta|`` and peak joint rate against Theta.
"""

import math

from matplotlib.figure import Figure
from matplotlib.ticker import SymmetricalLogLocator
import numpy as np

from wrist_singularity.core.geometry import great_circle_points
from wrist_singularity.core.kinematics import JOINT_NAMES

HAND_RATE_NAMES = ('p', 'q', 'r')
OFF_SCALE = 5.0
"""Joint-rate axes show up to this many times the limit; beyond, a log scale."""


def _save(figure, path):
    figure.tight_layout()
    figure.savefig(path, dpi=90)


def _tip_axes(axes, waypoints, probe_length, singular_point=True):
    ideal = great_circle_points(waypoints, probe_length)
    axes.plot(*ideal.T, color='0.6', linestyle='--', label='ideal path')
    points = np.array(waypoints, dtype=float)
    axes.scatter(*points.T, color='black', s=15, label='waypoints')
    if singular_point:
        axes.scatter([0], [0], [-probe_length], color='red', marker='x', s=60,
                     label='theta = 90 deg')
    axes.set_xlabel('x')
    axes.set_ylabel('y')
    axes.set_zlabel('z')


def desired_output_figure(desired, waypoints, probe_length, path):
    """
    Draw Fig. 6: the hand-rate command against time and the tip path.

    :param desired: the desired-output Trajectory
    :param waypoints: the path's waypoints
    :param probe_length: the probe length
    :param path: PNG file to write
    """
    figure = Figure(figsize=(11, 4.5))
    rates = figure.add_subplot(1, 2, 1)
    for column, name in enumerate(HAND_RATE_NAMES):
        rates.plot(desired.time, np.degrees(desired.hand_rate_cmd[:, column]), label=name)
    rates.set_xlabel('time (s)')
    rates.set_ylabel('hand rate (deg/s)')
    rates.set_title('(a) hand-rate command')
    rates.legend()
    rates.grid(True, alpha=0.3)
    tip = figure.add_subplot(1, 2, 2, projection='3d')
    _tip_axes(tip, waypoints, probe_length)
    tip.plot(*desired.tip.T, color='C0', label='tip')
    tip.set_title('(b) tip path in {F}')
    tip.legend(loc='upper left', fontsize='small')
    figure.suptitle('Fig. 6: desired output')
    _save(figure, path)


def run_figure(trajectory, max_joint_rate, path):
    """
    Draw one run's hand rates, joint rates and joint angles (Figs. 7, 8, 10).

    :param trajectory: the run's Trajectory
    :param max_joint_rate: the actuator limit (rad/s)
    :param path: PNG file to write
    """
    figure = Figure(figsize=(9, 9))
    hand, rates, angles = figure.subplots(3, 1, sharex=True)
    time = trajectory.time
    for column, name in enumerate(HAND_RATE_NAMES):
        hand.plot(time, np.degrees(trajectory.hand_rate_cmd[:, column]), linestyle=':',
                  color=f'C{column}', label=f'{name} commanded')
        hand.plot(time, np.degrees(trajectory.hand_rate_out[:, column]),
                  color=f'C{column}', label=f'{name} produced')
    hand.set_ylabel('hand rate (deg/s)')
    hand.legend(ncol=3, fontsize='small')
    limit = math.degrees(max_joint_rate)
    joint_rates = np.degrees(trajectory.joint_rate_cmd)
    for column, name in enumerate(JOINT_NAMES):
        rates.plot(time, joint_rates[:, column], label=name)
    for sign in (1, -1):
        rates.axhline(sign * limit, color='red', linestyle='--', linewidth=1)
    if np.max(np.abs(joint_rates)) > OFF_SCALE * limit:
        rates.set_yscale('symlog', linthresh=OFF_SCALE * limit)
        rates.yaxis.set_major_locator(SymmetricalLogLocator(base=1000.0,
                                                            linthresh=OFF_SCALE * limit))
    rates.set_ylabel('joint rate (deg/s)')
    rates.legend(ncol=4, fontsize='small', title=f'limit +-{limit:.0f} deg/s (red)')
    angle_values = np.degrees(np.unwrap(trajectory.joints, axis=0))
    for column, name in enumerate(JOINT_NAMES):
        angles.plot(time, angle_values[:, column], label=name)
    for sign in (1, -1):
        angles.axhline(sign * 90.0, color='red', linestyle='--', linewidth=1)
    angles.set_ylabel('joint angle, unwrapped (deg)')
    angles.set_xlabel('time (s)')
    angles.legend(ncol=4, fontsize='small', title='singularity theta = +-90 deg (red)')
    for axes in (hand, rates, angles):
        axes.grid(True, alpha=0.3)
    figure.suptitle(f'policy {trajectory.policy}: rates and angles')
    _save(figure, path)


def tip_figure(trajectories, waypoints, probe_length, path):
    """
    Draw the tip's movement in 3-D for each run (Figs. 9, 11).

    :param trajectories: list of Trajectory
    :param waypoints: the path's waypoints
    :param probe_length: the probe length
    :param path: PNG file to write
    """
    figure = Figure(figsize=(5 * len(trajectories), 5))
    for index, trajectory in enumerate(trajectories):
        axes = figure.add_subplot(1, len(trajectories), index + 1, projection='3d')
        _tip_axes(axes, waypoints, probe_length)
        axes.plot(*trajectory.tip.T, color='C0', label='tip')
        axes.set_title(trajectory.policy)
        axes.legend(loc='upper left', fontsize='small')
    figure.suptitle('tip movement in {F}')
    _save(figure, path)


def sweep_figure(rows, max_joint_rate, path):
    """
    Draw the Theta sweep: max ``|theta|`` and peak joint rate against Theta.

    :param rows: list of dicts with ``redundancy_rate_deg``,
        ``max_abs_theta_deg``, ``peak_joint_rate_deg``
    :param max_joint_rate: the actuator limit (rad/s)
    :param path: PNG file to write
    """
    theta_rate = [row['redundancy_rate_deg'] for row in rows]
    figure = Figure(figsize=(8, 6.5))
    angle, rate = figure.subplots(2, 1, sharex=True)
    angle.plot(theta_rate, [row['max_abs_theta_deg'] for row in rows], marker='o')
    angle.axhline(90.0, color='red', linestyle='--', linewidth=1, label='singularity')
    angle.axhline(45.0, color='0.5', linestyle=':', linewidth=1, label="paper's 45 deg")
    angle.set_ylabel('max |theta| (deg)')
    angle.legend(fontsize='small')
    rate.plot(theta_rate, [row['peak_joint_rate_deg'] for row in rows], marker='o')
    rate.axhline(math.degrees(max_joint_rate), color='red', linestyle='--', linewidth=1,
                 label='actuator limit')
    rate.set_ylabel('peak joint rate (deg/s)')
    rate.set_xlabel('Theta, the fourth joint rate of eq. 7 (deg/s)')
    rate.legend(fontsize='small')
    for axes in (angle, rate):
        axes.grid(True, alpha=0.3)
    figure.suptitle('redundant policy: Theta sweep on the paper path')
    _save(figure, path)
