"""
One publisher per input: who publishes on a node's inputs, known before every message is used.

A second publisher on ``joint_states``, ``hand_rates`` or ``joint_rate_cmd``
(a spoof, a forgotten test node, a second teleop) would have the wrist
follow whichever message came last.  The nodes subscribe through
:class:`PublisherCheck` and stand still while an input has more than one.

The fact is the middleware's matched count: a publisher is counted from the
moment it can deliver, so not even its first message is used.  The count is
read on every message (``Subscription.get_publisher_count``, about a
microsecond) and when the middleware says it changed (the subscription's
*matched* event); the graph, which names the publishers for the log and
``/diagnostics``, is asked only when a count changes or a refresh is asked for.

A publisher of another type on an input (a ``TwistStamped`` where the
controller takes ``Twist``) is never matched, so nothing of it arrives and no
event says it is there.  The graph names it: :meth:`PublisherCheck.check_types`,
called for each node's once-a-second report, warns of it once, with the type
the input takes, and says when it has gone.

A process that is killed cannot say it left: its publishers stay matched
until its DDS participant's lease runs out.  Every executable of this
package announces a participant lease of about a second
(:mod:`~wrist_singularity.nodes.entry`), so a killed controller, plant or
command node stops counting within about a second and a restarted one is
followed at once.  Other publishers count for their own lease (Fast DDS's
default is 20 s).
"""

import time
from typing import Callable, List, Optional

from rclpy.duration import Duration
from rclpy.event_handler import SubscriptionEventCallbacks

from wrist_singularity.core.monitor import LEVEL_WARN, Report
from wrist_singularity.nodes.conversions import quote

UNNAMED_NODE = '_NODE_NAME_UNKNOWN_'
"""The name rmw gives an endpoint whose node it has not yet heard of."""

NEWEST_ONLY = 1
"""Queue depth of the inputs of every step: a newer message replaces one not yet taken.

A step acts on the newest state or command; one queued behind a newer one is stale, and taking
it only delays the newer one.  ros2_controllers keep the newest command the same way (a realtime
buffer).  Under load this sheds the stale messages instead of carrying a backlog that makes every
later step late."""


STOP_ACK_TIMEOUT = 0.5
"""Seconds a stopping node waits, in all, for its last messages to be acknowledged."""


def unacknowledged(publishers, timeout=STOP_ACK_TIMEOUT) -> List[str]:
    """
    Wait until every reliable subscriber has acknowledged the publishers' messages, or a timeout.

    The publishers share the one timeout, so a stop on two outputs waits no
    longer than on one.  A middleware that cannot say (the call fails) counts
    as not acknowledging: the stop was sent, its delivery is not known.

    :param publishers: rclpy publishers (None among them is skipped)
    :param timeout: seconds to wait in all
    :returns: the topics of the publishers not acknowledged in time, in order
    """
    deadline = time.monotonic() + timeout
    late = []
    for publisher in publishers:
        if publisher is None:
            continue
        left = max(deadline - time.monotonic(), 0.0)
        try:
            acknowledged = publisher.wait_for_all_acked(Duration(seconds=left))
        except Exception:  # an rmw without the call: the stop is out, not known to be in
            acknowledged = False
        if not acknowledged:
            late.append(publisher.topic_name)
    return late


def warn_unacknowledged(logger, what, publishers) -> List[str]:
    """
    Wait for a stop's messages to be acknowledged (:func:`unacknowledged`); warn of the late ones.

    :param logger: the node's logger
    :param what: what was sent, for the warning (``zero rates``)
    :param publishers: the publishers it was sent on
    :returns: the topics not acknowledged in time
    """
    late = unacknowledged(publishers)
    if late:
        logger.warning(f"{what} on {', '.join(late)} not acknowledged within "
                       f'{STOP_ACK_TIMEOUT} s: a subscriber may not have received the stop')
    return late


def node_of(endpoint):
    """
    Return the full name of the node behind a graph endpoint.

    :param endpoint: a ``TopicEndpointInfo`` from ``get_publishers_info_by_topic``
    :returns: e.g. ``/left/plant``
    """
    if endpoint.node_name == UNNAMED_NODE:
        # the middleware matched the publisher before its node's name reached the graph
        return 'a node not yet named in the graph'
    return endpoint.node_namespace.rstrip('/') + '/' + endpoint.node_name


def type_name(msg_type) -> str:
    """
    Return a message class's type as the graph names it.

    :param msg_type: e.g. ``geometry_msgs.msg.Twist``
    :returns: e.g. ``geometry_msgs/msg/Twist``
    """
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


