"""
The launch file's structure: what it starts exists, its arguments are there.

``launch_ros`` cannot be imported here (it needs ``composition_interfaces``,
which has no wheel), so the file is read as source, and run only where a real
Jazzy install has ``ros2 launch``.
"""

import ast
from pathlib import Path
import re

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'launch' / 'wrist_singularity.launch.py'
TREE = ast.parse(LAUNCH.read_text())


def constant(name):
    """
    Return a module-level constant of the launch file.

    :param name: the constant's name
    :returns: its value
    """
    for node in TREE.body:
        if isinstance(node, ast.Assign) and node.targets[0].id == name:
            return ast.literal_eval(node.value)
    raise KeyError(name)


def test_it_starts_the_installed_executables_with_their_node_names():
    entry_points = re.findall(r"'(\w+) = wrist_singularity\.nodes\.(\w+):main'",
                              (ROOT / 'setup.py').read_text())
    executables = {name for name, _ in entry_points}
    nodes = constant('NODES')
    started = [executable for executable, _ in nodes]
    assert started == ['plant_node', 'tip_pose_node', 'controller_node', 'command_node',
                       'markers_node']
    assert all(executable in executables for executable, _ in nodes)
    assert [name for _, name in nodes] == ['plant', 'tip_pose', 'controller', 'command',
                                           'markers']
    assert constant('PACKAGE') == 'wrist_singularity'


def test_it_declares_namespace_params_file_and_an_optional_plant():
    declared = [call.args[0].value for call in ast.walk(TREE)
                if isinstance(call, ast.Call) and getattr(call.func, 'id', '') ==
                'DeclareLaunchArgument']
    assert declared == ['namespace', 'params_file', 'use_plant', 'executor', 'use_rviz',
                        'urdf', 'base_link', 'tip_link']
    source = LAUNCH.read_text()
    assert "'plant': IfCondition, 'tip_pose': UnlessCondition" in source


def test_the_files_it_names_are_installed():
    source = LAUNCH.read_text()
    assert re.search(r"'config',\s+'wrist_singularity.yaml'", source)
    assert (ROOT / 'config' / 'wrist_singularity.yaml').is_file()
    assert re.search(r"\[share, 'urdf', 'wrist_singularity.urdf'\]", source)
    for robot in ('ur5e_class', 'kr6_class', 'iiwa14_class'):
        assert (ROOT / 'wrist_singularity' / 'robots' / f'{robot}.urdf').is_file()
    assert "glob('wrist_singularity/robots/*.urdf')" in (ROOT / 'setup.py').read_text()
    assert (ROOT / 'urdf' / 'wrist_singularity.urdf').is_file()
    assert re.search(r"\[share, 'config', 'wrist_singularity.rviz'\]", source)
    assert (ROOT / 'config' / 'wrist_singularity.rviz').is_file()
    setup = (ROOT / 'setup.py').read_text()
    for pattern in ('launch/*.launch.py', 'config/*.rviz', 'urdf/*.urdf'):
        assert f"glob('{pattern}')" in setup


def test_the_rviz_config_shows_the_topics_and_frame_the_nodes_use():
    import yaml

    from wrist_singularity.nodes.markers_node import MARKERS_TOPIC
    from wrist_singularity.nodes.plant_node import PARAMETERS

    config = yaml.safe_load((ROOT / 'config' / 'wrist_singularity.rviz').read_text())
    manager = config['Visualization Manager']
    frame = {spec.name: spec.default for spec in PARAMETERS}['frame_id']
    assert manager['Global Options']['Fixed Frame'] == frame
    topics = {display['Class'].split('/')[-1]: display.get('Topic', display.get(
        'Description Topic', {})).get('Value') for display in manager['Displays']}
    assert topics == {'Grid': None, 'RobotModel': 'robot_description',
                      'MarkerArray': 'wrist_markers', 'Pose': 'tip_pose'}
    assert MARKERS_TOPIC == 'wrist_markers'
