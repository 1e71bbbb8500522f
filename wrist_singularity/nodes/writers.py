"""
One writer per input: who publishes on a node's inputs, asked before every step.

A second publisher on ``joint_states``, ``hand_rates`` or ``joint_rate_cmd``
(a spoof, a forgotten test node, a second teleop) would have the wrist
follow whichever message came last.  The nodes ask :class:`WriterCheck`
before each step and stand still while an input has more than one.

The fact is the middleware's matched count: a writer is counted from the
moment it can deliver, so not even its first message is stepped on.  It is
read on every call, an rcl call that costs the same however large the graph
is.  The graph, which names the writers for the log and ``/diagnostics``,
is queried only when a count changes or a refresh is asked for.
"""

from typing import Optional

from wrist_singularity.nodes.conversions import quote

UNNAMED_NODE = '_NODE_NAME_UNKNOWN_'
"""The name rmw gives an endpoint whose node it has not yet heard of."""


def node_of(endpoint):
    """
    Return the full name of the node behind a graph endpoint.

    :param endpoint: a ``TopicEndpointInfo`` from ``get_publishers_info_by_topic``
    :returns: e.g. ``/left/plant``
    """
    if endpoint.node_name == UNNAMED_NODE:
        # the middleware matched the writer before its node's name reached the graph
        return 'a node not yet named in the graph'
    return endpoint.node_namespace.rstrip('/') + '/' + endpoint.node_name


def writers_of(node, topic, msg_type):
    """
    Return the publishers on a topic that can deliver ``msg_type`` to the node.

    A publisher of another type cannot: the middleware does not match it.

    :param node: the ``rclpy.node.Node``
    :param topic: topic name, relative or absolute
    :param msg_type: the message class the node subscribes with
    :returns: list of ``TopicEndpointInfo``
    """
    wanted = f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"
    return [endpoint for endpoint in
            node.get_publishers_info_by_topic(node.resolve_topic_name(topic))
            if endpoint.topic_type == wanted]


class WriterCheck:
    """
    Which of a node's inputs have more than one publisher that can deliver to it.

    :param node: the ``rclpy.node.Node``
    :param subscriptions: the node's ``rclpy.subscription.Subscription`` objects to watch
    """

    def __init__(self, node, subscriptions):
        self._node = node
        self._subscriptions = tuple(subscriptions)
        # the handles' own counts: a quarter of the cost of Subscription.get_publisher_count,
        # which guards the handle against a destruction from another thread; the nodes check
        # from their callbacks, which never run once the node is destroyed
        self._counters = [subscription.handle.get_publisher_count
                          for subscription in self._subscriptions]
        self._counts = None
        self.problem: Optional[str] = None
        """The last check's sentence naming each crowded input and its writers, or None."""

    def check(self, refresh: bool = False) -> Optional[str]:
        """
        Count the writers of every input again.

        :param refresh: name the writers from the graph again even if no count changed
        :returns: a sentence naming each crowded input and its writers, or None
        """
        counts = [counter() for counter in self._counters]
        if counts != self._counts or (refresh and self.problem):
            self._counts = counts
            self.problem = '; '.join(
                self._crowded(subscription, count)
                for subscription, count in zip(self._subscriptions, counts) if count > 1) or None
        return self.problem

    def _crowded(self, subscription, count):
        topic = subscription.topic_name
        names = sorted(map(node_of, writers_of(self._node, topic, subscription.msg_type)))
        # the graph may not have heard of a writer the middleware has already matched
        unnamed = f' and {count - len(names)} not yet in the graph' if len(names) < count else ''
        return f'{count} publishers on {topic} ({quote(names)}{unnamed})'
