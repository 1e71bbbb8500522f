"""
The kinematic plant node: integrates joint-rate commands, publishes the pose.

Topics (relative):

* subscribes ``joint_rate_cmd`` (sensor_msgs/JointState): ``name`` and
  ``velocity`` (rad/s); joints it does not name stand still;
* publishes ``joint_states`` (sensor_msgs/JointState): stamped, the four
  joints' ``position`` (rad) and applied ``velocity`` (rad/s);
* publishes ``tip_pose`` (geometry_msgs/PoseStamped) in ``frame_id``
  (default ``forearm``): position = probe tip, orientation = hand.

Service ``~/reset`` (std_srvs/Trigger) puts the joints back to
``initial_positions``.  Each step, at ``integration_rate``, integrates the
latest command (saturated at ``max_joint_rate`` per joint, as real drives
are) and publishes; a command older than ``command_timeout`` is dropped and
the joints stand still.
"""

import math

from geometry_msgs.msg import PoseStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from wrist_singularity.conversions import (joint_rates_from_msg, joint_state_msg,
                                           MessageError, pose_msg)
from wrist_singularity.entry import run
from wrist_singularity.kinematics import JOINT_NAMES
from wrist_singularity.parameters import declare, finite_array, one_of, positive, Spec
from wrist_singularity.wrist_model import (INTEGRATORS, PAPER_PROBE_LENGTH, PAPER_START,
                                           WristModel)

PARAMETERS = (
    Spec('initial_positions', list(PAPER_START),
         'Joint angles psi, theta, phi, alpha at start and on ~/reset (rad).',
         check=finite_array(length=4), constraints='4 finite numbers'),
    Spec('probe_length', PAPER_PROBE_LENGTH, 'Distance of the probe tip from the wrist centre.',
         check=positive, lower=0.0, upper=1e6),
    Spec('integration_rate', 30.0, 'Rate of integration steps and published states (Hz).',
         check=positive, lower=0.0, upper=10000.0),
    Spec('max_joint_rate', math.radians(60.0),
         'Actuator saturation: the fastest each joint turns (rad/s).',
         check=positive, lower=0.0, upper=1000.0),
    Spec('integrator', 'euler',
         "euler, or adams_bashforth2 (the paper's eq. 8 predictor).",
         check=one_of(INTEGRATORS), constraints='one of: ' + ', '.join(INTEGRATORS)),
    Spec('frame_id', 'forearm', 'Frame of tip_pose: the fixed forearm frame {F}.',
         check=lambda value: None if value else 'must not be empty'),
    Spec('command_timeout', 0.5, 'A rate command older than this (s) is dropped.',
         check=positive, lower=0.0, upper=3600.0),
)


class PlantNode(Node):
    """
    A kinematic 4-joint wrist driven by joint-rate commands.

    :param kwargs: passed to ``rclpy.node.Node`` (context, parameter
        overrides, arguments, ...)
    """

    def __init__(self, **kwargs):
        super().__init__('plant', **kwargs)
        values = declare(self, PARAMETERS)
        self.model = WristModel(values['initial_positions'], values['probe_length'],
                                values['max_joint_rate'], values['integrator'])
        self._frame_id = values['frame_id']
        self._command_timeout = values['command_timeout']
        self._command = np.zeros(4)
        self._command_time = None
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._state_publisher = self.create_publisher(JointState, 'joint_states', 10)
        self._pose_publisher = self.create_publisher(PoseStamped, 'tip_pose', 10)
        self.create_subscription(JointState, 'joint_rate_cmd', self._on_command, 10)
        self.create_service(Trigger, '~/reset', self._on_reset)
        self._timer = None
        self._start_timer(values['integration_rate'])

    def _start_timer(self, rate):
        if self._timer is not None:
            self.destroy_timer(self._timer)
        self._period = 1.0 / rate
        self._timer = self.create_timer(self._period, self._step)

    def _apply_parameters(self, parameters):
        for parameter in parameters:
            name, value = parameter.name, parameter.value
            if name == 'initial_positions':
                self.model.initial_joints = np.array(value, dtype=float)
            elif name == 'probe_length':
                self.model.probe_length = value
            elif name == 'max_joint_rate':
                self.model.max_joint_rate = value
            elif name == 'integrator':
                self.model.integrator = value
            elif name == 'frame_id':
                self._frame_id = value
            elif name == 'command_timeout':
                self._command_timeout = value
            elif name == 'integration_rate':
                self._start_timer(value)

    def _on_command(self, msg):
        try:
            self._command = joint_rates_from_msg(msg)
        except MessageError as error:
            self.get_logger().warning(f'ignoring joint_rate_cmd: {error}',
                                      throttle_duration_sec=5.0)
            return
        self._command_time = self.get_clock().now()

    def _fresh_command(self):
        if self._command_time is None:
            return np.zeros(4)
        age = (self.get_clock().now() - self._command_time).nanoseconds * 1e-9
        return self._command if age <= self._command_timeout else np.zeros(4)

    def _step(self):
        self.model.step(self._fresh_command(), self._period)
        self.publish_state()

    def publish_state(self):
        """Publish the joints and the tip pose, stamped now."""
        stamp = self.get_clock().now().to_msg()
        self._state_publisher.publish(
            joint_state_msg(stamp, self.model.joints, self.model.rates, JOINT_NAMES))
        self._pose_publisher.publish(
            pose_msg(stamp, self._frame_id, self.model.tip(), self.model.orientation()))

    def _on_reset(self, request, response):
        self.model.reset()
        self._command = np.zeros(4)
        self._command_time = None
        response.success = True
        response.message = 'joints reset to ' + ', '.join(
            f'{name}={math.degrees(angle):.1f} deg'
            for name, angle in zip(JOINT_NAMES, self.model.joints))
        self.get_logger().info(response.message)
        return response


def main(args=None):
    """
    Run the plant node.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run(PlantNode, args)
