"""
The nodes' hot inputs and outputs, read and written as serialized bytes.

rclpy turns every message it receives into Python objects through the
messages' generated constructors: here a ``JointState`` took 58 µs, a
``PoseStamped`` 93 µs and a ``Twist`` 44 µs, more than the controller's
whole step.  The inputs that arrive every step (``joint_states``,
``joint_rate_cmd``, ``tip_pose``, ``hand_rates``) are therefore subscribed
raw and read here with :mod:`struct` into named tuples shaped like the
messages (``msg.header.stamp.sec``, ``msg.name``, ``msg.pose.position.x``,
...), so the code that checks them takes either.  A subscription reads its
``JointState`` bytes through a :class:`JointStateStream`, which reads a
message laid out as the last one (a driver's next state) in one call.

The wire format is CDR, XCDR version 1, little endian, as rmw_fastrtps,
rmw_cyclonedds and rmw_zenoh write ROS 2 messages: a 4-byte encapsulation
header ``00 01 .. ..``, then the fields in order, each aligned to its size
counted from the end of that header (a ``float64`` to 8, a length to 4); a
string is its length with the terminating NUL, then its bytes and the NUL; a
sequence is its length, then its items, aligned only when there is one.  Bytes
with any other encapsulation go to rclpy's own deserializer, and bytes that
do not hold a whole message are refused with a :class:`MessageError`.

The messages published every step are written here the same way and
published as bytes: filling a message and having rclpy convert and serialize
it took 40 µs for a ``JointState``, one :mod:`struct` call and a raw publish
about 12.  A message's layout (its joint names, how many values) is fixed
when its :class:`Layout` is made, so each write is that one call.
"""

from collections import namedtuple
import functools
import struct

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState


class MessageError(ValueError):
    """A message that cannot be used, with the reason in its text."""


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

_STAMP = struct.Struct('<iI')
_COUNT = struct.Struct('<I')
_SIX = struct.Struct('<6d')
_SEVEN = struct.Struct('<7d')
_FRAME_ID_AT = BODY + _STAMP.size


def _aligned(at, size):
    """Return the first offset from ``at`` on that is aligned to ``size``, counted from BODY."""
    return at + -(at - BODY) % size


def _string(data, at, field='a string'):
    """Return the string ``field`` at ``at`` (aligned to 4) and where the next field may start."""
    at = _aligned(at, 4)
    (length,) = _COUNT.unpack_from(data, at)
    at += 4
    end = at + length
    if end > len(data):
        raise MessageError(f'{field} of {length} bytes runs past the {len(data)}-byte message')
    return data[at:end].rstrip(b'\x00').decode(), end


def _header(data):
    """Return the header at the start of the fields and the offset after it."""
    sec, nanosec = _STAMP.unpack_from(data, BODY)
    frame_id, end = _string(data, _FRAME_ID_AT, 'a frame_id')
    return Header(Time(sec, nanosec), frame_id), end


def _doubles(data, at):
    """Return the float64 sequence at ``at`` and the offset after it."""
    at = _aligned(at, 4)
    (count,) = _COUNT.unpack_from(data, at)
    at += 4
    if not count:
        return (), at
    at = _aligned(at, 8)
    end = at + 8 * count
    if end > len(data):
        raise MessageError(f'{count} float64 values run past the {len(data)}-byte message')
    return struct.unpack_from(f'<{count}d', data, at), end


def _names(data, at):
    """Return the joint names at ``at`` (aligned to 4) and the offset after them."""
    at = _aligned(at, 4)
    (count,) = _COUNT.unpack_from(data, at)
    at += 4
    if 4 * count > len(data) - at:
        raise MessageError(f'{count} joint names cannot fit in a {len(data)}-byte message')
    names = []
    for _ in range(count):
        name, at = _string(data, at, 'a joint name')
        names.append(name)
    return names, at


def _joint_state_and_positions_at(data):
    """Return a joint state and the offset of its first position (or of its velocity count)."""
    header, at = _header(data)
    names, at = _names(data, at)
    position, positions_end = _doubles(data, at)
    velocity, at = _doubles(data, positions_end)
    effort, at = _doubles(data, at)
    view = JointStateView(header, names, position, velocity, effort)
    return view, positions_end - 8 * len(position)


def _joint_state(data):
    return _joint_state_and_positions_at(data)[0]


def _pose(data, at):
    x, y, z, qx, qy, qz, qw = _SEVEN.unpack_from(data, _aligned(at, 8))
    return Pose(Vector3(x, y, z), Quaternion(qx, qy, qz, qw))


def _pose_stamped(data):
    header, at = _header(data)
    return PoseStampedView(header, _pose(data, at))


