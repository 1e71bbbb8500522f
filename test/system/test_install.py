"""
The installed tree: colcon build, the layout ros2 run needs, and a live node.

Builds a copy of the package with colcon into a temporary workspace, checks
the executables under ``lib/wrist_singularity`` and the ament index marker,
then starts installed executables as processes, as ``ros2 run`` would.
"""

import os
from pathlib import Path
import shutil
import subprocess
import sys
import time

from geometry_msgs.msg import PoseStamped
import pytest
from rclpy.node import Node
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import JointState
from wrist_singularity.tools.processes import stop_process_group

ROOT = Path(__file__).resolve().parents[2]
PACKAGE_FILES = ('wrist_singularity', 'resource', 'config', 'launch', 'package.xml', 'setup.py',
                 'setup.cfg')
EXECUTABLES = ('command_node', 'controller_node', 'plant_node')
HARDWARE = ('tip_pose_node',)
TOOLS = ('wrist_loop', 'compare', 'report', 'sweep', 'replay', 'urdf', 'random_paths',
         'arm_random_paths')
MEASUREMENT = ('benchmark', 'fleet', 'machine_speed')
"""Beside the package, in benchmarks/: neither installed nor executables."""


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    """
    Build the package with colcon and return the install prefix.

    :returns: path of ``install/wrist_singularity``
    """
    workspace = tmp_path_factory.mktemp('ws')
    source = workspace / 'src' / 'wrist_singularity'
    source.mkdir(parents=True)
    for name in PACKAGE_FILES:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, source / name,
                            ignore=shutil.ignore_patterns('__pycache__'))
        else:
            shutil.copy2(ROOT / name, source / name)
    result = subprocess.run(
        [sys.executable, '-m', 'colcon', 'build', '--base-paths', 'src'],
        cwd=workspace, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return workspace / 'install' / 'wrist_singularity'


def installed_environment(prefix):
    """
    Return the environment ``source install/setup.bash`` would give.

    :param prefix: the package's install prefix
    :returns: dict for subprocess
    """
    environment = dict(os.environ)
    site_packages = next(prefix.glob('lib/python3*/site-packages'))
    environment['PYTHONPATH'] = os.pathsep.join(
        [str(site_packages)] + [p for p in [environment.get('PYTHONPATH')] if p])
    environment['AMENT_PREFIX_PATH'] = os.pathsep.join(
        [str(prefix), sys.prefix] + [p for p in [environment.get('AMENT_PREFIX_PATH')] if p])
    return environment


def test_layout_for_ros2_run(install):
    for executable in EXECUTABLES + HARDWARE + TOOLS:
        path = install / 'lib' / 'wrist_singularity' / executable
        assert path.is_file() and os.access(path, os.X_OK), path
    for executable in MEASUREMENT:
        assert not (install / 'lib' / 'wrist_singularity' / executable).exists(), executable
    site_packages = next(install.glob('lib/python3*/site-packages'))
    assert not (site_packages / 'benchmarks').exists()
    # the participant lease every executable announces (nodes/entry.py)
    assert (site_packages / 'wrist_singularity' / 'nodes' / 'fastdds_profiles.xml').is_file()
    assert (install / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / 'wrist_singularity').is_file()
    assert (install / 'share' / 'wrist_singularity' / 'package.xml').is_file()
    assert (install / 'share' / 'wrist_singularity' / 'config'
            / 'wrist_singularity.yaml').is_file()
    assert (install / 'share' / 'wrist_singularity' / 'launch'
            / 'wrist_singularity.launch.py').is_file()
    assert (install / 'share' / 'wrist_singularity' / 'config' / 'sros2'
            / 'wrist_singularity.policy.xml').is_file()


def test_ament_index_finds_the_package(install):
    code = ('from ament_index_python.packages import get_package_prefix, '
            'get_package_share_directory;'
            "print(get_package_prefix('wrist_singularity'));"
            "print(get_package_share_directory('wrist_singularity'))")
    result = subprocess.run([sys.executable, '-c', code], env=installed_environment(install),
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [str(install),
                                     str(install / 'share' / 'wrist_singularity')]


def start(install, executable, *ros_args):
    """
    Start an installed executable in its own process group.

    :param install: the install prefix
    :param executable: executable name
    :param ros_args: arguments after ``--ros-args``
    :returns: the Popen
    """
    return start_with(install, executable, [], *ros_args)


def start_with(install, executable, options, *ros_args):
    """
    Start an installed executable with options before ``--ros-args``.

    :param install: the install prefix
    :param executable: executable name
    :param options: the executable's own options
    :param ros_args: arguments after ``--ros-args``
    :returns: the Popen
    """
    command = [str(install / 'lib' / 'wrist_singularity' / executable), *options]
    if ros_args:
        command += ['--ros-args', *ros_args]
    return subprocess.Popen(command, env=installed_environment(install),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def test_installed_nodes_run_the_path_across_processes(install, loop):
    config = install / 'share' / 'wrist_singularity' / 'config' / 'wrist_singularity.yaml'
    processes = [start(install, name, '--params-file', str(config)) for name in EXECUTABLES]
    states, poses = [], []
    try:
        listener = loop.add(Node('listener', context=loop.context))
        listener.create_subscription(JointState, 'joint_states', states.append, 10)
        listener.create_subscription(PoseStamped, 'tip_pose', poses.append, 10)
        # generous: three interpreters start and discover each other on a loaded host
        # (in a full CI run 20 s was once not enough); met, it returns at once
        deadline = time.monotonic() + 60
        loop.spin_until(lambda: len(states) > 30 and poses
                        and poses[-1].pose.position.z < -1.0
                        or time.monotonic() > deadline, 65)
    finally:
        results = [stop_process_group(process) for process in processes]
    logs = '\n'.join(f'--- {name}: exit {status}\n{stderr}'
                     for name, (status, stderr) in zip(EXECUTABLES, results))
    assert len(states) > 30, 'the installed plant did not publish\n' + logs
    assert list(states[-1].name) == ['psi', 'theta', 'phi', 'alpha']
    assert poses[-1].header.frame_id == 'forearm'
    assert poses[-1].pose.position.z < -1.0, 'the tip did not move along the path\n' + logs
    for status, stderr in results:
        assert status == 0, stderr


def test_installed_node_refuses_a_bad_parameter(install):
    process = start(install, 'controller_node', '-p', 'policy:=fast')
    try:
        _, stderr = process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            stop_process_group(process)
    assert process.returncode == 2
    assert "parameter 'policy' refused" in stderr
    assert 'must be one of: raw, scaled, redundant' in stderr
    assert 'Traceback' not in stderr


def wait_for_tip_at_end(loop, poses, timeout):
    """
    Spin until the tip pose reaches the last waypoint (6, 0, 0).

    :param loop: the test Loop
    :param poses: list the subscription fills
    :param timeout: wall seconds
    :returns: True when reached
    """
    def at_end():
        return bool(poses) and poses[-1].pose.position.x > 5.99
    return loop.spin_until(at_end, timeout)


@pytest.mark.parametrize('executor', ['single', 'events'])
def test_one_process_layout_in_simulated_time(install, loop, executor):
    config = install / 'share' / 'wrist_singularity' / 'config' / 'wrist_singularity.yaml'
    process = start_with(install, 'wrist_loop', ['--executor', executor],
                         '--params-file', str(config), '-p', 'simulated_time:=true',
                         '-p', 'use_sim_time:=true')
    try:
        listener = loop.add(Node('listener', context=loop.context))
        poses = []
        listener.create_subscription(PoseStamped, 'tip_pose', poses.append, 10)
        assert wait_for_tip_at_end(loop, poses, 30), 'the path did not complete'
        # Simulated time starts at 0; wall-clock stamps are ~1.8e9 s. (The loop runs on
        # after the path at ~20x real time, so a listener that lags sees late stamps.)
        assert poses[-1].header.stamp.sec < 1_000_000, 'stamps are not simulated time'
    finally:
        status, stderr = stop_process_group(process)
    assert status == 0, stderr


def test_three_processes_in_simulated_time(install, loop):
    config = install / 'share' / 'wrist_singularity' / 'config' / 'wrist_singularity.yaml'
    common = ['--params-file', str(config), '-p', 'use_sim_time:=true']
    processes = [start_with(install, 'plant_node', ['--executor', 'events'],
                            *common, '-p', 'simulated_time:=true'),
                 start_with(install, 'controller_node', ['--executor', 'events'], *common,
                            '-p', 'policy:=gradient'),
                 start_with(install, 'command_node', ['--executor', 'events'], *common)]
    try:
        listener = loop.add(Node('listener', context=loop.context))
        poses = []
        listener.create_subscription(PoseStamped, 'tip_pose', poses.append, 10)
        assert wait_for_tip_at_end(loop, poses, 30), 'the path did not complete'
    finally:
        results = [stop_process_group(process) for process in processes]
    for status, stderr in results:
        assert status == 0, stderr


def test_the_shipped_params_file_applies_under_a_namespace(install, loop, tmp_path):
    shipped = install / 'share' / 'wrist_singularity' / 'config' / 'wrist_singularity.yaml'
    params = tmp_path / 'left.yaml'
    params.write_text(shipped.read_text().replace("policy: 'scaled'", "policy: 'gradient'"))
    process = start(install, 'controller_node', '--params-file', str(params),
                    '-r', '__ns:=/left')
    try:
        client = AsyncParameterClient(loop.add(Node('asker', context=loop.context)),
                                      '/left/controller')
        assert client.wait_for_services(timeout_sec=20.0), 'no /left/controller'
        values = loop.wait_for(client.get_parameters(['policy', 'hand_rate_deadband']))
    finally:
        status, stderr = stop_process_group(process)
    # before: the bare 'controller:' key did not match /left/controller, and scaled stayed
    assert [v.string_value for v in values.values[:1]] == ['gradient']
    assert values.values[1].double_value == 0.001
    assert status == 0, stderr
