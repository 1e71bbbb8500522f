"""
A node that records the loop's topics as serialized messages.

It keeps what a rosbag2 recorder keeps: topic, type, receive time (the
node's clock, so simulated time when ``use_sim_time`` is set) and the CDR
bytes as rclpy received them.  :func:`trajectory_from_recording` turns the
recorded messages into the same :class:`~wrist_singularity.core.simulation.Trajectory`
as the ROS-free simulation, so both are summarised by one code path.
"""

from dataclasses import dataclass
from functools import partial

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
import numpy as np
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from wrist_singularity.core.analysis import first_commanded
from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.simulation import Trajectory
from wrist_singularity.core.wrist import PAPER_WRIST
from wrist_singularity.nodes.conversions import (hand_rates_from_msg, joint_positions_from_msg,
                                                 joint_rates_from_msg, stamp_ns, vector_from_msg)

LOOP_TOPICS = {
    'joint_states': JointState,
    'tip_pose': PoseStamped,
    'joint_rate_cmd': JointState,
    'hand_rates': Twist,
    '/diagnostics': DiagnosticArray,
}
"""The loop's topics and their message classes, in the order of one loop step.

The recorder subscribes in this order, so messages that arrive together are
recorded cause before effect.
"""


@dataclass(frozen=True)
class RecordedMessage:
    """
    One received message.

    :param topic: the topic name as subscribed
    :param msg_type: the message class
    :param time_ns: receive time on the recorder's clock (ns)
    :param data: the serialized (CDR) bytes
    """

    topic: str
    msg_type: type
    time_ns: int
    data: bytes

    def message(self):
        """
        Return the deserialized message.

        :returns: an instance of ``msg_type``
        """
        return deserialize_message(self.data, self.msg_type)


class RecorderNode(Node):
    """
    Subscribe to topics and keep every message received, serialized.

    :param topics: topic name to message class (default: the loop's)
    :param kwargs: passed to ``rclpy.node.Node``
    """

    def __init__(self, topics=None, **kwargs):
        kwargs.setdefault('node_name', 'recorder')
        super().__init__(**kwargs)
        self.topics = dict(LOOP_TOPICS if topics is None else topics)
        self.messages = []
        for topic, msg_type in self.topics.items():
            self.create_subscription(msg_type, topic, partial(self._store, topic, msg_type),
                                     100, raw=True)

    def _store(self, topic, msg_type, data):
        self.messages.append(RecordedMessage(topic, msg_type,
                                             self.get_clock().now().nanoseconds, data))

    def clear(self):
        """Forget the messages recorded so far."""
        self.messages = []

    def of_topic(self, topic):
        """
        Return the deserialized messages of one topic, in arrival order.

        :param topic: topic name as subscribed
        :returns: list of ``(time_ns, message)``
        """
        return [(m.time_ns, m.message()) for m in self.messages if m.topic == topic]


def diagnostic_reports(recorded):
    """
    Return every status in recorded ``/diagnostics`` messages as ``(name, values)``.

    :param recorded: ``(time_ns, DiagnosticArray)`` pairs, as :meth:`RecorderNode.of_topic`
        returns them
    :returns: list of ``(name, {key: value})``, values as the text they were sent as
    """
    return [(status.name, {kv.key: kv.value for kv in status.values})
            for _, array in recorded for status in array.status]


def trajectory_from_recording(policy, messages, wrist=PAPER_WRIST, from_path_start=False):
    """
    Rebuild a run's trajectory from its recorded messages.

    One row per joint state, at the state's stamp; the row's command is the
    ``joint_rate_cmd`` stamped with the same time (the controller copies the
    stamp), its hand rates the last ``hand_rates`` received before that
    state, which is what the controller stepped with (a Twist has no stamp).
    The hand rates the command produces come from the forward Jacobian, and
    the scale factor is their size over the commanded one's.

    :param policy: the policy's name, for the record
    :param messages: iterable of :class:`RecordedMessage`, in arrival order
    :param wrist: the wrist's geometry, for the forward Jacobian
    :param from_path_start: begin at the state before the first hand rates
        commanded (the state the first moving command answers), not at the
        first state recorded: a run then does not depend on how many idle
        steps were recorded before its path started
    :returns: a :class:`~wrist_singularity.core.simulation.Trajectory`;
        times in seconds from its first row, taken from whole nanoseconds
    """
    states, tips, commands, hand_rates = {}, {}, {}, {}
    latest_hand_rates = np.zeros(3)
    # the nodes' own names, as many as the wrist has joints
    joint_map = JointMap(JOINT_NAMES if wrist.redundant else JOINT_NAMES[:3])
    for record in messages:
        msg = record.message()
        if record.topic == 'hand_rates':
            latest_hand_rates = hand_rates_from_msg(msg)
        elif record.topic == 'joint_states':
            stamp = stamp_ns(msg.header.stamp)
            states[stamp] = joint_positions_from_msg(msg, joint_map)
            hand_rates[stamp] = latest_hand_rates
        elif record.topic == 'tip_pose':
            tips[stamp_ns(msg.header.stamp)] = vector_from_msg(msg.pose.position)
        elif record.topic == 'joint_rate_cmd':
            commands[stamp_ns(msg.header.stamp)] = joint_rates_from_msg(msg, joint_map)
    times = sorted(t for t in states if t in tips)
    if from_path_start and times:
        commanded = first_commanded([hand_rates[t] for t in times])
        if commanded is not None:
            times = times[max(0, commanded - 1):]
    if not times:
        return Trajectory(policy)
    joints = np.array([states[t] for t in times])
    joint_rate_cmd = np.array([commands.get(t, np.zeros(4)) for t in times])
    hand_rate_cmd = np.array([hand_rates.get(t, np.zeros(3)) for t in times])
    hand_rate_out = np.array([wrist.hand_rates(q, u)
                              for q, u in zip(joints, joint_rate_cmd)])
    commanded = np.linalg.norm(hand_rate_cmd, axis=1)
    produced = np.linalg.norm(hand_rate_out, axis=1)
    scale = np.divide(produced, commanded, out=np.ones(len(times)), where=commanded > 0)
    return Trajectory(
        policy,
        time=(np.array(times) - times[0]) * 1e-9,
        joints=joints,
        joint_rate_cmd=joint_rate_cmd,
        hand_rate_cmd=hand_rate_cmd,
        hand_rate_out=hand_rate_out,
        scale=np.minimum(scale, 1.0),
        tip=np.array([tips[t] for t in times]),
    )
