"""
Launch one wrist: the controller and the command node, and the simulated plant unless told not to.

On a real install::

    ros2 launch wrist_singularity wrist_singularity.launch.py namespace:=left use_rviz:=true
    ros2 launch wrist_singularity wrist_singularity.launch.py use_plant:=false \
        params_file:=/path/to/my_robot.yaml

With ``use_plant:=false`` the robot's driver provides ``joint_states`` (and
its own ``robot_state_publisher``) and ``tip_pose_node`` computes
``tip_pose`` from them; give the params file the robot's ``joint_names``
and the controller an ``output_topic``.  The command node then waits for
``~/start`` instead of starting by itself.  With the plant, a
``robot_state_publisher`` publishes the package's URDF of the wrist;
``use_rviz:=true`` starts RViz on it with the markers of ``markers_node``.

A whole arm: ``urdf:=/path/to/robot.urdf`` (and ``base_link:=``,
``tip_link:=``, defaults ``base_link`` and ``tool0``).  Every node then takes
the robot from the ``robot_description`` topic, which the plant's
``robot_state_publisher`` publishes from that file (on a real robot, with
``use_plant:=false``, the driver's own); ``markers_node`` draws the arm's tool,
trail and lost direction in ``base_link`` (RViz's fixed frame to choose).  The command
node runs ``arm_motion:=`` (``line`` by default, or ``tool_rotation``), by itself
once with the plant::

    ros2 launch wrist_singularity wrist_singularity.launch.py \
        urdf:=$(ros2 pkg prefix wrist_singularity)/share/wrist_singularity/urdf/ur5e_class.urdf
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import (Command, LaunchConfiguration, PathJoinSubstitution,
                                  PythonExpression)
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

PACKAGE = 'wrist_singularity'
NODES = (('plant_node', 'plant'), ('tip_pose_node', 'tip_pose'), ('controller_node', 'controller'),
         ('command_node', 'command'), ('markers_node', 'markers'))
"""Executable and node name of each node, in start order."""

CONDITIONS = {'plant': IfCondition, 'tip_pose': UnlessCondition}
"""The simulated plant runs with use_plant, the tip pose of the real joints without it."""


def generate_launch_description():
    """
    Return the launch description of one wrist.

    :returns: a ``LaunchDescription``
    """
    arguments = [
        DeclareLaunchArgument('namespace', default_value='',
                              description='Namespace of the wrist, e.g. left'),
        DeclareLaunchArgument(
            'params_file',
            default_value=PathJoinSubstitution([FindPackageShare(PACKAGE), 'config',
                                                'wrist_singularity.yaml']),
            description='Parameters of the three nodes (wildcard keys apply in any namespace)'),
        DeclareLaunchArgument('use_plant', default_value='true',
                              description='Start the simulated plant; false on a real robot'),
        DeclareLaunchArgument('executor', default_value='events',
                              description='rclpy executor of each node: events or single'),
        DeclareLaunchArgument('use_rviz', default_value='false',
                              description='Start RViz with config/wrist_singularity.rviz'),
        DeclareLaunchArgument('urdf', default_value='',
                              description='A whole arm: its URDF file; empty: the wrist'),
        DeclareLaunchArgument('base_link', default_value='base_link',
                              description="The arm chain's first link"),
        DeclareLaunchArgument('tip_link', default_value='tool0',
                              description="The arm chain's last link"),
        DeclareLaunchArgument('arm_motion', default_value='line',
                              description="A whole arm: the command node's motion from the "
                                          "tip's start, line or tool_rotation"),
    ]
    urdf_given = ["'", LaunchConfiguration('urdf'), "' != ''"]
    arm = {'robot_description_topic': PythonExpression(
               ["'robot_description' if "] + urdf_given + [" else ''"]),
           'base_link': LaunchConfiguration('base_link'),
           'tip_link': LaunchConfiguration('tip_link')}
    # the wrist's waypoints are a wrist's: on an arm they turn the tool about its point, the tip
    # still, and never arrive (a UR's last joint ran to its stop in 15 s); on a real robot the
    # motion waits for ~/start
    own = {'command': [{'arm_motion': PythonExpression(
        ["'", LaunchConfiguration('arm_motion'), "' if "] + urdf_given + [" else ''"]),
        'autostart': PythonExpression(
            ["'", LaunchConfiguration('use_plant'), "'.lower() in ('true', '1')"])}]}
    nodes = [
        Node(package=PACKAGE, executable=executable, name=name,
             namespace=LaunchConfiguration('namespace'),
             parameters=[LaunchConfiguration('params_file'), arm] + own.get(name, []),
             arguments=['--executor', LaunchConfiguration('executor')], output='screen',
             condition=CONDITIONS.get(name, lambda use: None)(LaunchConfiguration('use_plant')))
        for executable, name in NODES
    ]
    share = FindPackageShare(PACKAGE)
    wrist_urdf = PathJoinSubstitution([share, 'urdf', 'wrist_singularity.urdf'])
    urdf = PythonExpression(['r"""', LaunchConfiguration('urdf'), '""" or r"""', wrist_urdf,
                             '"""'])
    others = [
        Node(package='robot_state_publisher', executable='robot_state_publisher',
             namespace=LaunchConfiguration('namespace'), output='screen',
             parameters=[{'robot_description': ParameterValue(Command(['cat ', urdf]),
                                                              value_type=str)}],
             condition=IfCondition(LaunchConfiguration('use_plant'))),
        Node(package='rviz2', executable='rviz2', namespace=LaunchConfiguration('namespace'),
             arguments=['-d', PathJoinSubstitution([share, 'config', 'wrist_singularity.rviz'])],
             condition=IfCondition(LaunchConfiguration('use_rviz'))),
    ]
    return LaunchDescription(arguments + nodes + others)
