"""
Play recorded topics from a rosbag2 bag back into a live system.

Two ways:

* timed, like ``ros2 bag play``: each message at its recorded time offset
  (bag time stamps, ns);
* synchronised to a topic (``--sync joint_states``): the messages recorded
  between the original run's k-th and (k+1)-th joint state are published when
  the live plant's k-th joint state after the start arrives.  This keeps the
  original order of cause and effect, which a timed replay only keeps up to
  the phase between the bag's clock and the live plant's timer.

Publishers use the loop's QoS (reliable, keep-last 10).  Used to feed the
recorded ``hand_rates`` of a run into a fresh controller and plant.
"""

import argparse
from pathlib import Path
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from wrist_singularity.tools.bags import read_bag


class Player(Node):
    """
    Publish a bag's messages on their topics at their recorded pace.

    :param messages: :class:`~wrist_singularity.tools.recorder.RecordedMessage` list
    :param topics: topic names to play (default: all in ``messages``)
    :param sync_topic: play in step with this live topic instead of by time
    :param kwargs: passed to ``rclpy.node.Node``
    """

    def __init__(self, messages, topics=None, sync_topic=None, **kwargs):
        kwargs.setdefault('node_name', 'player')
        super().__init__(**kwargs)
        wanted = set(topics) if topics else {m.topic for m in messages}
        self.queue = [m for m in messages if m.topic in wanted]
        self._topic_publishers = {topic: self.create_publisher(
            next(m.msg_type for m in self.queue if m.topic == topic), topic, 10)
            for topic in {m.topic for m in self.queue}}
        self._origin_wall = None
        self._origin_bag = self.queue[0].time_ns if self.queue else 0
        self.published = 0
        self._groups = None
        if sync_topic is not None:
            self._groups = self._group_by(messages, sync_topic, wanted)
            sync_class = next(m.msg_type for m in messages if m.topic == sync_topic)
            self.create_subscription(sync_class, sync_topic, self._on_sync, 10)
            self._sync_count = None

    @staticmethod
    def _group_by(messages, sync_topic, wanted):
        groups, current = [], None
        for message in messages:
            if message.topic == sync_topic:
                current = []
                groups.append(current)
            elif message.topic in wanted and current is not None:
                current.append(message)
        return groups

    def _on_sync(self, msg):
        if self._sync_count is None:
            return
        if self._sync_count < len(self._groups):
            for message in self._groups[self._sync_count]:
                self._topic_publishers[message.topic].publish(message.message())
                self.published += 1
        self._sync_count += 1

    @property
    def finished(self):
        """
        Say whether every message has been published.

        :returns: True when done
        """
        if self._groups is not None:
            return self._sync_count is not None and self._sync_count >= len(self._groups)
        return self.published >= len(self.queue)

    def start(self):
        """Start playing from now (timed) or from the next sync message."""
        self._origin_wall = time.monotonic_ns()
        if self._groups is not None:
            self._sync_count = 0

    def play_due(self):
        """
        Publish every message whose time has come.

        :returns: the wall seconds until the next message, or None when done
        """
        if self._groups is not None:
            return None if self.finished else 0.01
        if self._origin_wall is None:
            self.start()
        elapsed = time.monotonic_ns() - self._origin_wall
        while not self.finished:
            message = self.queue[self.published]
            due = message.time_ns - self._origin_bag
            if due > elapsed:
                return (due - elapsed) * 1e-9
            self._topic_publishers[message.topic].publish(message.message())
            self.published += 1
        return None


def play_problem(messages, topics, sync_topic=None):
    """
    Return why a bag's messages cannot be played as asked, or None.

    :param messages: the bag's loop messages (:func:`~wrist_singularity.tools.bags.read_bag`)
    :param topics: the topics to play
    :param sync_topic: the topic to play in step with, or None
    :returns: the reason, naming the bag's topics, or None
    """
    recorded = sorted({message.topic for message in messages})
    missing = [topic for topic in [*topics, *([sync_topic] if sync_topic else [])]
               if topic not in recorded]
    if missing:
        return (f'the bag has no messages on {", ".join(missing)} (its loop topics: '
                f'{", ".join(recorded) or "none"})')
    return None


def main(args=None):
    """
    Play a bag's loop topics.

    :param args: command-line arguments (see ``--help``), or None
    :returns: exit status: 0, or 2 when the bag or its topics are refused (the reason on
        standard error)
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('bag', type=Path, help='rosbag2 bag folder')
    parser.add_argument('--topics', nargs='+', default=['hand_rates'],
                        help='topics to play (default: hand_rates)')
    parser.add_argument('--sync', metavar='TOPIC',
                        help='play in step with this live topic, e.g. joint_states')
    options, ros_args = parser.parse_known_args(args)
    from rosbags.rosbag2 import ReaderError
    try:
        messages = read_bag(options.bag)
    except (OSError, ValueError, ReaderError) as error:
        print(f'replay: the bag is refused: {error}', file=sys.stderr)
        return 2
    problem = play_problem(messages, options.topics, options.sync)
    if problem:
        print(f'replay: {problem}', file=sys.stderr)
        return 2
    rclpy.init(args=ros_args)
    player = Player(messages, options.topics, options.sync)
    try:
        time.sleep(1.0)  # let subscribers match before the first message
        player.start()
        pace = (f'in step with the live {options.sync}, from its next message' if options.sync
                else 'at their recorded times')
        player.get_logger().info(f'playing {len(player.queue)} messages of '
                                 f'{", ".join(options.topics)} {pace}')
        while rclpy.ok() and not player.finished:
            wait = player.play_due()
            rclpy.spin_once(player, timeout_sec=min(wait or 0.0, 0.01))
        print(f'played {player.published} messages')
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        player.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