def _twist(data, at=BODY):
    values = _SIX.unpack_from(data, _aligned(at, 8))
    return TwistView(Vector3(*values[:3]), Vector3(*values[3:]))


def _twist_stamped(data):
    header, at = _header(data)
    return TwistStampedView(header, _twist(data, at))


READERS = {JointState: _joint_state, PoseStamped: _pose_stamped, Twist: _twist,
           TwistStamped: _twist_stamped}
"""The message types read here, and how."""

ENCAPSULATION = LITTLE_ENDIAN_CDR + b'\x00\x00'
"""What the messages written here start with."""


def read(data, message_type, parse=None):
    """
    Return a serialized message as named tuples shaped like the message.

    :param data: the serialized message, as a raw subscription receives it
    :param message_type: one of :data:`READERS`' types
    :param parse: what reads little-endian XCDR1 bytes of the type:
        :data:`READERS`' function by default, or a stream's (:func:`stream_reader`)
    :returns: the named tuples, or the message itself for an encapsulation
        other than little-endian XCDR1
    :raises MessageError: for bytes that do not hold a whole message
    """
    try:
        if data[:2] == LITTLE_ENDIAN_CDR:
            return (parse or READERS[message_type])(data)
        return deserialize_message(data, message_type)
    except (struct.error, UnicodeDecodeError) as error:
        raise MessageError(f'malformed {message_type.__name__} of {len(data)} bytes: {error}')
    except MessageError as error:
        raise MessageError(f'malformed {message_type.__name__}: {error}')
    except Exception as error:  # rclpy's deserializer raises what its C code chose
        raise MessageError(f'{message_type.__name__} of {len(data)} bytes not readable: '
                           f'{error}')


class JointStateStream:
    """
    Read the ``JointState`` bytes of one topic, in one call when the layout repeats.

    A driver sends the same frame, joint names and value counts in every
    message: only the stamp and the values change.  Once a message has been
    read field by field, its bytes from the frame_id to the first position
    are kept, with one :class:`struct.Struct` for the whole message.  A next
    message that holds those same bytes there, is long enough for that
    struct, and has the same velocity and effort counts where the struct
    finds them, has every field where the last one had it: it is read with
    that one call, into what reading it field by field gives.  Any other
    message is read field by field, and its layout is kept in turn.
    """

    def __init__(self):
        self._fixed = None
        self._unpack = None
        self._size = 0
        self._counts = ()
        self._velocity_at = self._effort_at = 0
        self._frame_id = ''
        self._names = ()

    def repeated(self, data):
        """
        Return the values of a message laid out as the last one read, in one call, or None.

        :param data: the serialized message
        :returns: ``(encapsulation, sec, nanosec, *position, velocity count, *velocity,
            effort count, *effort)``, the positions from index 3; None for bytes not laid
            out as the last message :meth:`read` read field by field
        """
        if (self._fixed is not None and len(data) >= self._size
                and data.startswith(self._fixed, _FRAME_ID_AT)
                and data.startswith(LITTLE_ENDIAN_CDR)):
            values = self._unpack(data)
            if (values[self._velocity_at] == self._counts[1]
                    and values[self._effort_at] == self._counts[2]):
                return values
        return None

    def read(self, data):
        """
        Return the joint state in little-endian XCDR1 bytes, as :func:`read` does.

        :param data: the serialized message
        :returns: a :class:`JointStateView`
        :raises MessageError: for bytes that do not hold a whole message
        :raises struct.error: likewise, as :data:`READERS`' functions do
        """
        values = self.repeated(data)
        if values is not None:
            velocity_at, effort_at = self._velocity_at, self._effort_at
            return JointStateView(Header(Time(values[1], values[2]), self._frame_id),
                                  list(self._names), values[3:velocity_at],
                                  values[velocity_at + 1:effort_at], values[effort_at + 1:])
        view, positions_at = _joint_state_and_positions_at(data)
        self._keep_layout(data, view, positions_at)
        return view

    def _keep_layout(self, data, view, positions_at):
        counts = tuple(map(len, (view.position, view.velocity, view.effort)))
        fixed = data[_FRAME_ID_AT:positions_at]
        # a publisher that leaves other bytes in the padding each time keeps its struct
        same_places = (self._fixed is not None and len(fixed) == len(self._fixed)
                       and counts == self._counts)
        if not same_places:
            layout = Layout().skip(len(fixed)).doubles(counts[0], sequence=False)
            packer = layout.doubles(counts[1]).doubles(counts[2]).packer()
            self._unpack, self._size = packer.unpack_from, packer.size
            self._counts = counts
            self._velocity_at = 3 + counts[0]
            self._effort_at = self._velocity_at + 1 + counts[1]
        self._fixed = fixed
        self._frame_id, self._names = view.header.frame_id, tuple(view.name)


