"""Inputs read from their serialized bytes: the same values as rclpy's, or a refusal."""

import math
import struct
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from hypothesis import given, settings, strategies as st
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.nodes import wire
from wrist_singularity.nodes.conversions import JointReader, MessageError

SETTINGS = {'deadline': None, 'max_examples': 300}
# names of every length mod 4 and non-ASCII text, so each string ends at every alignment
TEXT = st.text(alphabet=st.sampled_from('abcxyz_0é→'), max_size=9)
DOUBLE = st.floats(allow_nan=False)
DOUBLES = st.lists(DOUBLE, max_size=6)
SEC = st.integers(-2**31, 2**31 - 1)
NANOSEC = st.integers(0, 2**32 - 1)


def header_fields(msg):
    return msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id


@settings(**SETTINGS)
@given(sec=SEC, nanosec=NANOSEC, frame_id=TEXT, names=st.lists(TEXT, max_size=6),
       position=DOUBLES, velocity=DOUBLES, effort=DOUBLES)
def test_a_joint_state_reads_as_rclpy_wrote_it(sec, nanosec, frame_id, names, position,
                                               velocity, effort):
    msg = JointState(name=names, position=position, velocity=velocity, effort=effort)
    msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = sec, nanosec, frame_id
    view = wire.read(serialize_message(msg), JointState)
    assert isinstance(view, wire.JointStateView)
    assert header_fields(view) == (sec, nanosec, frame_id)
    assert view.name == names
    assert (view.position, view.velocity, view.effort) == (
        tuple(position), tuple(velocity), tuple(effort))


def joint_state_bytes(names, position=(), velocity=(), effort=(), sec=0, frame_id=''):
    msg = JointState(name=list(names), position=list(position), velocity=list(velocity),
                     effort=list(effort))
    msg.header.stamp.sec, msg.header.frame_id = sec, frame_id
    return serialize_message(msg)


# a few layouts, so that a stream both repeats one and changes to another
STREAM_LAYOUT = st.tuples(st.sampled_from(['', 'base']),
                          st.sampled_from([('psi',), ('psi', 'theta', 'phi', 'alpha'), ('é',)]),
                          st.lists(st.integers(0, 2), min_size=3, max_size=3))


@settings(**SETTINGS)
@given(stream=st.lists(st.tuples(STREAM_LAYOUT, SEC, st.integers(0, 50)), max_size=8),
       tail=st.integers(0, 8))
def test_a_stream_of_joint_states_reads_as_each_message_alone(stream, tail):
    reader = wire.JointStateStream()
    for (frame_id, names, counts), sec, seed in stream:
        values = [[seed + k + 0.5 * field for k in range(count * len(names))]
                  for field, count in enumerate(counts)]
        # trailing bytes, as some publishers leave, are not part of the message
        data = joint_state_bytes(names, *values, sec=sec, frame_id=frame_id) + b'\x07' * tail
        assert wire.read(data, JointState, reader.read) == wire.read(data, JointState)


def test_a_stream_reads_a_repeated_layout_in_one_call(monkeypatch):
    names = ('psi', 'theta', 'phi', 'alpha')
    reader = wire.JointStateStream()
    reader.read(joint_state_bytes(names, (0.1, 0.2, 0.3, 0.4), sec=1))
    # only the layout's struct may read the next one
    monkeypatch.setattr(wire, '_joint_state_and_positions_at', None)
    view = reader.read(joint_state_bytes(names, (1.0, 2.0, 3.0, 4.0), sec=2))
    assert (view.header.stamp.sec, view.name) == (2, list(names))
    assert view.position == (1.0, 2.0, 3.0, 4.0)


def test_a_stream_notices_counts_that_moved_within_the_same_length():
    names = ('psi', 'theta')
    reader = wire.JointStateStream()
    first = joint_state_bytes(names, (0.1, 0.2), velocity=(1.0, 2.0))
    moved = joint_state_bytes(names, (0.1, 0.2), effort=(5.0, 6.0))
    assert len(first) == len(moved) and first[:40] == moved[:40]
    reader.read(first)
    view = reader.read(moved)
    assert (view.velocity, view.effort) == ((), (5.0, 6.0))


