"""
The tip pose of a real wrist: its joint states in, ``tip_pose`` out.

On hardware there is no simulated plant to publish ``tip_pose``, so the
command node's path has nothing to follow.  This node computes it from the
robot's ``joint_states``, by the same forward kinematics as the plant.

Topics (relative):

* subscribes ``joint_states`` (sensor_msgs/JointState): the robot's joints,
  read through ``joint_names``, ``joint_offsets`` and ``joint_directions``
  (:mod:`~wrist_singularity.core.joint_map`), other joints ignored;
* publishes ``tip_pose`` (geometry_msgs/PoseStamped) in ``frame_id``, stamped
  with the joint state's stamp: position = probe tip, orientation = hand.

A joint state that lacks a wrist joint, or has a non-finite one, is dropped
with a throttled warning: the pose is only ever computed from a whole wrist.
Run it instead of the plant (the launch file's ``use_plant:=false``).

With ``robot_description`` (or ``robot_description_topic``) it computes the
tip link's pose of a whole arm in the base link's frame, from every chain
joint (:mod:`~wrist_singularity.core.arm`); before a description arrives it
publishes nothing.
"""

import sys

from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState

from wrist_singularity.core import euler_parameters as ep
from wrist_singularity.core.configuration import robot_problem
from wrist_singularity.nodes.conversions import JointReader, MessageError, pose_msg
from wrist_singularity.nodes.entry import run, Throttled
from wrist_singularity.nodes.parameters import (arm_and_reader, arm_specs, declare,
                                                destroyed_on_failure, fix_after_start,
                                                follow_robot, joint_map_specs, tip_pose_specs,
                                                wrist_specs)

PARAMETERS = (
    *arm_specs('follows'),
    *joint_map_specs('joint_states'),
    *wrist_specs(),
    *tip_pose_specs(),
)


class TipPoseNode(Node):
    """
    Publish the tip pose of the robot's measured joints.

    :param kwargs: passed to ``rclpy.node.Node`` (context, parameter
        overrides, arguments, ...)
    """

    def __init__(self, **kwargs):
        super().__init__('tip_pose', **kwargs)
        with destroyed_on_failure(self):
            self._throttled = Throttled(self)
            values = declare(self, PARAMETERS, consistent=robot_problem)
            self._values = values
            self._arm = None
            self._state_reader = None
            self._joint_map, self._wrist = follow_robot(self, values, self._take_description)
            if self._wrist is not None:
                self._state_reader = JointReader(self._joint_map)
            self._probe_length = values['probe_length']
            self._frame_id = values['frame_id']
            self.add_post_set_parameters_callback(self._apply_parameters)
            self._publisher = self.create_publisher(PoseStamped, 'tip_pose', 10)
            self.create_subscription(JointState, 'joint_states', self._on_joint_state, 10)
            fix_after_start(self, ('use_sim_time',))

    def _take_description(self, text):
        self._arm, self._state_reader = arm_and_reader(self, self._values, text, 'tip pose')

    def _apply_parameters(self, parameters):
        for parameter in parameters:
            if parameter.name == 'robot_description':
                self._take_description(parameter.value)
            elif parameter.name == 'probe_length':
                self._probe_length = parameter.value
            elif parameter.name == 'frame_id':
                self._frame_id = parameter.value

    def _on_joint_state(self, msg):
        if self._state_reader is None:
            return
        try:
            joints = self._state_reader.read(msg)
        except MessageError as error:
            self._throttled.warning('bad state', f'ignoring joint_states: {error}')
            return
        if self._arm is not None:
            position, rotation = self._arm.pose(joints)
            self._publisher.publish(pose_msg(msg.header.stamp, self._arm.base_link, position,
                                             ep.from_matrix(rotation)))
            return
        self._publisher.publish(pose_msg(msg.header.stamp, self._frame_id,
                                         self._wrist.tip(joints, self._probe_length),
                                         self._wrist.orientation(joints)))


def main(args=None):
    """
    Run the tip pose node.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run(TipPoseNode, args, __doc__.split('\n\n')[0].strip())


if __name__ == '__main__':
    sys.exit(main())
