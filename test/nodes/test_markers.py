"""The markers RViz draws: the probe, the tip's trail and the lost direction, from joint states."""

import math

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from wrist_singularity.core.kinematics import JOINT_NAMES, lost_direction, tip_position
from wrist_singularity.nodes.conversions import time_msg
from wrist_singularity.nodes.markers_node import (LOST_DIRECTION, MARKERS_TOPIC, MarkersNode,
                                                  PROBE, TRAIL)


def points(marker):
    """Return a marker's points as an array."""
    return np.array([[p.x, p.y, p.z] for p in marker.points])


@pytest.fixture
def rig(loop):
    """Return the loop, a markers node, a joint-state publisher and the received arrays."""
    loop.add(MarkersNode(context=loop.context, parameter_overrides=[
        Parameter('trail_length', value=5), Parameter('probe_length', value=0.3)]))
    node = loop.add(Node('robot', context=loop.context))
    states = node.create_publisher(JointState, 'joint_states', 10)
    arrays = []
    node.create_subscription(MarkerArray, MARKERS_TOPIC, arrays.append, 100)
    loop.spin_for(0.5)
    return loop, states, arrays


def state(joints, stamp_ns):
    """Return a joint state of the package's joints."""
    msg = JointState(name=list(JOINT_NAMES), position=[float(j) for j in joints])
    msg.header.stamp = time_msg(stamp_ns)
    return msg


def test_the_markers_are_the_cores_probe_trail_and_lost_direction(rig):
    loop, states, arrays = rig
    poses = [np.array([0.1 * k, math.radians(60 + 5 * k), -0.2, 0.1]) for k in range(8)]
    start = 1_000_000_000_000
    for k, joints in enumerate(poses):
        states.publish(state(joints, start + k * 100_000_000))  # 10 Hz stamps: each one due
        assert loop.spin_until(lambda: len(arrays) > k, 2.0)
    last = {marker.id: marker for marker in arrays[-1].markers}
    assert set(last) == {PROBE, TRAIL, LOST_DIRECTION}
    assert all(m.header.frame_id == 'forearm' and m.ns == 'wrist_singularity'
               for m in last.values())
    assert last[PROBE].type == Marker.ARROW
    np.testing.assert_allclose(points(last[PROBE]), [np.zeros(3), tip_position(poses[-1], 0.3)],
                               atol=1e-12)
    # the trail keeps trail_length tips, oldest first
    np.testing.assert_allclose(points(last[TRAIL]),
                               [tip_position(j, 0.3) for j in poses[-5:]], atol=1e-12)
    np.testing.assert_allclose(points(last[LOST_DIRECTION])[1],
                               0.3 * lost_direction(poses[-1]), atol=1e-12)
    # theta = 95 deg is near the singularity: the arrow is nearly opaque
    assert last[LOST_DIRECTION].color.a > 0.8 > arrays[0].markers[LOST_DIRECTION].color.a


def test_markers_come_at_most_at_the_marker_rate_and_bad_states_give_none(rig):
    loop, states, arrays = rig
    start = 2_000_000_000_000
    for k in range(30):  # 30 states, stamps 1/30 s apart
        states.publish(state((0.0, 0.2, 0.0, 0.0), start + k * 33_333_333))
        loop.spin_for(0.005)
    # at 10 Hz: the first, then every third (the Pacer takes a state up to half a period early)
    assert loop.spin_until(lambda: len(arrays) >= 11, 5.0)
    loop.spin_for(0.2)
    assert len(arrays) == 11
    states.publish(state((0.0, math.nan, 0.0, 0.0), start + 2_000_000_000))
    loop.spin_for(0.2)
    assert len(arrays) == 11
    assert all(np.all(np.isfinite(points(m))) for a in arrays for m in a.markers)
