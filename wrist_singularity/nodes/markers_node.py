"""
Something to look at: the wrist's probe, the tip's trail and the lost direction in RViz.

Topics (relative):

* subscribes ``joint_states`` (sensor_msgs/JointState): the wrist's joints,
  read through ``joint_names``, ``joint_offsets`` and ``joint_directions``
  (:mod:`~wrist_singularity.core.joint_map`), so it shows the simulated plant
  and a real arm alike;
* publishes ``wrist_markers`` (visualization_msgs/MarkerArray) in
  ``frame_id``, the frame of ``tip_pose``, at most ``marker_rate`` times a
  second by the states' stamps: the probe, the last ``trail_length`` tips
  and the lost direction (:func:`markers_msg`).

With ``robot_state_publisher`` fed the URDF of
``wrist_singularity.tools.urdf`` and RViz with ``config/wrist_singularity.rviz``
the wrist's links are drawn under the markers.
"""

from collections import deque
import sys

from geometry_msgs.msg import Point, Vector3
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from wrist_singularity.core.configuration import mapped_wrist
from wrist_singularity.core.pacing import Pacer
from wrist_singularity.nodes.conversions import JointReader, MessageError, stamp_ns
from wrist_singularity.nodes.entry import run, Throttled
from wrist_singularity.nodes.parameters import (declare, destroyed_on_failure, fix_after_start,
                                                joint_map_specs, Spec, tip_pose_specs,
                                                wrist_specs)

MARKERS_TOPIC = 'wrist_markers'
"""Where the markers go (relative)."""

MAX_TRAIL = 100_000
"""Most tips a trail keeps: a bound on the node's memory and each message's size."""

MARKER_NAMESPACE = 'wrist_singularity'
"""``ns`` of every marker, so RViz lists them under one name."""

PROBE, TRAIL, LOST_DIRECTION = 0, 1, 2
"""Marker ids."""

MARKER_COLOURS = {PROBE: (0.8, 0.8, 0.8), TRAIL: (0.2, 0.5, 1.0), LOST_DIRECTION: (1.0, 0.1, 0.1)}
"""RGB of each marker; the lost direction fades as the wrist leaves the singularity."""


def _marker(stamp, frame_id, marker_id, kind, points, width, alpha=1.0):
    marker = Marker(ns=MARKER_NAMESPACE, id=marker_id, type=kind, action=Marker.ADD,
                    points=[Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points])
    marker.header.stamp, marker.header.frame_id = stamp, frame_id
    marker.pose.orientation.w = 1.0
    marker.scale = Vector3(x=width, y=2.0 * width, z=2.0 * width)
    red, green, blue = MARKER_COLOURS[marker_id]
    marker.color = ColorRGBA(r=red, g=green, b=blue, a=float(alpha))
    return marker


def markers_msg(stamp, frame_id, tip, trail, lost_direction, margin):
    """
    Return a ``visualization_msgs/MarkerArray`` of the wrist, for RViz.

    * id 0, arrow: the probe, from the wrist centre to the tip;
    * id 1, line strip: the tip's trail, oldest first;
    * id 2, arrow: the lost direction (the hand rate the wrist cannot make
      at its singularity), as long as the probe, opaque at the singularity
      and fading to a fifth as ``|margin|`` rises to 1.

    :param stamp: ``builtin_interfaces/Time`` of the joint state shown
    :param frame_id: the frame of ``tip_pose``
    :param tip: the probe tip (3-vector)
    :param trail: earlier tips, oldest first (sequence of 3-vectors)
    :param lost_direction: unit 3-vector
    :param margin: the singularity margin, in ``[-1, 1]``
    :returns: the message
    """
    tip = np.asarray(tip, dtype=float)
    length = float(np.linalg.norm(tip))
    width = 0.02 * length
    origin = np.zeros(3)
    return MarkerArray(markers=[
        _marker(stamp, frame_id, PROBE, Marker.ARROW, [origin, tip], width),
        _marker(stamp, frame_id, TRAIL, Marker.LINE_STRIP, trail, 0.5 * width),
        _marker(stamp, frame_id, LOST_DIRECTION, Marker.ARROW,
                [origin, length * np.asarray(lost_direction, dtype=float)], width,
                alpha=1.0 - 0.8 * min(1.0, abs(float(margin)))),
    ])


PARAMETERS = (
    *joint_map_specs('joint_states'),
    *wrist_specs(),
    *tip_pose_specs(),
    Spec('marker_rate', 10.0, "Highest rate of published markers (Hz), by the states' stamps.",
         lower=0.1, upper=100.0, unit='Hz'),
    Spec('trail_length', 300, 'Tips kept in the trail, one per published marker array, newest '
         f'last (at most {MAX_TRAIL}).',
         check=lambda value: None if 2 <= value <= MAX_TRAIL else f'must lie in 2..{MAX_TRAIL}'),
)


class MarkersNode(Node):
    """
    Publish the wrist's markers from its joint states.

    :param kwargs: passed to ``rclpy.node.Node`` (context, parameter
        overrides, arguments, ...)
    """

    def __init__(self, **kwargs):
        super().__init__('markers', **kwargs)
        with destroyed_on_failure(self):
            self._throttled = Throttled(self)
            values = declare(self, PARAMETERS, consistent=lambda v: mapped_wrist(v)[2])
            self._joint_map, self._wrist, _ = mapped_wrist(values)
            self._state_reader = JointReader(self._joint_map)
            self._values = values
            self._pacer = Pacer(values['marker_rate'])
            self._trail = deque(maxlen=values['trail_length'])
            self.add_post_set_parameters_callback(self._apply_parameters)
            self._publisher = self.create_publisher(MarkerArray, MARKERS_TOPIC, 10)
            self.create_subscription(JointState, 'joint_states', self._on_joint_state, 10)
            fix_after_start(self, ('use_sim_time',))

    def _apply_parameters(self, parameters):
        for parameter in parameters:
            self._values[parameter.name] = parameter.value
            if parameter.name == 'marker_rate':
                self._pacer.set_rate(parameter.value)
            elif parameter.name == 'trail_length':
                self._trail = deque(self._trail, maxlen=parameter.value)

    def _on_joint_state(self, msg):
        try:
            joints = self._state_reader.read(msg)
        except MessageError as error:
            self._throttled.warning('bad state', f'ignoring joint_states: {error}')
            return
        stamp = stamp_ns(msg.header.stamp) or self.get_clock().now().nanoseconds
        if not self._pacer.due(stamp * 1e-9):
            return
        tip = self._wrist.tip(joints, self._values['probe_length'])
        self._trail.append(tip)
        self._publisher.publish(markers_msg(msg.header.stamp, self._values['frame_id'], tip,
                                            self._trail, self._wrist.lost_direction(joints),
                                            self._wrist.margin(joints)))


def main(args=None):
    """
    Run the markers node.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run(MarkersNode, args, __doc__.split('\n\n')[0].strip())


if __name__ == '__main__':
    sys.exit(main())
