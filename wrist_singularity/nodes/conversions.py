"""
Conversions between ROS messages and the core's values.

Joint vectors come out as tuples of floats, which the core takes as it takes
numpy arrays: on the controller's path from state to command no numpy call
is made (``docs/performance.md``).

Conventions (``docs/conventions.md``); this module owns the message field
orders:

* Quaternions: the core uses Euler parameters ``(eta, q1, q2, q3)`` =
  ``(w, x, y, z)``; ``geometry_msgs/Quaternion`` stores ``x, y, z, w``.
  :func:`quaternion_to_msg` and :func:`quaternion_from_msg` are the only
  places where the order changes.
* Joint vectors: ``(psi, theta, phi, alpha)`` as in
  :data:`wrist_singularity.core.kinematics.JOINT_NAMES` inside; on the topics,
  the robot's names and convention (:class:`~wrist_singularity.core.joint_map.JointMap`),
  matched by name, in any order, other joints ignored.
* Units: SI throughout (rad, rad/s, s), REP 103.
* Markers: the probe, the tip's trail and the lost direction in the frame
  of ``tip_pose``, namespace ``wrist_singularity``, ids 0, 1, 2
  (:func:`markers_msg`).
* Diagnostics: a core :class:`~wrist_singularity.core.monitor.Report` becomes
  a ``DiagnosticStatus`` named after the node's full name, its values as
  text (floats to 6 significant digits, None empty, booleans lower case).

Functions that read a message raise :class:`MessageError` with a sentence
that says what is wrong; the nodes log it (throttled) and drop the message.
"""

import array
import math
import operator

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped, Quaternion, Twist, TwistStamped, Vector3
import numpy as np
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA, Float64MultiArray
from visualization_msgs.msg import Marker, MarkerArray

from wrist_singularity.core.geometry import all_finite
from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.monitor import Report
from wrist_singularity.nodes.wire import (diagnostics, ENCAPSULATION, JointStateStream,
                                          JointStateWriter, LITTLE_ENDIAN_CDR, MessageError,
                                          read as read_serialized, StampedWriter, TWIST)

HAND_RATES_MESSAGES = {'twist': Twist, 'twist_stamped': TwistStamped}
"""The message class of each value of ``hand_rates_type``."""

MAX_HAND_RATE = 100.0
"""Largest hand-rate component (rad/s) accepted as a command, about 16 rev/s."""


QUOTED_ITEMS = 4
"""Items of a list a warning quotes; the rest are counted (a hostile message can be huge)."""


def quote(values, most=QUOTED_ITEMS):
    """
    Return a list for a log line: its first few items, then how many more.

    :param values: a sequence
    :param most: items quoted
    :returns: text such as ``['a', 'b', 'c', 'd'] and 99996 more``
    """
    values = list(values)
    shown = [round(v, 6) if isinstance(v, float) else v for v in values[:most]]
    extra = len(values) - most
    return f'{shown} and {extra} more' if extra > 0 else str(shown)


def quaternion_to_msg(e, msg=None):
    """
    Return a ``geometry_msgs/Quaternion`` for Euler parameters.

    :param e: ``(eta, q1, q2, q3)`` = ``(w, x, y, z)``
    :param msg: a message to fill instead of a new one
    :returns: the message, fields ``x, y, z, w``
    """
    msg = Quaternion() if msg is None else msg
    msg.x, msg.y, msg.z, msg.w = float(e[1]), float(e[2]), float(e[3]), float(e[0])
    return msg


def quaternion_from_msg(msg):
    """
    Return Euler parameters from a ``geometry_msgs/Quaternion``.

    :param msg: the message
    :returns: numpy array ``(w, x, y, z)``
    """
    return np.array([msg.w, msg.x, msg.y, msg.z])


def vector_to_msg(v):
    """
    Return a ``geometry_msgs/Vector3``.

    :param v: 3-vector
    :returns: the message
    """
    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def vector_from_msg(msg):
    """
    Return the components of a message with fields ``x, y, z``.

    :param msg: a ``Vector3`` or ``Point``
    :returns: numpy array of shape (3,)
    """
    return np.array([msg.x, msg.y, msg.z])


