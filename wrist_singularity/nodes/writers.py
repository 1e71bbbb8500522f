"""
One writer per input: who publishes on a node's inputs, known before every step.

A second publisher on ``joint_states``, ``hand_rates`` or ``joint_rate_cmd``
(a spoof, a forgotten test node, a second teleop) would have the wrist
follow whichever message came last.  The nodes subscribe through
:class:`WriterCheck` and stand still while an input has more than one.

The fact is the middleware's matched count: a writer is counted from the
moment it can deliver, so not even its first message is stepped on.  The
count is read when the middleware says it changed (a subscription's
*matched* event, acted on by :class:`MatchedNow`), not on every step.  Both
executors dispatch that event before the first message of the writer it
announces: the middleware matches a writer before it takes its data, the
EventsExecutor dispatches in the order things came, and rclpy's
SingleThreadedExecutor dispatches ready events (waitables) before ready
subscriptions.  The graph, which names the writers for the log
and ``/diagnostics``, is queried only when a count changes or a refresh is
asked for.
"""

from typing import Callable, Optional

from rclpy.event_handler import EventHandler, QoSPublisherEventType, QoSSubscriptionEventType
from rclpy.subscription import Subscription

from wrist_singularity.nodes import wire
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


class MatchedNow(EventHandler):
    """
    A subscription's or publisher's matched event, acted on the moment the executor takes it.

    rclpy's ``EventHandler`` calls back from ``execute``, which the
    EventsExecutor runs as a task queued behind whatever came meanwhile, such
    as the first message of the writer the event announces.  ``take_data``
    runs when the event is dispatched, under either executor, so the
    callback is called there and ``execute`` has nothing left to do.

    :param endpoint: the ``rclpy`` ``Subscription`` or ``Publisher``
    :param callback: called with the ``rmw_matched_status_t``
    :param callback_group: the callback group the event runs in
    """

    def __init__(self, endpoint, callback, callback_group):
        event_type = (QoSSubscriptionEventType.RCL_SUBSCRIPTION_MATCHED
                      if isinstance(endpoint, Subscription)
                      else QoSPublisherEventType.RCL_PUBLISHER_MATCHED)
        super().__init__(callback_group=callback_group, callback=callback,
                         event_type=event_type, parent_impl=endpoint.handle)

    def take_data(self):
        """
        Take the event from the middleware and call back with it.

        :returns: None: nothing is left for ``execute``
        """
        status = super().take_data()
        if status is not None:
            self.callback(status)
        return None


def watch_matches(node, endpoint, callback):
    """
    Call back whenever the middleware matches or unmatches an endpoint of a node's.

    :param node: the ``rclpy.node.Node`` the endpoint belongs to
    :param endpoint: its ``Subscription`` or ``Publisher``
    :param callback: called with the ``rmw_matched_status_t``
    """
    # a publisher keeps no callback group: its events run in the node's default one, as
    # rclpy's own event handlers for it do
    matched = MatchedNow(endpoint, callback,
                         getattr(endpoint, 'callback_group', node.default_callback_group))
    # destroyed with the endpoint, as the event handlers rclpy makes for it are
    endpoint.event_handlers.append(matched)
    node.add_waitable(matched)


class WriterCheck:
    """
    Which of a node's inputs have more than one publisher that can deliver to it.

    :param node: the ``rclpy.node.Node``
    :param on_change: called with the problem before and after each change
        of :attr:`problem` (each a sentence or None), from the executor's
        thread, before any message of a writer it counts is handed on
    """

    def __init__(self, node, on_change: Callable[[Optional[str], Optional[str]], None]):
        self._node = node
        self._on_change = on_change
        self._subscriptions = []
        self._counters = []
        self._counts = None
        self.problem: Optional[str] = None
        """The sentence naming each crowded input and its writers, or None."""

    def subscribe(self, message_type, topic, callback, refuse, qos=wire.NEWEST_ONLY,
                  reader=None):
        """
        Subscribe as :func:`~wrist_singularity.nodes.wire.subscribe` does and count the writers.

        :param message_type: one of ``wire.READERS``' types
        :param topic: the topic name
        :param callback: called with each readable message
        :param refuse: called with the ``MessageError`` of each unreadable one
        :param qos: the subscription's QoS profile or depth
        :param reader: what reads each message's bytes, as for ``wire.subscribe``
        :returns: the subscription
        """
        subscription = wire.subscribe(self._node, message_type, topic, callback, refuse, qos,
                                      reader)
        watch_matches(self._node, subscription, self._on_matched)
        self._subscriptions.append(subscription)
        # the handle's own count: a quarter of the cost of Subscription.get_publisher_count,
        # which guards the handle against a destruction from another thread; it is read from
        # the node's callbacks, which never run once the node is destroyed
        self._counters.append(subscription.handle.get_publisher_count)
        # writers matched before the handler existed
        self.check()
        return subscription

    def check(self, refresh: bool = False) -> Optional[str]:
        """
        Count the writers of every input again.

        :param refresh: name the writers from the graph again even if no count changed
        :returns: a sentence naming each crowded input and its writers, or None
        """
        counts = [counter() for counter in self._counters]
        if counts != self._counts or (refresh and self.problem):
            self._counts = counts
            before = self.problem
            self.problem = '; '.join(
                self._crowded(subscription, count)
                for subscription, count in zip(self._subscriptions, counts) if count > 1) or None
            if self.problem != before:
                self._on_change(before, self.problem)
        return self.problem

    def _on_matched(self, status):
        # a writer came or went on one input; the counts are read again rather than summed
        # from the events, which the middleware may merge
        self.check()

    def _crowded(self, subscription, count):
        topic = subscription.topic_name
        names = sorted(map(node_of, writers_of(self._node, topic, subscription.msg_type)))
        # the graph may not have heard of a writer the middleware has already matched
        unnamed = f' and {count - len(names)} not yet in the graph' if len(names) < count else ''
        return f'{count} publishers on {topic} ({quote(names)}{unnamed})'