def test_a_stream_reads_messages_whose_padding_changes_each_time():
    # bytes 17-19 pad the empty frame_id, 42-43 the name 'theta': a publisher may leave anything
    names = ('psi', 'theta', 'phi', 'alpha')
    reader = wire.JointStateStream()
    for k in range(6):
        data = bytearray(joint_state_bytes(names, (0.1 * k, 0.2, 0.3, 0.4), sec=k))
        data[17 + k % 3] = data[42 + k % 2] = 1 + k
        view = reader.read(bytes(data))
        assert view == wire.read(bytes(data), JointState)
        assert (view.header.stamp.sec, view.position[0]) == (k, 0.1 * k)


def test_a_stream_refuses_a_cut_short_message_after_a_whole_one():
    data = joint_state_bytes(('psi', 'theta'), (0.1, 0.2), velocity=(1.0, 2.0))
    reader = wire.JointStateStream()
    wire.read(data, JointState, reader.read)
    with pytest.raises(MessageError, match='JointState'):
        wire.read(data[:-12], JointState, reader.read)


@settings(**SETTINGS)
@given(sec=SEC, nanosec=NANOSEC, frame_id=TEXT, values=st.lists(DOUBLE, min_size=7, max_size=7))
def test_a_pose_reads_as_rclpy_wrote_it(sec, nanosec, frame_id, values):
    msg = PoseStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = sec, nanosec, frame_id
    position, orientation = msg.pose.position, msg.pose.orientation
    (position.x, position.y, position.z,
     orientation.x, orientation.y, orientation.z, orientation.w) = values
    view = wire.read(serialize_message(msg), PoseStamped)
    assert header_fields(view) == (sec, nanosec, frame_id)
    assert tuple(view.pose.position) + tuple(view.pose.orientation) == tuple(values)
    assert view.pose.orientation.w == values[6]


@settings(**SETTINGS)
@given(stamped=st.booleans(), frame_id=TEXT, values=st.lists(DOUBLE, min_size=6, max_size=6))
def test_a_twist_reads_as_rclpy_wrote_it(stamped, frame_id, values):
    msg = TwistStamped() if stamped else Twist()
    twist = msg.twist if stamped else msg
    if stamped:
        msg.header.frame_id = frame_id
    (twist.linear.x, twist.linear.y, twist.linear.z,
     twist.angular.x, twist.angular.y, twist.angular.z) = values
    view = wire.read(serialize_message(msg), type(msg))
    if stamped:
        assert view.header.frame_id == frame_id
        view = view.twist
    assert tuple(view.linear) + tuple(view.angular) == tuple(values)


def test_a_big_endian_message_goes_to_rclpy():
    values = (1.0, 2.0, 3.0, 0.25, -0.5, 4.0)
    msg = wire.read(b'\x00\x00\x00\x00' + struct.pack('>6d', *values), Twist)
    assert isinstance(msg, Twist)
    assert (msg.angular.x, msg.angular.y, msg.angular.z) == values[3:]


@pytest.mark.parametrize('message', [
    JointState(name=['psi', 'theta', 'phi', 'alpha'], position=[0.1, 0.2, 0.3, 0.4],
               velocity=[1.0, 2.0, 3.0, 4.0]),
    PoseStamped(), Twist(), TwistStamped()], ids=lambda message: type(message).__name__)
def test_every_cut_short_message_is_refused(message):
    data = serialize_message(message)
    whole = wire.read(data, type(message))
    for length in range(len(data)):
        try:
            part = wire.read(data[:length], type(message))
        except MessageError as error:
            assert type(message).__name__ in str(error)
            continue
        # a cut in the trailing padding loses nothing: the same values
        assert part == whole, f'{length} of {len(data)} bytes read as {part}'


@pytest.mark.parametrize('count_at, what', [(20, 'joint names'), (32, 'float64')])
def test_a_huge_count_is_refused_without_reading_on(count_at, what):
    # psi only: the name count sits at byte 20 of the message and the positions' at 32
    data = bytearray(serialize_message(JointState(name=['psi'], position=[0.5])))
    data[count_at:count_at + 4] = struct.pack('<I', 2**32 - 1)
    with pytest.raises(MessageError, match=what):
        wire.read(bytes(data), JointState)


@settings(**SETTINGS)
@given(data=st.binary(max_size=200))
def test_random_bytes_read_or_are_refused(data):
    for message_type in wire.READERS:
        try:
            wire.read(data, message_type)
        except MessageError:
            pass