def hand_rates_to_msg(hand_rates, msg=None):
    """
    Return a ``geometry_msgs/Twist`` carrying hand rates in ``angular``.

    :param hand_rates: ``(p, q, r)`` in the hand frame (rad/s)
    :param msg: a message to fill instead of a new one
    :returns: the message; ``linear`` is zero
    """
    msg = Twist() if msg is None else msg
    msg.angular.x, msg.angular.y, msg.angular.z = (float(c) for c in hand_rates)
    return msg


def stamped_hand_rates_to_msg(stamp, frame_id, hand_rates, msg=None):
    """
    Return a ``geometry_msgs/TwistStamped`` carrying hand rates in ``twist.angular``.

    :param stamp: ``builtin_interfaces/Time`` of the command
    :param frame_id: the frame the rates are expressed in
    :param hand_rates: the angular velocity (rad/s)
    :param msg: a message to fill instead of a new one
    :returns: the message; ``twist.linear`` is zero
    """
    msg = TwistStamped() if msg is None else msg
    hand_rates_to_msg(hand_rates, msg.twist)
    copy_stamp(stamp, msg.header)
    msg.header.frame_id = frame_id
    return msg


def hand_rates_from_msg(msg):
    """
    Return the hand rates of a ``Twist``, checked.

    ``linear`` has no meaning for a wrist and is ignored.

    :param msg: the message
    :returns: ``(p, q, r)`` (rad/s)
    :raises MessageError: for a non-finite or implausibly large component
    """
    angular = msg.angular
    rates = (angular.x, angular.y, angular.z)
    # plain floats: one command a step, and numpy's functions cost microseconds on three numbers
    if not all_finite(rates):
        raise MessageError(f'hand rates {quote(rates)} are not finite')
    if max(map(abs, rates)) > MAX_HAND_RATE:
        raise MessageError(f'hand rates {quote(rates)} exceed {MAX_HAND_RATE} rad/s')
    return np.array(rates)


def joint_state_msg(stamp, positions=None, velocities=None, names=JOINT_NAMES, msg=None):
    """
    Return a ``sensor_msgs/JointState``.

    :param stamp: ``builtin_interfaces/Time`` for the header
    :param positions: joint angles (rad), or None to leave the field as it is (empty)
    :param velocities: joint rates (rad/s), or None to leave the field as it is (empty)
    :param names: joint names, in the order of the arrays
    :param msg: a message built with these names to fill instead of a new one
    :returns: the message
    """
    if msg is None:
        msg = JointState(name=list(names))
    copy_stamp(stamp, msg.header)
    # an array.array is taken as it is; a list is checked item by item by the field's setter
    if positions is not None:
        msg.position = array.array('d', positions)
    if velocities is not None:
        msg.velocity = array.array('d', velocities)
    return msg


class RateCommandWriter:
    """
    The controller's two rate messages, laid out once and written for each command.

    The ``JointState`` goes out as bytes (:mod:`~wrist_singularity.nodes.wire`):
    filling a message and having rclpy convert it cost more than the policy.

    :param joint_map: the robot's wrist joints: the names and directions of ``joint_rate_cmd``
    :param output_joints: the velocity controller's joints, in its order, for the array
    """

    def __init__(self, joint_map, output_joints=()):
        self._joint_map = joint_map
        self._output_joints = list(output_joints)
        # set when the robot's convention is the package's: the rates go out as they are
        self._count = len(joint_map.names) if joint_map.identity else None
        self._pack, self._leading = JointStateWriter(joint_map.names,
                                                     position=False).velocities_packer()
        self._array = Float64MultiArray()

    def joint_state(self, sec, nanosec, rates):
        """
        Return the ``JointState`` of a rate command, serialized.

        :param sec: the stamp's seconds
        :param nanosec: the stamp's nanoseconds
        :param rates: the package's joint rates (rad/s)
        :returns: bytes: the robot's rates of its wrist joints
        """
        robot = (self._joint_map.robot_rates(rates) if self._count is None
                 else rates[:self._count])
        return self._pack(ENCAPSULATION, sec, nanosec, *self._leading, *robot, 0)

    def array(self, rates):
        """
        Return the ``Float64MultiArray`` of a rate command.

        :param rates: the package's joint rates (rad/s)
        :returns: the refilled message: the robot's rates in the velocity
            controller's joint order, zero for its joints that are not the wrist's
        """
        self._array.data = array.array('d', self._joint_map.output(rates, self._output_joints))
        return self._array


