"""
The nodes' hot inputs read straight from their serialized bytes.

rclpy turns every message it receives into Python objects through the
messages' generated constructors: here a ``JointState`` took 58 µs, a
``PoseStamped`` 93 µs and a ``Twist`` 44 µs, more than the controller's
whole step.  The inputs that arrive every step (``joint_states``,
``joint_rate_cmd``, ``tip_pose``, ``hand_rates``) are therefore subscribed
raw and read here with :mod:`struct` into named tuples shaped like the
messages (``msg.header.stamp.sec``, ``msg.name``, ``msg.pose.position.x``,
...), so the code that checks them takes either.

The wire format is CDR, XCDR version 1, little endian, as rmw_fastrtps,
rmw_cyclonedds and rmw_zenoh write ROS 2 messages: a 4-byte encapsulation
header ``00 01 .. ..``, then the fields in order, each aligned to its size
counted from the end of that header (a ``float64`` to 8, a length to 4); a
string is its length with the terminating NUL, then its bytes and the NUL; a
sequence is its length, then its items, aligned only when there is one.  Bytes
with any other encapsulation go to rclpy's own deserializer, and bytes that
do not hold a whole message are refused with a :class:`MessageError`.
"""

from collections import namedtuple
import struct

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from wrist_singularity.nodes.conversions import MessageError

LITTLE_ENDIAN_CDR = b'\x00\x01'
"""The encapsulation read here; the two option bytes after it carry nothing read."""

BODY = 4
"""Where the fields start: alignment counts from here."""

Time = namedtuple('Time', 'sec nanosec')
Header = namedtuple('Header', 'stamp frame_id')
JointStateView = namedtuple('JointStateView', 'header name position velocity effort')
Vector3 = namedtuple('Vector3', 'x y z')
Quaternion = namedtuple('Quaternion', 'x y z w')
Pose = namedtuple('Pose', 'position orientation')
PoseStampedView = namedtuple('PoseStampedView', 'header pose')
TwistView = namedtuple('TwistView', 'linear angular')
TwistStampedView = namedtuple('TwistStampedView', 'header twist')

_STAMP_AND_LENGTH = struct.Struct('<iII')
_COUNT = struct.Struct('<I')
_SIX = struct.Struct('<6d')
_SEVEN = struct.Struct('<7d')


def _string(data, at):
    """Return the string at ``at`` (aligned to 4) and where the next field may start."""
    at += -(at - BODY) % 4
    (length,) = _COUNT.unpack_from(data, at)
    at += 4
    end = at + length
    if end > len(data):
        raise MessageError(f'a string of {length} bytes runs past the {len(data)}-byte message')
    return data[at:end].rstrip(b'\x00').decode(), end


def _header(data):
    """Return the header at the start of the fields and the offset after it."""
    sec, nanosec, length = _STAMP_AND_LENGTH.unpack_from(data, BODY)
    start = BODY + 12
    end = start + length
    if end > len(data):
        raise MessageError(f'a frame_id of {length} bytes runs past the {len(data)}-byte message')
    return Header(Time(sec, nanosec), data[start:end].rstrip(b'\x00').decode()), end


def _doubles(data, at):
    """Return the float64 sequence at ``at`` and the offset after it."""
    at += -(at - BODY) % 4
    (count,) = _COUNT.unpack_from(data, at)
    at += 4
    if not count:
        return (), at
    at += -(at - BODY) % 8
    end = at + 8 * count
    if end > len(data):
        raise MessageError(f'{count} float64 values run past the {len(data)}-byte message')
    return struct.unpack_from(f'<{count}d', data, at), end


def _joint_state(data):
    header, at = _header(data)
    at += -(at - BODY) % 4
    (count,) = _COUNT.unpack_from(data, at)
    at += 4
    if 4 * count > len(data) - at:
        raise MessageError(f'{count} joint names cannot fit in a {len(data)}-byte message')
    names = []
    for _ in range(count):
        name, at = _string(data, at)
        names.append(name)
    position, at = _doubles(data, at)
    velocity, at = _doubles(data, at)
    effort, at = _doubles(data, at)
    return JointStateView(header, names, position, velocity, effort)


def _pose(data, at):
    x, y, z, qx, qy, qz, qw = _SEVEN.unpack_from(data, at + -(at - BODY) % 8)
    return Pose(Vector3(x, y, z), Quaternion(qx, qy, qz, qw))


def _pose_stamped(data):
    header, at = _header(data)
    return PoseStampedView(header, _pose(data, at))


def _twist(data, at=BODY):
    values = _SIX.unpack_from(data, at + -(at - BODY) % 8)
    return TwistView(Vector3(*values[:3]), Vector3(*values[3:]))


def _twist_stamped(data):
    header, at = _header(data)
    return TwistStampedView(header, _twist(data, at))


READERS = {JointState: _joint_state, PoseStamped: _pose_stamped, Twist: _twist,
           TwistStamped: _twist_stamped}
"""The message types read here, and how."""


def read(data, message_type):
    """
    Return a serialized message as named tuples shaped like the message.

    :param data: the serialized message, as a raw subscription receives it
    :param message_type: one of :data:`READERS`' types
    :returns: the named tuples, or the message itself for an encapsulation
        other than little-endian XCDR1
    :raises MessageError: for bytes that do not hold a whole message
    """
    try:
        if data[:2] == LITTLE_ENDIAN_CDR:
            return READERS[message_type](data)
        return deserialize_message(data, message_type)
    except (struct.error, UnicodeDecodeError) as error:
        raise MessageError(f'malformed {message_type.__name__} of {len(data)} bytes: {error}')
    except MessageError as error:
        raise MessageError(f'malformed {message_type.__name__}: {error}')
    except Exception as error:  # rclpy's deserializer raises what its C code chose
        raise MessageError(f'{message_type.__name__} of {len(data)} bytes not readable: '
                           f'{error}')


def subscribe(node, message_type, topic, callback, refuse, qos=10):
    """
    Subscribe to a topic raw and hand ``callback`` each message as :func:`read` gives it.

    :param node: the node
    :param message_type: one of :data:`READERS`' types
    :param topic: the topic name
    :param callback: called with each readable message
    :param refuse: called with the :class:`MessageError` of each unreadable one
    :param qos: the subscription's QoS profile or depth
    :returns: the subscription
    """
    def on_bytes(data):
        try:
            msg = read(data, message_type)
        except MessageError as error:
            refuse(error)
            return
        callback(msg)

    return node.create_subscription(message_type, topic, on_bytes, qos, raw=True)
