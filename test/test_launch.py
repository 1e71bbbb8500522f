"""
The launch file's structure: what it starts exists, its arguments are there.

``launch_ros`` cannot be imported here (it needs ``composition_interfaces``,
which has no wheel), so the file is read as source, and run on stand-ins that
record what it makes and perform its substitutions; it runs for real only where
a Jazzy install has ``ros2 launch``.
"""

import ast
from pathlib import Path
import re
import sys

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
                        'urdf', 'base_link', 'tip_link', 'arm_motion']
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


class Recorded:
    """A stand-in for a launch class: it keeps what it was made with."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


def stand_ins():
    """
    Return modules that stand in for ``launch`` and ``launch_ros``, each class a recorder.

    :returns: module name to module
    """
    import types

    names = {'launch': ['LaunchDescription'], 'launch.actions': ['DeclareLaunchArgument'],
             'launch.conditions': ['IfCondition', 'UnlessCondition'],
             'launch.substitutions': ['Command', 'LaunchConfiguration', 'PathJoinSubstitution',
                                      'PythonExpression'],
             'launch_ros': [], 'launch_ros.actions': ['Node'],
             'launch_ros.parameter_descriptions': ['ParameterValue'],
             'launch_ros.substitutions': ['FindPackageShare']}
    modules = {}
    for module, classes in names.items():
        modules[module] = types.ModuleType(module)
        for name in classes:
            setattr(modules[module], name, type(name, (Recorded,), {}))
    return modules


def performed(substitution, configuration):
    """
    Return a substitution performed as launch performs it, on the given launch arguments.

    :param substitution: a stand-in substitution, a string or a list of them
    :param configuration: launch argument name to its value
    :returns: the string
    """
    if isinstance(substitution, str):
        return substitution
    if isinstance(substitution, list):
        return ''.join(performed(part, configuration) for part in substitution)
    kind = type(substitution).__name__
    if kind == 'LaunchConfiguration':
        return configuration[substitution.args[0]]
    if kind == 'PythonExpression':
        return str(eval(performed(substitution.args[0], configuration)))
    if kind == 'PathJoinSubstitution':
        return '/'.join(performed(part, configuration) for part in substitution.args[0])
    if kind == 'FindPackageShare':
        return f'/share/{substitution.args[0]}'
    if kind == 'ParameterValue':
        return performed(substitution.args[0], configuration)
    if kind == 'Command':  # not run: the command's line stands for its output
        return performed(substitution.args[0], configuration)
    raise AssertionError(f'no stand-in performs {kind}')


def started(monkeypatch, **arguments):
    """
    Run the launch file on stand-ins and return the nodes it starts with their parameters.

    A parameter given by substitutions is read back as YAML, as ``launch_ros`` reads it (an
    empty string stays one).

    :param monkeypatch: pytest's fixture
    :param arguments: launch arguments given, by name
    :returns: node name to the parameters of each dict it is given, merged in order
    """
    import importlib.util

    import yaml

    for name, module in stand_ins().items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('launch_file', LAUNCH)
    launch_file = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(launch_file)
    entities = launch_file.generate_launch_description().args[0]
    configuration = {entity.args[0]: entity.kwargs['default_value'] for entity in entities
                     if type(entity).__name__ == 'DeclareLaunchArgument'}
    configuration.update(arguments)
    nodes = {}
    for entity in entities:
        if type(entity).__name__ != 'Node':
            continue
        condition = entity.kwargs.get('condition')
        if condition is not None:
            value = performed(condition.args[0], configuration).lower() in ('true', '1')
            if value != (type(condition).__name__ == 'IfCondition'):
                continue
        merged = {}
        for parameters in entity.kwargs['parameters']:
            if isinstance(parameters, dict):
                merged.update({key: yaml.safe_load(performed(value, configuration) or "''")
                               for key, value in parameters.items()})
        nodes[entity.kwargs.get('name', entity.kwargs['executable'])] = merged
    return nodes


def test_on_an_arm_the_command_node_runs_an_arm_motion_not_the_wrists_waypoints(monkeypatch):
    urdf = '/share/wrist_singularity/urdf/ur5e_class.urdf'
    arm = started(monkeypatch, urdf=urdf)
    assert set(arm) == {'plant', 'controller', 'command', 'markers', 'robot_state_publisher'}
    for name in ('plant', 'controller', 'command', 'markers'):
        assert arm[name]['robot_description_topic'] == 'robot_description'
        assert (arm[name]['base_link'], arm[name]['tip_link']) == ('base_link', 'tool0')
    # before: the command node ran the wrist's waypoints on the arm, which turned a UR's tool
    # about its point, the tip still, until its last joint was at its stop 15 s later
    assert arm['command']['arm_motion'] == 'line'
    assert 'arm_motion' not in arm['controller']
    assert started(monkeypatch, urdf=urdf, arm_motion='tool_rotation')['command'][
        'arm_motion'] == 'tool_rotation'
    wrist = started(monkeypatch)
    assert wrist['command']['arm_motion'] == ''
    assert wrist['controller']['robot_description_topic'] == ''
    real = started(monkeypatch, urdf=urdf, use_plant='false')
    assert set(real) == {'tip_pose', 'controller', 'command', 'markers'}
    # before: on a real robot the command node started its motion by itself at launch
    assert real['command']['autostart'] is False
    assert arm['command']['autostart'] is True
    assert started(monkeypatch, use_plant='false')['command']['autostart'] is False
    assert started(monkeypatch, use_plant='1')['command']['autostart'] is True