class StateWriter:
    """
    The plant's two state messages, laid out once and written as bytes for each step.

    :param joint_map: the robot's wrist joints: the names and convention of ``joint_states``
    """

    def __init__(self, joint_map):
        self._joint_map = joint_map
        # set when the robot's convention is the package's: the values go out as they are
        self._count = len(joint_map.names) if joint_map.identity else None
        self._state = JointStateWriter(joint_map.names)
        self._pose = StampedWriter(7)

    def joint_state(self, stamp, joints, rates):
        """
        Return the ``JointState`` of a step, serialized.

        :param stamp: ``builtin_interfaces/Time``, or anything with ``sec`` and ``nanosec``
        :param joints: the package's joint angles (rad)
        :param rates: the package's joint rates (rad/s)
        :returns: bytes: the robot's angles and rates of its wrist joints
        """
        if self._count is None:
            positions = self._joint_map.robot_angles(joints)
            velocities = self._joint_map.robot_rates(rates)
        else:
            positions, velocities = joints[:self._count], rates[:self._count]
        return self._state.write(stamp.sec, stamp.nanosec, positions, velocities)

    def pose(self, stamp, frame_id, position, e):
        """
        Return the ``PoseStamped`` of a step, serialized, as :func:`pose_msg` fills it.

        :param stamp: ``builtin_interfaces/Time``, or anything with ``sec`` and ``nanosec``
        :param frame_id: the frame of ``position`` and ``e``
        :param position: 3-vector
        :param e: Euler parameters ``(w, x, y, z)``
        :returns: bytes
        """
        return self._pose.write(stamp.sec, stamp.nanosec, frame_id,
                                (*position, e[1], e[2], e[3], e[0]))


class HandRatesWriter:
    """
    The command node's ``hand_rates``, written as bytes: a ``Twist`` or a ``TwistStamped``.

    :param stamped: whether to write a ``TwistStamped``
    """

    def __init__(self, stamped):
        self._stamped = StampedWriter(6) if stamped else None

    def write(self, stamp, frame_id, hand_rates):
        """
        Return one command, serialized; ``linear`` is zero.

        :param stamp: the command's time (``sec`` and ``nanosec``), for a ``TwistStamped``
        :param frame_id: the frame of the rates, for a ``TwistStamped``
        :param hand_rates: the angular velocity (rad/s)
        :returns: bytes
        """
        if self._stamped is None:
            return TWIST.pack(ENCAPSULATION, 0.0, 0.0, 0.0, *hand_rates)
        return self._stamped.write(stamp.sec, stamp.nanosec, frame_id,
                                   (0.0, 0.0, 0.0, *hand_rates))


