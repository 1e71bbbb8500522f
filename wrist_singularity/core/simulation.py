"""
ROS-free run of the whole loop: path follower, policy, wrist model.

It reproduces the nodes' data flow step by step, so its results are the
reference the ROS run is tested against.  At step ``k``:

1. the plant publishes joints ``x_k`` and tip ``t_k``;
2. the controller computes rates ``u_k`` from ``x_k`` and the latest hand
   rates, which the command node computed from ``t_{k-1}``;
3. the command node computes new hand rates from ``t_k``;
4. the plant integrates ``x_{k+1}`` from ``x_k`` and ``u_k``.

Units: SI (s, rad, rad/s); lengths in the probe's unit.
"""

from dataclasses import dataclass, field
import math
from typing import Optional

import numpy as np

from wrist_singularity.core import euler_parameters as ep
from wrist_singularity.core import paper
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.path import PathFollower
from wrist_singularity.core.policies import make_policy, PolicySettings
from wrist_singularity.core.wrist import PAPER_WRIST, Wrist
from wrist_singularity.core.wrist_model import WristModel


@dataclass
class Trajectory:
    """
    One run, sampled once per step; arrays have one row per step.

    :param policy: the policy's name
    :param time: step times (s)
    :param joints: measured joints ``(psi, theta, phi, alpha)`` (rad)
    :param joint_rate_cmd: commanded joint rates (rad/s)
    :param hand_rate_cmd: hand rates received by the controller (rad/s)
    :param hand_rate_out: hand rates the joint-rate command produces (rad/s)
    :param scale: the policy's hand-rate scale factor
    :param tip: measured tip in {F}
    :param arrival_time: time the last waypoint was reached (s), or None
    """

    policy: str
    time: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joints: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    joint_rate_cmd: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    hand_rate_cmd: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    hand_rate_out: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    scale: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tip: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    arrival_time: float = None


def simulate(policy_name: str, settings: Optional[PolicySettings] = None,
             model: Optional[WristModel] = None, follower: Optional[PathFollower] = None,
             period: float = paper.PERIOD, duration: float = 12.0) -> Trajectory:
    """
    Run the paper's loop without ROS until the path is done or time is up.

    :param policy_name: a name from :data:`wrist_singularity.core.policies.POLICIES`
    :param settings: :class:`PolicySettings` (default: the paper's)
    :param model: a :class:`WristModel` (default: the paper's wrist)
    :param follower: a :class:`PathFollower` (default: the paper's path)
    :param period: the common step period of all three nodes (s)
    :param duration: the longest simulated time (s)
    :returns: a :class:`Trajectory`
    """
    policy = make_policy(policy_name, settings or PolicySettings())
    model = model or WristModel()
    follower = follower or PathFollower()
    hand_rates = np.zeros(3)
    rows = {'time': [], 'joints': [], 'joint_rate_cmd': [], 'hand_rate_cmd': [],
            'hand_rate_out': [], 'scale': [], 'tip': []}
    arrival_time = None
    for k in range(int(math.ceil(duration / period)) + 1):
        now = k * period
        step = policy.step(model.joints, hand_rates, period)
        rows['time'].append(now)
        rows['joints'].append(model.joints.copy())
        rows['joint_rate_cmd'].append(step.joint_rates)
        rows['hand_rate_cmd'].append(hand_rates)
        rows['hand_rate_out'].append(step.scale * np.asarray(hand_rates))
        rows['scale'].append(step.scale)
        rows['tip'].append(model.tip())
        command = follower.command(model.tip(), model.rotation(), period)
        if command.done:
            arrival_time = now
            break
        hand_rates = command.hand_rates
        model.step(step.joint_rates, period)
    return Trajectory(policy_name, arrival_time=arrival_time,
                      **{name: np.array(values) for name, values in rows.items()})


def desired_output(follower: Optional[PathFollower] = None,
                   probe_length: float = paper.PROBE_LENGTH, start: Optional[Vector] = None,
                   period: float = paper.PERIOD, duration: float = 20.0,
                   wrist: Wrist = PAPER_WRIST) -> Trajectory:
    """
    Return the desired output (paper Fig. 6): an ideal hand on the path.

    The hand turns exactly at the commanded rates, integrated as Euler
    parameters (eq. 4), with the loop's one-step command delay.

    :param follower: a :class:`PathFollower` (default: the paper's path)
    :param probe_length: the probe length
    :param start: initial joints (default: the paper's start)
    :param period: step period (s)
    :param duration: the longest time (s)
    :param wrist: the wrist's geometry, for its start and tool axis
    :returns: a :class:`Trajectory` with time, hand rates and tip filled in
    """
    follower = follower or PathFollower()
    e = ep.from_matrix(wrist.rotation(paper.START if start is None else start))
    tool = wrist.tip(np.zeros(4), 1.0)
    applied = np.zeros(3)
    times, rates, tips = [], [], []
    for k in range(int(math.ceil(duration / period)) + 1):
        rotation = ep.to_matrix(e)
        times.append(k * period)
        rates.append(applied)
        tips.append(probe_length * (rotation @ tool))
        command = follower.command(tips[-1], rotation, period)
        if command.done:
            break
        e = ep.integrate(e, applied, period)
        applied = command.hand_rates
    rates = np.array(rates)
    return Trajectory('desired', time=np.array(times), hand_rate_cmd=rates,
                      hand_rate_out=rates, tip=np.array(tips), scale=np.ones(len(times)))