def stream_reader(message_type):
    """
    Return what reads one topic's little-endian XCDR1 bytes of a type, for :func:`read`.

    :param message_type: one of :data:`READERS`' types
    :returns: a :class:`JointStateStream`'s read for a ``JointState``, else
        :data:`READERS`' function
    """
    if message_type is JointState:
        return JointStateStream().read
    return READERS[message_type]


NEWEST_ONLY = 1
"""Queue depth of the inputs of every step: a newer message replaces one not yet taken.

A step acts on the newest state or command; one queued behind a newer one is stale, and taking
it only delays the newer one.  ros2_controllers keep the newest command the same way (a realtime
buffer).  Under load this sheds the stale messages instead of carrying a backlog that makes every
later step late."""


def publish_bytes(publisher):
    """
    Return the call that publishes bytes written here on a publisher.

    ``Publisher.publish`` enters the handle and checks the type of what it is
    given before it makes this same call: a fifth of a raw publish, for
    bytes that are known to be bytes.  The call raises, as ``publish`` does,
    once the publisher is destroyed.

    :param publisher: an ``rclpy.publisher.Publisher``
    :returns: a callable taking the serialized message
    """
    return publisher.handle.publish_raw


def subscribe(node, message_type, topic, callback, refuse, qos=NEWEST_ONLY, reader=None):
    """
    Subscribe to a topic raw and hand ``callback`` each message as ``reader`` gives it.

    :param node: the node
    :param message_type: one of :data:`READERS`' types
    :param topic: the topic name
    :param callback: called with each readable message
    :param refuse: called with the :class:`MessageError` of each unreadable one
    :param qos: the subscription's QoS profile or depth
    :param reader: what turns a message's bytes into what ``callback`` takes, raising
        :class:`MessageError` for bytes it cannot use; by default :func:`read`, through a
        stream of the topic's (:func:`stream_reader`)
    :returns: the subscription
    """
    if reader is None:
        reader = functools.partial(read, message_type=message_type,
                                   parse=stream_reader(message_type))

    def on_bytes(data):
        try:
            msg = reader(data)
        except MessageError as error:
            refuse(error)
            return
        callback(msg)

    return node.create_subscription(message_type, topic, on_bytes, qos, raw=True)


def take_waiting(subscription):
    """
    Hand a subscription's callback the message waiting in it, if one is, outside the executor.

    A node whose step must act on an input that arrived just before it calls this: in a
    process whose executor runs late, the input may have reached the subscription with its
    event still queued behind the step's own.  The executor's event then finds nothing to
    take, and no callback runs twice for one message.

    :param subscription: a raw subscription, as :func:`subscribe` makes
    :returns: whether a message was waiting
    """
    with subscription.handle:
        taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
    if taken is None:
        return False
    subscription.callback(taken[0])
    return True


def _padding(offset, size):
    """Return the zero bytes that align a field written at ``offset`` (from BODY) to ``size``."""
    return b'\x00' * (-offset % size)


def _string_bytes(text):
    """Return a string field's CDR bytes: its length with the NUL, the UTF-8 text, the NUL."""
    data = text.encode() + b'\x00'
    return _COUNT.pack(len(data)) + data


class Layout:
    """
    A message's CDR layout, built field by field: one :class:`struct.Struct` packs it.

    :param stamped: whether the message starts with a ``std_msgs/Header``,
        whose stamp is then the first two values to pack and its frame_id
        the next field to add
    """

    def __init__(self, stamped=True):
        self._format = ['<4s']
        self._offset = 0
        if stamped:
            self._format.append('iI')
            self._offset = 8

    def _align(self, size):
        gap = -self._offset % size
        if gap:
            self._format.append(f'{gap}x')
            self._offset += gap

    def _fixed(self, data):
        self._format.append(f'{len(data)}s')
        self._offset += len(data)
        return data

    def skip(self, size):
        """
        Add ``size`` bytes that are neither packed nor unpacked.

        :param size: how many
        :returns: self
        """
        self._format.append(f'{size}x')
        self._offset += size
        return self

    def string(self, text):
        """
        Add a string field whose value is fixed now.

        :param text: the string
        :returns: the bytes to pack for it, after its alignment
        """
        self._align(4)
        return self._fixed(_string_bytes(text))

    def strings(self, texts):
        """
        Add a string sequence field whose value is fixed now.

        :param texts: the strings
        :returns: the bytes to pack for it, after its alignment
        """
        self._align(4)
        field = bytearray(_COUNT.pack(len(texts)))
        for text in texts:
            field += _padding(self._offset + len(field), 4)
            field += _string_bytes(text)
        return self._fixed(bytes(field))

    def doubles(self, count, sequence=True):
        """
        Add ``count`` float64 values, packed as arguments.

        :param count: how many
        :param sequence: whether they are a sequence field: its length comes first
        :returns: self
        """
        if sequence:
            self._align(4)
            self._format.append('I')
            self._offset += 4
        if count:
            self._align(8)
            self._format.append(f'{count}d')
            self._offset += 8 * count
        return self

    def packer(self):
        """
        Return the layout's packer.

        :returns: a :class:`struct.Struct`; pack :data:`ENCAPSULATION` first,
            then the stamp, then each field's value in order
        """
        return struct.Struct(''.join(self._format))