class JointReader:
    """
    Read the wrist's joints from a stream of ``JointState`` messages, checked.

    A driver sends its joints in the same order in every message, so where
    each wrist joint sits is worked out, and checked, when the names change,
    and the values are then taken by their place; the names are compared
    with the last message's on every read.  Read from bytes
    (:meth:`read_bytes`), a message laid out as the last one has the same
    names in the same places, and is read in one call
    (:class:`~wrist_singularity.nodes.wire.JointStateStream`).

    :param joint_map: the robot's wrist joints
    :param field: ``'position'`` (every wrist joint must be named) or
        ``'velocity'`` (a wrist joint not named stands still)
    """

    def __init__(self, joint_map=JointMap(), field='position'):
        self._joint_map = joint_map
        self._field = field
        self._names = None
        self._pick = None
        self._stream = JointStateStream()
        # what picks the wrist's values from the stream's one call, while its layout holds
        self._take = None
        # set when the robot's convention is the package's: the values are taken as they are
        self._padding = ((0.0,) * (len(JOINT_NAMES) - len(joint_map.names))
                         if joint_map.identity else None)
        self._from_robot = (joint_map.joints_from_robot if field == 'position'
                            else joint_map.rates_from_robot)

    def read(self, msg):
        """
        Return the package's four joint angles, or rates, from a message.

        :param msg: a ``JointState`` in the robot's names and convention
        :returns: ``(psi, theta, phi, alpha)`` (rad), or their rates (rad/s), a tuple
            of floats; alpha 0 on a 3-axis wrist
        :raises MessageError: for a length mismatch, a repeated wrist joint, a
            missing one (positions) or none at all (rates), or a non-finite value
        """
        names, values = msg.name, getattr(msg, self._field)
        if len(values) != len(names):
            raise MessageError(f'{len(names)} names but {len(values)} {self._field} values')
        if names != self._names:
            self._pick = self._picker(names)
            self._names = list(names)
        wrist = self._pick(values)
        if not all_finite(wrist):
            name, value = next((name, value) for name, value in zip(self._joint_map.names, wrist)
                               if not math.isfinite(value))
            raise MessageError(f'{self._field} of {name} is {value}, not finite')
        if self._padding is not None:
            return wrist + self._padding
        return self._from_robot(wrist)

    def read_bytes(self, data):
        """
        Return the stamp and the joints of a serialized ``JointState``, checked as :meth:`read`.

        :param data: the message's bytes, as a raw subscription receives them
        :returns: ``(sec, nanosec, joints)``: the stamp, and what :meth:`read` returns
        :raises MessageError: as :meth:`read`, and for bytes that do not hold a whole message
        """
        values = self._stream.repeated(data)
        if values is not None and self._take is not None:
            wrist = self._take(values)
            if all_finite(wrist):
                if self._padding is not None:
                    return values[1], values[2], wrist + self._padding
                return values[1], values[2], self._from_robot(wrist)
        self._take = None
        msg = read_serialized(data, JointState, self._stream.read)
        joints = self.read(msg)
        if data.startswith(LITTLE_ENDIAN_CDR):
            # the stream keeps this message's layout: the values sit after the stamp
            first = 3 if self._field == 'position' else 4 + len(msg.position)
            self._take = self._picker(msg.name, first)
        return msg.header.stamp.sec, msg.header.stamp.nanosec, joints

    def _picker(self, names, first=0):
        places = {}
        for place, name in enumerate(names, first):
            if name in self._joint_map.names:
                if name in places:
                    raise MessageError(f'repeated joint name {name!r}')
                places[name] = place
        wrist_names = list(self._joint_map.names)
        missing = [name for name in wrist_names if name not in places]
        if self._field == 'position' and missing:
            raise MessageError(f'joint state lacks {quote(missing)} of the wrist joints '
                               f'{wrist_names} (it names {quote(names)}); a 3-axis wrist is '
                               'configured with three joint_names')
        if not places:
            raise MessageError(f'rate command names none of the wrist joints {wrist_names} '
                               f'(it names {quote(names)})')
        if len(places) == len(wrist_names):  # three or four: itemgetter gives a tuple
            return operator.itemgetter(*(places[name] for name in wrist_names))
        where = [places.get(name) for name in wrist_names]
        return lambda values: tuple(0.0 if place is None else values[place] for place in where)


def joint_positions_from_msg(msg, joint_map=JointMap()):
    """
    Return the package's four joint angles from a ``JointState`` in the robot's convention.

    Joints that are not the wrist's are ignored; every wrist joint must be
    there.  A node reading a stream uses a :class:`JointReader`.

    :param msg: the message
    :param joint_map: the robot's wrist joints (default: the package's own names)
    :returns: ``(psi, theta, phi, alpha)`` (rad), a tuple; alpha 0 on a 3-axis wrist
    :raises MessageError: for a missing or repeated wrist joint, a length
        mismatch or a non-finite wrist angle
    """
    return JointReader(joint_map, 'position').read(msg)


def joint_rates_from_msg(msg, joint_map=JointMap()):
    """
    Return the package's four joint rates from a rate command in the robot's convention.

    A wrist joint the message does not name is commanded to stand still;
    joints that are not the wrist's are ignored.  A node reading a stream
    uses a :class:`JointReader`.

    :param msg: a ``JointState`` with ``name`` and ``velocity``
    :param joint_map: the robot's wrist joints (default: the package's own names)
    :returns: ``(psi_dot, theta_dot, phi_dot, alpha_dot)`` (rad/s), a tuple
    :raises MessageError: for a message naming no wrist joint, a repeated
        one, a length mismatch or a non-finite rate
    """
    return JointReader(joint_map, 'velocity').read(msg)


def pose_msg(stamp, frame_id, position, e, msg=None):
    """
    Return a ``geometry_msgs/PoseStamped``.

    :param stamp: ``builtin_interfaces/Time``
    :param frame_id: the frame of ``position`` and ``e``
    :param position: 3-vector
    :param e: Euler parameters ``(w, x, y, z)``
    :param msg: a message to fill instead of a new one
    :returns: the message
    """
    msg = PoseStamped() if msg is None else msg
    copy_stamp(stamp, msg.header)
    msg.header.frame_id = frame_id
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (
        float(c) for c in position)
    quaternion_to_msg(e, msg.pose.orientation)
    return msg


