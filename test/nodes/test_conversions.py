"""Message conversions: field order, units and the diagnostics every node publishes."""

import math

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
import pytest
from rclpy.node import Node
from sensor_msgs.msg import JointState

from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.core.kinematics import hand_quaternion
from wrist_singularity.core.monitor import LEVEL_WARN, Report
from wrist_singularity.nodes.conversions import (JointReader, MessageError, PlantState,
                                                 pose_from_msg, pose_msg, quaternion_from_msg,
                                                 quaternion_to_msg, RateCommand, stamp_ns,
                                                 time_msg)
from wrist_singularity.nodes.diagnostics import diagnostic_array, report_text


def test_quaternion_order_changes_only_here():
    e = np.array(hand_quaternion((0.3, -0.2, 0.5, 0.1)))
    msg = quaternion_to_msg(e)
    assert (msg.x, msg.y, msg.z, msg.w) == tuple(float(c) for c in (e[1], e[2], e[3], e[0]))
    np.testing.assert_array_equal(quaternion_from_msg(msg), e)


def test_a_pose_round_trips():
    e = np.array(hand_quaternion((0.3, -0.2, 0.5, 0.1)))
    position, back = pose_from_msg(pose_msg(time_msg(5), 'forearm', (1.0, 2.0, 3.0), e))
    np.testing.assert_array_equal(position, (1.0, 2.0, 3.0))
    np.testing.assert_allclose(back, e, atol=1e-15)


def test_stamps_in_integer_nanoseconds():
    assert stamp_ns(Time(sec=3, nanosec=7)) == 3_000_000_007
    assert stamp_ns(time_msg(1_765_000_000_123_456_789)) == 1_765_000_000_123_456_789


@pytest.mark.parametrize('value, text', [
    (None, ''), (True, 'true'), (False, 'false'), (math.pi, '3.14159'), (1e-12, '1e-12'),
    (3, '3'), ('psi', 'psi')])
def test_reported_values_as_text(value, text):
    assert report_text(value) == text


def test_a_report_becomes_one_diagnostic_status_named_after_the_node(context):
    report = Report(LEVEL_WARN, 'approaching the singularity',
                    {'policy': 'scaled', 'singularity_margin': 0.2, 'position_limited_joint': ''})
    node = Node('controller', namespace='/left', context=context)
    try:
        array = diagnostic_array(2_000_000_000, node, 'wrist singularity', report)
    finally:
        node.destroy_node()
    assert array.header.stamp.sec == 2
    status, = array.status
    assert status.level == DiagnosticStatus.WARN
    # two wrists in one domain are told apart by name and hardware id
    assert status.name == '/left/controller: wrist singularity'
    assert status.hardware_id == '/left/wrist'
    assert status.message == 'approaching the singularity'
    assert [(kv.key, kv.value) for kv in status.values] == [
        ('policy', 'scaled'), ('singularity_margin', '0.2'), ('position_limited_joint', '')]


def test_the_rate_command_is_the_robots_convention_refilled_in_place():
    command = RateCommand(JointMap(('a', 'b', 'c'), (0.5, 0.0, 0.0), (1, -1, 1)),
                          ('elbow', 'c', 'a', 'b'))
    first = command.joint_state(5, (0.1, 0.2, 0.3, 0.0))
    assert list(first.name) == ['a', 'b', 'c'] and list(first.velocity) == [0.1, -0.2, 0.3]
    assert list(first.position) == [] and first.header.stamp.nanosec == 5
    second = command.joint_state(4_000_000_007, (1.0, 2.0, 3.0, 0.0))
    assert second is first and list(second.velocity) == [1.0, -2.0, 3.0]
    assert (second.header.stamp.sec, second.header.stamp.nanosec) == (4, 7)
    assert list(command.array((1.0, 2.0, 3.0, 0.0)).data) == [0.0, 3.0, 1.0, -2.0]