def test_a_joint_state_read_from_bytes_reads_as_the_message_does():
    msg = JointState(name=['elbow', 'alpha', 'phi', 'theta', 'psi'],
                     position=[9.0, 0.4, 0.3, 0.2, 0.1])
    view = wire.read(serialize_message(msg), JointState)
    reader = JointReader()
    assert reader.read(view) == reader.read(msg) == (0.1, 0.2, 0.3, 0.4)
    msg.position[1] = math.inf
    with pytest.raises(MessageError, match='alpha is inf'):
        reader.read(wire.read(serialize_message(msg), JointState))


# joint names a driver may send: all four, three, some missing, one repeated, arm joints among
WRIST_NAMES = st.sampled_from([('psi', 'theta', 'phi', 'alpha'), ('alpha', 'phi', 'theta', 'psi'),
                               ('elbow', 'psi', 'theta', 'phi'), ('psi', 'theta'),
                               ('psi', 'psi', 'theta', 'phi'), ('elbow',)])
VALUE = st.sampled_from([0.0, 0.25, -1.5, 3.0, math.nan, math.inf])


def read_or_refusal(read, *args):
    try:
        return read(*args)
    except MessageError as error:
        return str(error)


@settings(**SETTINGS)
@given(field=st.sampled_from(['position', 'velocity']), mapped=st.booleans(),
       stream=st.lists(st.tuples(WRIST_NAMES, st.lists(VALUE, min_size=4, max_size=4),
                                 st.booleans(), SEC), min_size=1, max_size=8))
def test_a_joint_reader_reads_a_stream_of_bytes_as_each_message_alone(field, mapped, stream):
    joint_map = (JointMap(('psi', 'theta', 'phi', 'alpha'), (0.0, 0.5, 0.0, 0.0), (1, -1, 1, 1))
                 if mapped else JointMap())
    reader = JointReader(joint_map, field)
    for names, values, with_positions, sec in stream:
        fields = {field: values[:len(names)]}
        if field == 'velocity' and with_positions:
            fields['position'] = [0.5] * len(names)  # a rate command may carry positions too
        data = joint_state_bytes(names, sec=sec, **fields)
        alone = read_or_refusal(JointReader(joint_map, field).read,
                                deserialize_message(data, JointState))
        expected = alone if isinstance(alone, str) else (sec, 0, alone)
        assert read_or_refusal(reader.read_bytes, data) == expected


def test_a_joint_reader_reads_a_repeated_layout_from_bytes_in_one_call(monkeypatch):
    names = ('elbow', 'alpha', 'phi', 'theta', 'psi')
    reader = JointReader()
    reader.read_bytes(joint_state_bytes(names, (9.0, 0.4, 0.3, 0.2, 0.1), sec=1))
    # neither the field-by-field reading nor the message's reader may run again
    monkeypatch.setattr(wire, '_joint_state_and_positions_at', None)
    monkeypatch.setattr(reader, 'read', None)
    assert reader.read_bytes(joint_state_bytes(names, (8.0, 4.0, 3.0, 2.0, 1.0), sec=2)) == \
        (2, 0, (1.0, 2.0, 3.0, 4.0))


def test_a_joint_reader_takes_no_other_encapsulation_for_the_layout_it_knows(monkeypatch):
    little = joint_state_bytes(('psi', 'theta', 'phi', 'alpha'), (0.1, 0.2, 0.3, 0.4), sec=1)
    reader = JointReader()
    assert reader.read_bytes(little) == (1, 0, (0.1, 0.2, 0.3, 0.4))
    # the same bytes after another encapsulation header are rclpy's to read, not the layout's
    handed = []
    monkeypatch.setattr(wire, 'deserialize_message',
                        lambda data, msg_type: handed.append(data) or deserialize_message(
                            b'\x00\x01' + data[2:], msg_type))
    other = b'\x00\x03' + little[2:]
    assert reader.read_bytes(other) == (1, 0, (0.1, 0.2, 0.3, 0.4))
    assert handed == [other]
    assert reader.read_bytes(little) == (1, 0, (0.1, 0.2, 0.3, 0.4)) and handed == [other]


@settings(**SETTINGS)
@given(sec=SEC, nanosec=NANOSEC, names=st.lists(TEXT, max_size=6), fields=st.sampled_from(
    [(True, True), (False, True), (True, False)]), data=st.data())
