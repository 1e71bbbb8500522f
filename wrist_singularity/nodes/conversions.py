"""
Conversions between ROS messages and the core's values, and nowhere else.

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
* Stamps: ``builtin_interfaces/Time`` outside, integer nanoseconds inside.
* Units: SI throughout (rad, rad/s, s), REP 103.

Functions that read a message raise :class:`MessageError` with a sentence
that says what is wrong; the nodes log it (throttled) and drop the message.
The messages a node publishes every step are filled in place
(:class:`RateCommand`, :class:`PlantState`), not built anew.
"""

import array
import math
import operator

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Quaternion, Twist, TwistStamped, Vector3
import numpy as np
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from wrist_singularity.core.geometry import all_finite
from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.core.kinematics import JOINT_NAMES

HAND_RATES_MESSAGES = {'twist': Twist, 'twist_stamped': TwistStamped}
"""The message class of each value of ``hand_rates_type``."""

MAX_HAND_RATE = 100.0
"""Largest hand-rate component (rad/s) accepted as a command, about 16 rev/s."""

QUOTED_ITEMS = 4
"""Items of a list a warning quotes; the rest are counted (a hostile message can be huge)."""


class MessageError(ValueError):
    """A message that cannot be used, with the reason in its text."""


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


def twist_to_msg(twist, msg=None):
    """
    Return a ``geometry_msgs/Twist`` carrying an arm's twist.

    :param twist: ``(vx, vy, vz, wx, wy, wz)`` (m/s, rad/s)
    :param msg: a message to fill instead of a new one
    :returns: the message
    """
    msg = Twist() if msg is None else msg
    msg.linear.x, msg.linear.y, msg.linear.z = (float(c) for c in twist[:3])
    msg.angular.x, msg.angular.y, msg.angular.z = (float(c) for c in twist[3:])
    return msg


def stamped_hand_rates_to_msg(stamp, frame_id, hand_rates, msg=None):
    """
    Return a ``geometry_msgs/TwistStamped`` carrying hand rates in ``twist.angular``.

    :param stamp: ``builtin_interfaces/Time`` of the command
    :param frame_id: the frame the rates are expressed in
    :param hand_rates: the angular velocity (rad/s), or an arm's whole twist (6 values)
    :param msg: a message to fill instead of a new one
    :returns: the message; ``twist.linear`` zero for a wrist
    """
    msg = TwistStamped() if msg is None else msg
    if len(hand_rates) == 6:
        twist_to_msg(hand_rates, msg.twist)
    else:
        hand_rates_to_msg(hand_rates, msg.twist)
    copy_stamp(stamp, msg.header)
    msg.header.frame_id = frame_id
    return msg


def hand_rates_from_msg(msg):
    """
    Return the hand rates of a ``Twist``, checked.

    ``linear`` has no meaning for a wrist and is ignored.

    :param msg: the message
    :returns: ``(p, q, r)`` (rad/s), a tuple of floats
    :raises MessageError: for a non-finite or implausibly large component
    """
    angular = msg.angular
    rates = (angular.x, angular.y, angular.z)
    if not all_finite(rates):
        raise MessageError(f'hand rates {quote(rates)} are not finite')
    if max(map(abs, rates)) > MAX_HAND_RATE:
        raise MessageError(f'hand rates {quote(rates)} exceed {MAX_HAND_RATE} rad/s')
    return rates


def twist_from_msg(msg):
    """
    Return an arm's twist from a ``Twist``, checked.

    :param msg: the message
    :returns: ``(vx, vy, vz, wx, wy, wz)`` (m/s, rad/s), a tuple of floats
    :raises MessageError: for a non-finite or implausibly large component
    """
    linear, angular = msg.linear, msg.angular
    twist = (linear.x, linear.y, linear.z, angular.x, angular.y, angular.z)
    if not all_finite(twist):
        raise MessageError(f'twist {quote(twist)} is not finite')
    if max(map(abs, twist)) > MAX_HAND_RATE:
        raise MessageError(f'twist {quote(twist)} exceeds {MAX_HAND_RATE} m/s or rad/s')
    return twist


