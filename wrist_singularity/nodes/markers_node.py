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

With ``robot_description`` (or ``robot_description_topic``), the markers of
a whole arm in its base link's frame: the tool (the tip link's z axis,
``probe_length`` long), the tip's trail, and the linear part of the twist
the arm loses (the Jacobian's last left singular vector) at the tip, opaque
on the singular set and fading as its smallest singular value rises to 0.05.
"""

from collections import deque
import sys

from geometry_msgs.msg import Point, Vector3
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from wrist_singularity.core.configuration import robot_problem
from wrist_singularity.core.pacing import Pacer
from wrist_singularity.nodes.conversions import JointReader, MessageError, stamp_ns
from wrist_singularity.nodes.entry import run, Throttled
from wrist_singularity.nodes.parameters import (arm_and_reader, arm_specs, declare,
                                                destroyed_on_failure, fix_after_start,
                                                follow_robot, joint_map_specs, Spec,
                                                tip_pose_specs, wrist_specs)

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


def markers_msg(stamp, frame_id, tip, trail, lost_direction, margin, origin=(0.0, 0.0, 0.0),
                lost_origin=(0.0, 0.0, 0.0)):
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
    :param origin: where the probe starts (the wrist centre; an arm's tip)
    :param lost_origin: where the lost direction starts
    :returns: the message
    """
    tip = np.asarray(tip, dtype=float)
    origin = np.asarray(origin, dtype=float)
    lost_origin = np.asarray(lost_origin, dtype=float)
    length = float(np.linalg.norm(tip - origin))
    width = 0.02 * length
    return MarkerArray(markers=[
        _marker(stamp, frame_id, PROBE, Marker.ARROW, [origin, tip], width),
        _marker(stamp, frame_id, TRAIL, Marker.LINE_STRIP, trail, 0.5 * width),
        _marker(stamp, frame_id, LOST_DIRECTION, Marker.ARROW,
                [lost_origin, lost_origin + length * np.asarray(lost_direction, dtype=float)],
                width, alpha=1.0 - 0.8 * min(1.0, abs(float(margin)))),
    ])


ARM_FADE = 0.05
"""An arm's smallest singular value at which its lost direction has faded to a fifth."""


PARAMETERS = (
    *arm_specs('draws'),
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
            values = declare(self, PARAMETERS, consistent=robot_problem)
            self._values = values
            self._trail = deque(maxlen=values['trail_length'])
            self._arm, self._state_reader = None, None
            self._joint_map, self._wrist = follow_robot(self, values, self._take_description)
            if self._wrist is not None:
                self._state_reader = JointReader(self._joint_map)
            self._pacer = Pacer(values['marker_rate'])
            self.add_post_set_parameters_callback(self._apply_parameters)
            self._publisher = self.create_publisher(MarkerArray, MARKERS_TOPIC, 10)
            self.create_subscription(JointState, 'joint_states', self._on_joint_state, 10)
            fix_after_start(self, ('use_sim_time',))

    def _take_description(self, text):
        self._arm, self._state_reader = arm_and_reader(self, self._values, text, 'markers')
        if self._arm is not None:
            self._trail.clear()

    def _apply_parameters(self, parameters):
        for parameter in parameters:
            self._values[parameter.name] = parameter.value
            if parameter.name == 'robot_description':
                self._take_description(parameter.value)
            if parameter.name == 'marker_rate':
                self._pacer.set_rate(parameter.value)
            elif parameter.name == 'trail_length':
                self._trail = deque(self._trail, maxlen=parameter.value)

    def _on_joint_state(self, msg):
        if self._state_reader is None:
            return
        try:
            joints = self._state_reader.read(msg)
        except MessageError as error:
            self._throttled.warning('bad state', f'ignoring joint_states: {error}')
            return
        stamp = stamp_ns(msg.header.stamp) or self.get_clock().now().nanoseconds
        if not self._pacer.due(stamp * 1e-9):
            return
        if self._arm is not None:
            self._publish_arm(msg.header.stamp, joints)
            return
        tip = self._wrist.tip(joints, self._values['probe_length'])
        self._trail.append(tip)
        self._publisher.publish(markers_msg(msg.header.stamp, self._values['frame_id'], tip,
                                            self._trail, self._wrist.lost_direction(joints),
                                            self._wrist.margin(joints)))

    def _publish_arm(self, stamp, joints):
        position, rotation = self._arm.pose(joints)
        self._trail.append(position)
        u, values, _ = np.linalg.svd(self._arm.task_jacobian(joints))
        linear = u[:3, -1]
        size = float(np.linalg.norm(linear))
        lost = linear / size if size > 1e-9 else np.zeros(3)
        tool = position + self._values['probe_length'] * rotation[:, 2]
        margin = float(values[-1]) / ARM_FADE if len(values) >= 6 else 0.0
        self._publisher.publish(markers_msg(stamp, self._arm.base_link, tool, self._trail, lost,
                                            margin, origin=position, lost_origin=position))


def main(args=None):
    """
    Run the markers node.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run(MarkersNode, args, __doc__.split('\n\n')[0].strip())


if __name__ == '__main__':
    sys.exit(main())
