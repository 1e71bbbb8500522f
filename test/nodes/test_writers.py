"""One writer per input: the matched counts decide, the graph names the writers."""

from sensor_msgs.msg import JointState

from wrist_singularity.nodes.writers import node_of, WriterCheck


class Endpoint:
    """A graph endpoint as ``get_publishers_info_by_topic`` gives it."""

    def __init__(self, namespace, name, topic_type='sensor_msgs/msg/JointState'):
        self.node_namespace, self.node_name, self.topic_type = namespace, name, topic_type


class Graph:
    """A node's graph queries, counted."""

    def __init__(self):
        self.endpoints = {}
        self.queries = 0

    def resolve_topic_name(self, topic):
        return topic

    def get_publishers_info_by_topic(self, topic):
        self.queries += 1
        return self.endpoints.get(topic, [])


class Input:
    """A subscription's matched count, as the middleware keeps it."""

    msg_type = JointState

    def __init__(self, topic):
        self.topic_name, self.count = topic, 1
        self.handle = self

    def get_publisher_count(self):
        return self.count


def test_a_writer_whose_node_is_not_yet_in_the_graph_is_said_so():
    assert node_of(Endpoint('/w3', 'plant')) == '/w3/plant'
    assert node_of(Endpoint('/', 'spoof')) == '/spoof'
    # what rmw reports for a writer matched before its node's name arrived
    assert node_of(Endpoint('_NODE_NAMESPACE_UNKNOWN_', '_NODE_NAME_UNKNOWN_')) == \
        'a node not yet named in the graph'


def test_the_matched_count_decides_and_the_graph_is_asked_only_when_it_changes():
    graph, states = Graph(), Input('/joint_states')
    check = WriterCheck(graph, [states, Input('/hand_rates')])
    graph.endpoints['/joint_states'] = [Endpoint('/', 'plant')]
    assert check.check() is None and graph.queries == 0
    # matched before the graph heard of it: before, a graph count of 1 let it through
    states.count = 2
    assert check.check() == "2 publishers on /joint_states (['/plant'] and 1 not yet in the graph)"
    assert graph.queries == 1
    graph.endpoints['/joint_states'].append(Endpoint('/', 'spoof'))
    for _ in range(100):
        check.check()
    assert graph.queries == 1
    assert check.check(refresh=True) == "2 publishers on /joint_states (['/plant', '/spoof'])"
    assert graph.queries == 2
    states.count = 1
    assert check.check() is None and check.problem is None
    assert check.check(refresh=True) is None and graph.queries == 2
