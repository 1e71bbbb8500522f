"""One publisher per input: the matched count decides, the graph names the publishers."""

import time

from geometry_msgs.msg import Twist
from rclpy.node import Node
from sensor_msgs.msg import JointState

from wrist_singularity.nodes.publishers import node_of, PublisherCheck, unacknowledged


class Endpoint:
    """A graph endpoint as ``get_publishers_info_by_topic`` gives it."""

    def __init__(self, namespace, name, topic_type='sensor_msgs/msg/JointState'):
        self.node_namespace, self.node_name, self.topic_type = namespace, name, topic_type


def test_a_publisher_whose_node_is_not_yet_in_the_graph_is_said_so():
    assert node_of(Endpoint('/w3', 'plant')) == '/w3/plant'
    assert node_of(Endpoint('/', 'spoof')) == '/spoof'
    # what rmw reports for a publisher matched before its node's name arrived
    assert node_of(Endpoint('_NODE_NAMESPACE_UNKNOWN_', '_NODE_NAME_UNKNOWN_')) == \
        'a node not yet named in the graph'


class Acking:
    """A publisher whose readers acknowledge, or not, or whose middleware cannot say."""

    def __init__(self, topic_name, answer):
        self.topic_name, self.answer, self.waits = topic_name, answer, []

    def wait_for_all_acked(self, timeout):
        seconds = timeout.nanoseconds * 1e-9
        self.waits.append(seconds)
        if isinstance(self.answer, Exception):
            raise self.answer
        if not self.answer:
            time.sleep(seconds)  # a reader that never answers: the whole wait
        return self.answer


def test_a_stop_names_the_outputs_not_acknowledged_within_one_shared_wait():
    acked, late, unknown = Acking('/a', True), Acking('/b', False), Acking('/c', RuntimeError())
    after = Acking('/d', True)
    assert unacknowledged([acked, None, late, unknown, after], timeout=0.2) == ['/b', '/c']
    assert acked.waits[0] > 0.19 and late.waits[0] > 0.19
    # the late one took the whole 0.2 s: the outputs after it are asked at once, not waited for
    assert unknown.waits[0] < 0.01 and after.waits[0] < 0.01


class GraphCounted(Node):
    """A node whose graph queries are counted."""

    def __init__(self, **kwargs):
        super().__init__('watched', **kwargs)
        self.queries = 0

    def get_publishers_info_by_topic(self, topic, no_mangle=False):
        self.queries += 1
        return super().get_publishers_info_by_topic(topic, no_mangle)


def test_the_matched_count_decides_and_the_graph_is_asked_only_when_it_changes(each_loop):
    loop = each_loop
    node, changes = loop.add(GraphCounted(context=loop.context)), []
    check = PublisherCheck(node, lambda before, problem: changes.append((before, problem)))
    states = check.subscribe(JointState, 'joint_states', lambda msg: None)
    check.subscribe(Twist, 'hand_rates', lambda msg: None)
    assert states.topic_name == '/joint_states' and len(list(node.subscriptions)) == 2
    publishers = [loop.add(Node(name, context=loop.context)) for name in ('plant', 'spoof')]
    publishers[0].create_publisher(JointState, 'joint_states', 10)
    publishers[1].create_publisher(Twist, 'hand_rates', 10)
    loop.spin_for(0.5)
    assert check.problem is None and changes == [] and node.queries == 0
    publishers[1].create_publisher(JointState, 'joint_states', 10)
    assert loop.spin_until(lambda: check.problem is not None, 5.0)
    assert check.problem.startswith('2 publishers on /joint_states (')
    assert changes == [(None, check.problem)] and node.queries == 1
    loop.spin_for(0.3)
    assert node.queries == 1
    named = "2 publishers on /joint_states (['/plant', '/spoof'])"
    assert loop.spin_until(lambda: check.check(refresh=True) == named, 5.0)
    loop.remove(publishers[1])
    assert loop.spin_until(lambda: check.problem is None, 5.0)
    assert changes[-1] == (named, None)
    queries = node.queries
    assert check.check(refresh=True) is None and node.queries == queries