def pose_from_msg(msg):
    """
    Return the position and orientation of a ``PoseStamped``, checked.

    :param msg: the message
    :returns: ``(position, e)``, tuples of floats, e as Euler parameters ``(w, x, y, z)``
    :raises MessageError: for non-finite values, a zero position or a
        quaternion far from unit length
    """
    point, quaternion = msg.pose.position, msg.pose.orientation
    # plain floats: the command node checks one pose per step, and numpy's functions cost
    # microseconds each on four numbers
    position = (point.x, point.y, point.z)
    e = (quaternion.w, quaternion.x, quaternion.y, quaternion.z)
    if not all_finite(position + e):
        raise MessageError('pose has non-finite values')
    if position == (0.0, 0.0, 0.0):
        raise MessageError('tip position is at the wrist centre')
    length = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3])
    if abs(length - 1.0) > 1e-3:
        raise MessageError(f'orientation {quote(e)} is not a unit quaternion')
    return position, (e[0] / length, e[1] / length, e[2] / length, e[3] / length)


def seconds(stamp):
    """
    Return a ``builtin_interfaces/Time`` in seconds.

    :param stamp: the time message
    :returns: float seconds
    """
    return stamp.sec + 1e-9 * stamp.nanosec


def stamp_ns(stamp):
    """
    Return a ``builtin_interfaces/Time`` in integer nanoseconds.

    :param stamp: the time message
    :returns: nanoseconds since the clock's epoch
    """
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def copy_stamp(stamp, header):
    """
    Set a header's stamp to a time, field by field.

    :param stamp: a ``builtin_interfaces/Time``, or a time read from the wire
        (:mod:`~wrist_singularity.nodes.wire`): anything with ``sec`` and ``nanosec``
    :param header: the ``std_msgs/Header`` to set
    """
    header.stamp.sec, header.stamp.nanosec = stamp.sec, stamp.nanosec


def time_msg(nanoseconds):
    """
    Return a ``builtin_interfaces/Time`` for integer nanoseconds.

    :param nanoseconds: time since the clock's epoch (ns)
    :returns: the message
    """
    return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def report_text(value):
    """
    Return a reported value as the text of a ``KeyValue``.

    :param value: a value of a :class:`~wrist_singularity.core.monitor.Report`
    :returns: text: floats to 6 significant digits, None empty, booleans lower case
    """
    if value is None:
        return ''
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f'{value:.6g}'
    return str(value)


def _status_fields(node, what, report):
    """Return a report's status level, name, message, hardware id and values as text."""
    namespace = node.get_namespace().rstrip('/')
    return (report.level, f'{node.get_fully_qualified_name()}: {what}', report.message,
            f'{namespace}/wrist',
            [(key, report_text(value)) for key, value in report.values.items()])


def diagnostic_array(stamp, node, what, report: Report):
    """
    Return a ``diagnostic_msgs/DiagnosticArray`` holding one report of a node.

    The status is named after the node's full name, so two wrists in one
    domain are told apart (``/left/controller: wrist singularity``); the
    hardware id is the wrist's namespace (``/left/wrist``).

    :param stamp: ``builtin_interfaces/Time`` for the header
    :param node: the reporting ``rclpy.node.Node``
    :param what: what the report is about, e.g. ``'wrist singularity'``
    :param report: the :class:`~wrist_singularity.core.monitor.Report`
    :returns: the message
    """
    level, name, message, hardware_id, values = _status_fields(node, what, report)
    status = DiagnosticStatus(name=name, hardware_id=hardware_id, level=bytes([level]),
                              message=message,
                              values=[KeyValue(key=key, value=value) for key, value in values])
    array = DiagnosticArray(status=[status])
    array.header.stamp = stamp
    return array


def diagnostic_bytes(stamp_ns, node, what, report: Report):
    """
    Return :func:`diagnostic_array`'s message serialized, for a raw publish.

    Building the message and having rclpy convert it took 110–170 µs a report.

    :param stamp_ns: the header's stamp (integer ns)
    :param node: the reporting ``rclpy.node.Node``
    :param what: what the report is about
    :param report: the :class:`~wrist_singularity.core.monitor.Report`
    :returns: bytes
    """
    return diagnostics(*divmod(stamp_ns, 1_000_000_000), *_status_fields(node, what, report))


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
