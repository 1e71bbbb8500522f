"""
The shipped SROS 2 policy fits the nodes: what each uses is allowed, one writer per wrist input.

SROS 2 cannot run here (no security plugins in these wheels), so this
checks the policy's content against the topics and services the running
nodes create, through the graph API.
"""

from pathlib import Path
import xml.etree.ElementTree as ElementTree

import pytest
from rclpy.parameter import Parameter

from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.markers_node import MarkersNode
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.nodes.tip_pose_node import TipPoseNode

POLICY = Path(__file__).resolve().parents[2] / 'config' / 'sros2' / 'wrist_singularity.policy.xml'
NODES = {'plant': PlantNode, 'controller': ControllerNode, 'command': CommandNode,
         'tip_pose': TipPoseNode, 'markers': MarkersNode}
OUTPUT = '/wrist_velocity_controller/commands'


def allowed(node_name):
    """
    Return what the policy lets a node do.

    :param node_name: a key of ``NODES``
    :returns: dict with sets ``publish``, ``subscribe``, ``reply`` of absolute names
    """
    root = ElementTree.parse(POLICY).getroot()
    profile = root.find(f".//profile[@node='{node_name}']")
    found = {'publish': set(), 'subscribe': set(), 'reply': set()}
    for group in profile:
        for rule in ('publish', 'subscribe', 'reply'):
            if group.get(rule) == 'ALLOW':
                for name in group:
                    text = name.text.strip()
                    if text.startswith('~/'):
                        text = f'/{node_name}/{text[2:]}'
                    elif not text.startswith('/'):
                        text = '/' + text
                    found[rule].add(text)
    return found


def test_each_node_has_its_own_enclave():
    root = ElementTree.parse(POLICY).getroot()
    assert root.get('version') == '0.2.0'
    paths = [enclave.get('path') for enclave in root.iter('enclave')]
    assert paths == [f'/wrist_singularity/{name}' for name in NODES]


def test_only_the_plant_publishes_states_and_only_the_controller_commands():
    publishers = {name: allowed(name)['publish'] for name in NODES}
    for topic, owner in (('/joint_states', 'plant'), ('/joint_rate_cmd', 'controller'),
                         ('/hand_rates', 'command'), (OUTPUT, 'controller')):
        assert [name for name in NODES if topic in publishers[name]] == [owner], topic


@pytest.mark.parametrize('node_name', NODES)
def test_the_policy_allows_what_the_running_node_uses(loop, node_name):
    overrides = [Parameter('output_topic', value=OUTPUT)] if node_name == 'controller' else []
    node = loop.add(NODES[node_name](context=loop.context, parameter_overrides=overrides))
    loop.spin_for(0.5)
    policy = allowed(node_name)
    published = {name for name, _ in node.get_publisher_names_and_types_by_node(node_name, '/')}
    subscribed = {name for name, _ in
                  node.get_subscriber_names_and_types_by_node(node_name, '/')}
    served = {name for name, _ in node.get_service_names_and_types_by_node(node_name, '/')}
    assert published <= policy['publish']
    assert subscribed <= policy['subscribe']
    assert served <= policy['reply']