def publishers_of(node, topic, msg_type, same_type=True):
    """
    Return the publishers on a topic that can deliver ``msg_type`` to the node, or the others.

    A publisher of another type cannot: the middleware does not match it.

    :param node: the ``rclpy.node.Node``
    :param topic: topic name, relative or absolute
    :param msg_type: the message class the node subscribes with
    :param same_type: True for the publishers of ``msg_type``, False for those of another type
    :returns: list of ``TopicEndpointInfo``
    """
    wanted = type_name(msg_type)
    return [endpoint for endpoint in
            node.get_publishers_info_by_topic(node.resolve_topic_name(topic))
            if (endpoint.topic_type == wanted) == same_type]


class PublisherCheck:
    """
    Which of a node's inputs have more than one publisher that can deliver to it.

    :param node: the ``rclpy.node.Node``
    :param on_change: called with the problem before and after each change
        of :attr:`problem` (each a sentence or None), from the executor's
        thread, before any message of a publisher it counts is handed on
    """

    def __init__(self, node, on_change: Callable[[Optional[str], Optional[str]], None]):
        self._node = node
        self._on_change = on_change
        self._subscriptions = []
        self._counts = []
        self._chosen_by = []
        self.problem: Optional[str] = None
        """The sentence naming each crowded input and its publishers, or None."""
        self.mistyped: Optional[str] = None
        """The sentence naming each input's publishers of another type, or None."""

    def subscribe(self, message_type, topic, callback, qos=NEWEST_ONLY, chosen_by=''):
        """
        Subscribe to a topic, counting its publishers before each message is handed on.

        :param message_type: the message class
        :param topic: the topic name
        :param callback: called with each message
        :param qos: the subscription's QoS profile or depth
        :param chosen_by: the parameter that chose the message type, for the warning of a
            publisher of another type; '' if none did
        :returns: the subscription
        """
        index = len(self._subscriptions)

        def counted(msg):
            if self._subscriptions[index].get_publisher_count() != self._counts[index]:
                self.check()
            callback(msg)

        subscription = self._node.create_subscription(
            message_type, topic, counted, qos,
            event_callbacks=SubscriptionEventCallbacks(matched=self._on_matched))
        self._subscriptions.append(subscription)
        self._counts.append(0)
        self._chosen_by.append(chosen_by)
        # publishers matched before the subscription's events were watched
        self.check()
        return subscription

    def check(self, refresh: bool = False) -> Optional[str]:
        """
        Count the publishers of every input again.

        :param refresh: name the publishers from the graph again even if no count changed
        :returns: a sentence naming each crowded input and its publishers, or None
        """
        counts = [subscription.get_publisher_count() for subscription in self._subscriptions]
        if counts != self._counts or (refresh and self.problem):
            self._counts = counts
            before = self.problem
            self.problem = '; '.join(
                self._crowded(subscription, count)
                for subscription, count in zip(self._subscriptions, counts) if count > 1) or None
            if self.problem != before:
                self._on_change(before, self.problem)
        return self.problem

    def reported(self, report: Report) -> Report:
        """
        Return a node's report, raised to WARN and told of any input's publishers of another type.

        :param report: the node's report
        :returns: the same report when there is none
        """
        if not self.mistyped:
            return report
        return Report(max(report.level, LEVEL_WARN), f'{report.message}; {self.mistyped}',
                      report.values)

    def check_types(self) -> Optional[str]:
        """
        Ask the graph for each input's publishers of another type; warn once when they change.

        :returns: the sentence naming them (:attr:`mistyped`), or None
        """
        mistyped = '; '.join(filter(None, (
            self._of_another_type(subscription, chosen_by)
            for subscription, chosen_by in zip(self._subscriptions, self._chosen_by)))) or None
        if mistyped != self.mistyped:
            self.mistyped = mistyped
            if mistyped:
                self._node.get_logger().warning(f'{mistyped}: none of it is received')
            else:
                self._node.get_logger().info('no publisher of another type on the inputs now')
        return mistyped

    def _of_another_type(self, subscription, chosen_by):
        others = publishers_of(self._node, subscription.topic_name, subscription.msg_type,
                               same_type=False)
        if not others:
            return None
        senders = ', '.join(sorted(f'{node_of(endpoint)} sends {endpoint.topic_type}'
                                   for endpoint in others))
        choice = f' ({chosen_by} chooses it, at start)' if chosen_by else ''
        return (f'{subscription.topic_name}: {senders}, where this node takes '
                f'{type_name(subscription.msg_type)}{choice}')

    def _on_matched(self, status):
        # a publisher came or went on one input; the counts are read again rather than summed
        # from the events, which the middleware may merge
        self.check()

    def _crowded(self, subscription, count):
        topic = subscription.topic_name
        names = sorted(map(node_of, publishers_of(self._node, topic, subscription.msg_type)))
        # the graph may not have heard of a publisher the middleware has already matched
        unnamed = f' and {count - len(names)} not yet in the graph' if len(names) < count else ''
        return f'{count} publishers on {topic} ({quote(names)}{unnamed})'