class JointReader:
    """
    Read the wrist's joints from a stream of ``JointState`` messages, checked.

    A driver sends its joints in the same order in every message, so where
    each wrist joint sits is worked out, and checked, when the names change;
    the values are then taken by their place.

    :param joint_map: the robot's wrist joints
    :param field: ``'position'`` (every wrist joint must be named) or
        ``'velocity'`` (a wrist joint not named stands still)
    """

    def __init__(self, joint_map=JointMap(), field='position'):
        self._joint_map = joint_map
        self._field = field
        self._names = None
        self._pick = None
        # the zero joints a 3-axis wrist's vector ends with, when the robot's convention is the
        # package's and the values are taken as they are
        self._missing_joints = ((0.0,) * (len(JOINT_NAMES) - len(joint_map.names))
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
        if self._missing_joints is not None:
            return wrist + self._missing_joints
        return self._from_robot(wrist)

    def _picker(self, names):
        places = {}
        for place, name in enumerate(names):
            if name in self._joint_map.names:
                if name in places:
                    raise MessageError(f'repeated joint name {name!r}')
                places[name] = place
        wrist_names = list(self._joint_map.names)
        missing = [name for name in wrist_names if name not in places]
        if self._field == 'position' and missing:
            # the package's four joints on a 3-axis wrist: the fourth is not in its states
            hint = ('; a 3-axis wrist is configured with three joint_names'
                    if len(wrist_names) == len(JOINT_NAMES) and missing == wrist_names[-1:]
                    else '')
            raise MessageError(f'joint state lacks {quote(missing)} of the joints it drives '
                               f'{quote(wrist_names)} (it names {quote(names)}){hint}')
        if not places:
            raise MessageError(f'rate command names none of the joints it drives '
                               f'{quote(wrist_names)} (it names {quote(names)})')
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


class RateCommand:
    """
    The controller's two rate messages, filled in place for each command.

    :param joint_map: the robot's wrist joints: the names and directions of ``joint_rate_cmd``
    :param output_joints: the velocity controller's joints, in its order, for the array
    """

    def __init__(self, joint_map, output_joints=()):
        self._joint_map = joint_map
        self._output_joints = list(output_joints)
        # set when the robot's convention is the package's: the rates go out as they are
        self._count = len(joint_map.names) if joint_map.identity else None
        # the velocity controller's joints are the wrist's, in its order: the rates as they are
        self._as_they_are = (self._count is not None
                             and self._output_joints == list(joint_map.names))
        self._state = JointState(name=list(joint_map.names))
        self._array = Float64MultiArray()

    def joint_state(self, stamp_ns, rates):
        """
        Return the ``JointState`` of a rate command.

        :param stamp_ns: the stamp (integer ns)
        :param rates: the package's joint rates (rad/s)
        :returns: the refilled message: the robot's rates of its wrist joints
        """
        robot = (self._joint_map.robot_rates(rates) if self._count is None
                 else rates[:self._count])
        stamp = self._state.header.stamp
        stamp.sec, stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        self._state.velocity = array.array('d', robot)
        return self._state

    def array(self, rates):
        """
        Return the ``Float64MultiArray`` of a rate command.

        :param rates: the package's joint rates (rad/s)
        :returns: the refilled message: the robot's rates in the velocity
            controller's joint order, zero for its joints that are not the wrist's
        """
        self._array.data = array.array('d', rates[:self._count] if self._as_they_are
                                       else self._joint_map.output(rates, self._output_joints))
        return self._array


class PlantState:
    """
    The plant's two state messages, filled in place for each step.

    :param joint_map: the robot's wrist joints: the names and convention of ``joint_states``
    """

    def __init__(self, joint_map):
        self._joint_map = joint_map
        # set when the robot's convention is the package's: the values go out as they are
        self._count = len(joint_map.names) if joint_map.identity else None
        self._state = JointState(name=list(joint_map.names))
        self._pose = PoseStamped()

    def joint_state(self, stamp_ns, joints, rates):
        """
        Return the ``JointState`` of a step.

        :param stamp_ns: the step's stamp (integer ns)
        :param joints: the package's joint angles (rad)
        :param rates: the package's joint rates (rad/s)
        :returns: the refilled message: the robot's angles and rates of its wrist joints
        """
        if self._count is None:
            positions = self._joint_map.robot_angles(joints)
            velocities = self._joint_map.robot_rates(rates)
        else:
            positions, velocities = joints[:self._count], rates[:self._count]
        state = self._state
        state.header.stamp.sec, state.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        state.position = array.array('d', positions)
        state.velocity = array.array('d', velocities)
        return state

    def pose(self, stamp_ns, frame_id, position, e):
        """
        Return the ``PoseStamped`` of a step, as :func:`pose_msg` fills it.

        :param stamp_ns: the step's stamp (integer ns)
        :param frame_id: the frame of ``position`` and ``e``
        :param position: 3-vector
        :param e: Euler parameters ``(w, x, y, z)``
        :returns: the refilled message
        """
        pose = self._pose
        pose.header.stamp.sec, pose.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        pose.header.frame_id = frame_id
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = position
        quaternion_to_msg(e, pose.pose.orientation)
        return pose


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

    :param stamp: a ``builtin_interfaces/Time``, or anything with ``sec`` and ``nanosec``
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
