"""
rosbag2 bags of the loop: written with the ``rosbags`` library, read back raw.

Writing: rosbag2 metadata version 9 (what Jazzy writes) with MCAP storage
(Jazzy's default), one connection per topic with the ROS 2 Jazzy message
definition and RIHS01 type hash, CDR serialization, the publishers' offered
QoS profile (reliable, volatile, keep-last 10) and each message's receive
time as its bag time stamp (ns).  The bytes are rclpy's own CDR, unchanged.

Reading: any rosbag2 bag ``rosbags`` opens (MCAP or sqlite3, metadata 8 or
9), as a real ``ros2 bag record`` makes it.  Messages are deserialized by
rclpy, not by ``rosbags``, whose CDR reader rejects rclpy's padding after an
empty ``float64[]`` (a JointState rate command has an empty ``position``).
Topic names in a bag are absolute; the loop's topics are matched by their
last name segment, so a namespaced recording reads the same.
"""

import importlib
from pathlib import Path

from wrist_singularity.tools.recorder import LOOP_TOPICS, RecordedMessage

OFFERED_DEPTH = 10
"""History depth of every publisher in the loop."""


def type_name(msg_class):
    """
    Return the ROS type name of a message class.

    :param msg_class: e.g. ``geometry_msgs.msg.Twist``
    :returns: e.g. ``'geometry_msgs/msg/Twist'``
    """
    return f"{msg_class.__module__.split('.')[0]}/msg/{msg_class.__name__}"


def message_class(name):
    """
    Return the message class of a ROS type name.

    :param name: e.g. ``'sensor_msgs/msg/JointState'``
    :returns: the class
    :raises ValueError: for a name that is not ``package/msg/Type``
    """
    package, kind, class_name = name.split('/') if name.count('/') == 2 else ('', '', '')
    if kind != 'msg':
        raise ValueError(f"'{name}' is not a message type name")
    return getattr(importlib.import_module(f'{package}.msg'), class_name)


def absolute(topic):
    """
    Return a topic name with a leading slash, as bags store it.

    :param topic: relative or absolute topic name
    :returns: absolute name
    """
    return topic if topic.startswith('/') else '/' + topic


def loop_topic(topic):
    """
    Return the loop's topic name a bag topic stands for, or None.

    :param topic: a bag's topic name, e.g. ``/left_wrist/joint_states``
    :returns: a key of :data:`~wrist_singularity.tools.recorder.LOOP_TOPICS` or None
    """
    base = topic.rstrip('/').rsplit('/', 1)[-1]
    for name in LOOP_TOPICS:
        if name.lstrip('/') == base:
            return name
    return None


def offered_qos():
    """
    Return the loop publishers' QoS as a ``rosbags`` profile.

    :returns: a ``rosbags.interfaces.Qos``
    """
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                    QosReliability, QosTime)
    infinite = QosTime(sec=9223372036, nsec=854775807)
    return Qos(history=QosHistory.KEEP_LAST, depth=OFFERED_DEPTH,
               reliability=QosReliability.RELIABLE, durability=QosDurability.VOLATILE,
               deadline=infinite, lifespan=infinite, liveliness=QosLiveliness.AUTOMATIC,
               liveliness_lease_duration=infinite, avoid_ros_namespace_conventions=False)


def write_bag(path, messages):
    """
    Write recorded messages into a new rosbag2 bag (MCAP, metadata 9).

    :param path: the bag folder to create; it must not exist
    :param messages: iterable of :class:`RecordedMessage`, in time order
    :returns: dict of absolute topic name to message count
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import get_typestore, Stores

    typestore = get_typestore(Stores.ROS2_JAZZY)
    counts = {}
    with Writer(Path(path), version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {}
        for message in messages:
            topic = absolute(message.topic)
            if topic not in connections:
                connections[topic] = writer.add_connection(
                    topic, type_name(message.msg_type), typestore=typestore,
                    offered_qos_profiles=[offered_qos()])
            writer.write(connections[topic], message.time_ns, bytes(message.data))
            counts[topic] = counts.get(topic, 0) + 1
    return counts


def read_bag(path):
    """
    Read the loop's messages from a rosbag2 bag, in time order.

    Topics that are not the loop's are skipped.

    :param path: the bag folder (with ``metadata.yaml``)
    :returns: list of :class:`RecordedMessage` with the loop's topic names
    """
    from rosbags.rosbag2 import Reader

    messages = []
    with Reader(Path(path)) as reader:
        wanted = [c for c in reader.connections if loop_topic(c.topic) is not None]
        classes = {c.id: message_class(c.msgtype) for c in wanted}
        for connection, timestamp, data in reader.messages(connections=wanted):
            messages.append(RecordedMessage(loop_topic(connection.topic),
                                            classes[connection.id], timestamp, bytes(data)))
    return messages