class JointStateWriter:
    """
    ``JointState`` bytes for a fixed list of names, with positions, velocities or both.

    :param names: the joint names
    :param position: whether the message carries positions (one per name)
    :param velocity: whether it carries velocities (one per name)
    """

    def __init__(self, names, position=True, velocity=True):
        layout = Layout()
        self._prefix = (layout.string(''), layout.strings(list(names)))
        self._counts = [len(names) if present else 0 for present in (position, velocity)]
        for count in (*self._counts, 0):
            layout.doubles(count)
        self._packer = layout.packer()

    def write(self, sec, nanosec, position=(), velocity=()):
        """
        Return the message's bytes.

        :param sec: the stamp's seconds
        :param nanosec: the stamp's nanoseconds
        :param position: the positions, if the layout has them
        :param velocity: the velocities, if the layout has them
        :returns: bytes, ready for a raw publish
        """
        return self._packer.pack(ENCAPSULATION, sec, nanosec, *self._prefix,
                                 self._counts[0], *position, self._counts[1], *velocity, 0)

    def velocities_packer(self):
        """
        Return :meth:`write` for velocities alone as one ``struct`` call, for a hot path.

        ``pack(ENCAPSULATION, sec, nanosec, *leading, *velocity, 0)`` (the last
        value is the count of efforts) gives the bytes of ``write(sec, nanosec,
        velocity=velocity)``.  After an idle wait each Python call and each
        object looked up costs about half a microsecond, and the controller
        writes a command on every state.

        :returns: ``(pack, leading)``
        :raises ValueError: for a layout with positions
        """
        if self._counts[0]:
            raise ValueError('the layout carries positions: use write()')
        return self._packer.pack, (*self._prefix, 0, self._counts[1])


class StampedWriter:
    """
    The bytes of a header and float64 fields: ``PoseStamped`` (7) or ``TwistStamped`` (6).

    The packer is made again when the frame changes, which a parameter may do.

    :param count: how many float64 values follow the header
    """

    def __init__(self, count):
        self._count = count
        self._frame_id = None
        self._packer = self._frame = None

    def write(self, sec, nanosec, frame_id, values):
        """
        Return the message's bytes.

        :param sec: the stamp's seconds
        :param nanosec: the stamp's nanoseconds
        :param frame_id: the header's frame
        :param values: the float64 fields in order (for a pose: position x, y,
            z, then orientation x, y, z, w)
        :returns: bytes, ready for a raw publish
        """
        if frame_id != self._frame_id:
            layout = Layout()
            self._frame = layout.string(frame_id)
            self._packer = layout.doubles(self._count, sequence=False).packer()
            self._frame_id = frame_id
        return self._packer.pack(ENCAPSULATION, sec, nanosec, self._frame, *values)


TWIST = Layout(stamped=False).doubles(6, sequence=False).packer()
"""A ``Twist``'s packer: :data:`ENCAPSULATION`, then linear x, y, z, angular x, y, z."""


def _put_string(body, text):
    body += _padding(len(body), 4)
    body += _string_bytes(text)


def _put_count(body, count):
    body += _padding(len(body), 4)
    body += _COUNT.pack(count)


def diagnostics(sec, nanosec, level, name, message, hardware_id, values):
    """
    Return a ``DiagnosticArray`` of one status, serialized.

    Every field after the stamp is a string or a count, so the message is
    written field by field; the alignments count from after the encapsulation.

    :param sec: the stamp's seconds
    :param nanosec: the stamp's nanoseconds
    :param level: the status level, 0 to 3
    :param name: the status name
    :param message: the status message
    :param hardware_id: the status hardware id
    :param values: ``(key, value)`` pairs of strings
    :returns: bytes, ready for a raw publish
    """
    body = bytearray(_STAMP.pack(sec, nanosec))
    _put_string(body, '')
    _put_count(body, 1)
    body.append(level)
    for text in (name, message, hardware_id):
        _put_string(body, text)
    _put_count(body, len(values))
    for key, value in values:
        _put_string(body, key)
        _put_string(body, value)
    return ENCAPSULATION + bytes(body)
