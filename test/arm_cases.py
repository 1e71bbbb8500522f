"""A motion past the UR5e-class arm's wrist singularity, for the core's and the nodes' tests."""

import math

import numpy as np
from wrist_singularity.core.arm_motion import Line, rotation_about, walk_to

WRIST_SINGULAR = np.array([0.3, -1.3, 1.6, -1.9, 0.0, 0.4])
"""A UR5e-class pose with wrist 2 at 0: its wrist singularity, shoulder and elbow clear."""


def near_miss(arm, tilt_degrees=1.0):
    """
    Return a line 0.2 m at 0.1 m/s past the wrist singularity, the tool tilted off the crossing.

    :param arm: the UR5e-class :class:`~wrist_singularity.core.arm.Arm`
    :param tilt_degrees: how far the tool is tilted, so the wrist misses by about as much
    :returns: ``(start joints, Line)``
    """
    position, rotation = arm.pose(WRIST_SINGULAR)
    bent = WRIST_SINGULAR.copy()
    bent[4] = math.radians(3.0)
    direction = np.linalg.pinv(arm.task_jacobian(bent))[4, :3]
    direction /= np.linalg.norm(direction)
    axis = np.cross(direction, [0.0, 0.0, 1.0])
    turned = rotation_about(axis / np.linalg.norm(axis), math.radians(tilt_degrees)) @ rotation
    start = walk_to(arm, WRIST_SINGULAR, position - 0.1 * direction, turned)
    return start, Line(position - 0.1 * direction, position + 0.1 * direction, turned, 0.1)


def elbow_straight(arm):
    """
    Return a UR5e-class pose with the elbow exactly straight, and the tip's outward jog.

    :param arm: the UR5e-class :class:`~wrist_singularity.core.arm.Arm`
    :returns: ``(joints, linear velocity outward at 0.1 m/s)``
    """
    joints = np.array([0.3, -1.0, 0.0, -1.2, 0.8, 0.4])
    assert arm.margin(joints) < 1e-9
    outward = arm.pose(joints)[0] - arm.pose_of_joint(joints, 1)
    return joints, 0.1 * outward / np.linalg.norm(outward)