def test_joint_state_bytes_read_back_through_rclpy(sec, nanosec, names, fields, data):
    values = [tuple(data.draw(st.lists(DOUBLE, min_size=len(names), max_size=len(names))))
              if present else () for present in fields]
    writer = wire.JointStateWriter(names, *fields)
    msg = deserialize_message(writer.write(sec, nanosec, *values), JointState)
    assert header_fields(msg) == (sec, nanosec, '')
    assert list(msg.name) == names
    assert (tuple(msg.position), tuple(msg.velocity), tuple(msg.effort)) == (*values, ())


@settings(**SETTINGS)
@given(sec=SEC, nanosec=NANOSEC, names=st.lists(TEXT, max_size=6), data=st.data())
def test_the_packer_of_velocities_writes_what_write_does(sec, nanosec, names, data):
    velocity = tuple(data.draw(st.lists(DOUBLE, min_size=len(names), max_size=len(names))))
    writer = wire.JointStateWriter(names, position=False)
    pack, leading = writer.velocities_packer()
    assert (pack(wire.ENCAPSULATION, sec, nanosec, *leading, *velocity, 0)
            == writer.write(sec, nanosec, velocity=velocity))
    with pytest.raises(ValueError, match='positions'):
        wire.JointStateWriter(names or ['a']).velocities_packer()


@settings(**SETTINGS)
@given(sec=SEC, nanosec=NANOSEC, frames=st.lists(TEXT, min_size=1, max_size=3),
       values=st.lists(DOUBLE, min_size=7, max_size=7))
def test_pose_and_twist_bytes_read_back_through_rclpy(sec, nanosec, frames, values):
    poses, twists = wire.StampedWriter(7), wire.StampedWriter(6)
    for frame_id in frames:  # the layout follows a frame that changes
        pose = deserialize_message(poses.write(sec, nanosec, frame_id, values), PoseStamped)
        assert header_fields(pose) == (sec, nanosec, frame_id)
        position, orientation = pose.pose.position, pose.pose.orientation
        assert (position.x, position.y, position.z, orientation.x, orientation.y,
                orientation.z, orientation.w) == tuple(values)
        twist = deserialize_message(twists.write(sec, nanosec, frame_id, values[:6]),
                                    TwistStamped)
        assert header_fields(twist) == (sec, nanosec, frame_id)
        assert (twist.twist.linear.x, twist.twist.angular.z) == (values[0], values[5])
    twist = deserialize_message(wire.TWIST.pack(wire.ENCAPSULATION, *values[:6]), Twist)
    assert (twist.linear.x, twist.linear.y, twist.linear.z, twist.angular.x, twist.angular.y,
            twist.angular.z) == tuple(values[:6])


@settings(**SETTINGS)
@given(sec=SEC, nanosec=NANOSEC, level=st.integers(0, 3),
       texts=st.lists(TEXT, min_size=3, max_size=3),
       values=st.lists(st.tuples(TEXT, TEXT), max_size=5))
def test_diagnostics_bytes_read_back_through_rclpy(sec, nanosec, level, texts, values):
    name, message, hardware_id = texts
    msg = deserialize_message(
        wire.diagnostics(sec, nanosec, level, name, message, hardware_id, values),
        DiagnosticArray)
    assert header_fields(msg) == (sec, nanosec, '')
    status, = msg.status
    assert (status.level, status.name, status.message, status.hardware_id) == (
        bytes([level]), name, message, hardware_id)
    assert [(kv.key, kv.value) for kv in status.values] == values


def wait_and_take(subscription, timeout=2.0):
    """Take a message waiting in a subscription, polling without spinning; return whether."""
    deadline = time.monotonic() + timeout
    while not wire.take_waiting(subscription):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.005)
    return True


def test_a_message_taken_outside_the_executor_is_handed_over_once(each_loop):
    import rclpy

    node = each_loop.add(rclpy.create_node('reader', context=each_loop.context))
    taken, refused = [], []
    subscription = wire.subscribe(node, JointState, 'commands', taken.append, refused.append)
    publisher = node.create_publisher(JointState, 'commands', 1)
    assert each_loop.spin_until(lambda: publisher.get_subscription_count() == 1, 5.0)
    assert not wire.take_waiting(subscription)
    publisher.publish(JointState(name=['psi'], velocity=[0.25]))
    assert wait_and_take(subscription)
    assert [list(msg.velocity) for msg in taken] == [[0.25]]
    # the executor's event for it finds nothing left to take
    each_loop.spin_for(0.2)
    assert len(taken) == 1 and not refused
    assert not wire.take_waiting(subscription)