def test_the_plant_state_is_what_the_message_functions_build():
    messages = PlantState(JointMap(('a', 'b', 'c', 'd')))
    state = messages.joint_state(3, (0.1, 0.2, 0.3, 0.4), (1.0, 2.0, 3.0, 4.0))
    assert list(state.name) == ['a', 'b', 'c', 'd'] and state.header.stamp.nanosec == 3
    assert list(state.position) == [0.1, 0.2, 0.3, 0.4]
    assert list(state.velocity) == [1.0, 2.0, 3.0, 4.0] and list(state.effort) == []
    turned = PlantState(JointMap(('a', 'b', 'c'), (0.5, 0.0, 0.0), (1, -1, 1)))
    state = turned.joint_state(3, (0.1, 0.2, 0.3, 0.0), (1.0, 2.0, 3.0, 0.0))
    assert list(state.name) == ['a', 'b', 'c']
    np.testing.assert_allclose(state.position, [0.6, -0.2, 0.3])
    assert list(state.velocity) == [1.0, -2.0, 3.0]
    e = (0.5, 0.5, -0.5, 0.5)
    for frame_id in ('forearm', 'tool0', 'forearm'):
        assert messages.pose(5, frame_id, (1.0, 2.0, 3.0), e) == \
            pose_msg(time_msg(5), frame_id, (1.0, 2.0, 3.0), e)


def joint_state(names, values, field='position'):
    return JointState(name=list(names), **{field: [float(v) for v in values]})


def test_a_joint_reader_follows_a_stream_whose_layout_changes():
    reader = JointReader(JointMap(('w1', 'w2', 'w3'), (0.0, 0.5, 0.0), (1, -1, 1)))
    expected = [0.1, 0.3, 0.3, 0.0]  # w2: -1 * (0.2 - 0.5)
    np.testing.assert_allclose(reader.read(joint_state(('w1', 'w2', 'w3'), (0.1, 0.2, 0.3))),
                               expected)
    arm = ('elbow', 'w3', 'w1', 'w2')
    np.testing.assert_allclose(reader.read(joint_state(arm, (9.0, 0.3, 0.1, 0.2))), expected)
    with pytest.raises(MessageError, match="repeated joint name 'w1'"):
        reader.read(joint_state(('w1', 'w1', 'w3'), (0.0, 0.0, 0.0)))
    with pytest.raises(MessageError, match='lacks'):
        reader.read(joint_state(('w1', 'w3'), (0.0, 0.0)))
    # the layout the reader knows is still checked value by value
    with pytest.raises(MessageError, match='position of w3 is nan, not finite'):
        reader.read(joint_state(arm, (9.0, math.nan, 0.1, 0.2)))
    with pytest.raises(MessageError, match='4 names but 3 position values'):
        reader.read(joint_state(arm, (9.0, 0.3, 0.1)))
    # a joint that is not the wrist's may be anything
    np.testing.assert_allclose(reader.read(joint_state(arm, (math.nan, 0.3, 0.1, 0.2))),
                               expected)


def test_a_rate_reader_stands_unnamed_wrist_joints_still():
    reader = JointReader(JointMap(('w1', 'w2', 'w3', 'w4'), (0.0,) * 4, (1, -1, 1, 1)),
                         'velocity')
    np.testing.assert_allclose(reader.read(joint_state(('w2',), (0.4,), 'velocity')),
                               [0.0, -0.4, 0.0, 0.0])
    np.testing.assert_allclose(
        reader.read(joint_state(('w4', 'w3', 'w2', 'w1'), (4.0, 3.0, 2.0, 1.0), 'velocity')),
        [1.0, -2.0, 3.0, 4.0])
    with pytest.raises(MessageError, match='names none of the joints it drives'):
        reader.read(joint_state(('elbow',), (1.0,), 'velocity'))


def test_a_missing_joint_is_named_with_the_hint_only_where_it_applies():
    four = JointReader(JointMap(('w1', 'w2', 'w3', 'w4'), (0.0,) * 4, (1, 1, 1, 1)))
    with pytest.raises(MessageError, match=r"lacks \['w4'\] .*configured with three"):
        four.read(joint_state(('w1', 'w2', 'w3'), (0.0, 0.0, 0.0)))
    # before: an arm's missing joints were called the wrist's, with the 3-axis wrist's hint
    names = tuple(f'joint_{k}' for k in range(1, 7))
    arm = JointReader(JointMap(names, (0.0,) * 6, (1,) * 6))
    with pytest.raises(MessageError) as refused:
        arm.read(joint_state(names[:1], (0.0,)))
    assert 'of the joints it drives' in str(refused.value)
    assert 'wrist' not in str(refused.value)
