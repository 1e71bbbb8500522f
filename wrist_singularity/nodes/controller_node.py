"""
The controller node: hand rates in, joint-rate commands out.

Topics (all relative, so namespaces and remapping work):

* subscribes ``hand_rates`` (geometry_msgs/Twist): ``angular`` = ``(p, q, r)``
  in the hand frame, rad/s; ``linear`` is ignored;
* subscribes ``joint_states`` (sensor_msgs/JointState): measured joints,
  matched by name (``psi``, ``theta``, ``phi``, optional ``alpha``);
* publishes ``joint_rate_cmd`` (sensor_msgs/JointState): ``name`` and
  ``velocity`` (rad/s) of all four joints, stamped with the stamp of the
  joint state it was computed from;
* publishes ``/diagnostics`` (diagnostic_msgs/DiagnosticArray) once a second:
  the level with hysteresis, the policy, margin, scale factor, time lost,
  the limiting joint, a joint at its stop, and ``hand_rate_error``, the
  largest ``|s w - J q_dot|`` (rad/s) of the second: how far the hand's turn
  departs from the commanded direction (0 for the exact policies; the
  price of ``dls``);
* with ``output_topic`` set, also publishes the rates as
  ``std_msgs/Float64MultiArray`` on it, in the order of ``output_joints``,
  as a ros2_control ``JointGroupVelocityController`` takes them, so the
  plant node can be swapped for a real wrist.

One control step runs per joint state received, at most ``control_rate``
times per second by the states' stamps, with the latest hand rates; hand
rates older than ``command_timeout`` count as zero.  The ``policy``
parameter may change at any time and applies from the next step.

Watchdogs (node clock, so simulated time too): with no joint state for
``state_timeout`` the controller does not extrapolate; it publishes a zero
rate command every tenth of the timeout until states return, and says so once.
A lost commander (no hand rates for ``command_timeout``) is said once too.
"""

import dataclasses
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
import numpy as np
from rclpy.exceptions import InvalidTopicNameException
from rclpy.node import Node
from rclpy.validate_topic_name import validate_topic_name
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from wrist_singularity.core import paper
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.limits import limits_problem, NO_LIMITS
from wrist_singularity.core.monitor import ControlMonitor
from wrist_singularity.core.pacing import Pacer
from wrist_singularity.core.policies import (DEFAULT_DAMPING_MARGIN, DEFAULT_MAX_DAMPING,
                                             DEFAULT_REDUNDANCY_RATE, make_policy, POLICIES,
                                             PolicySettings, switch_policy)
from wrist_singularity.nodes.conversions import (diagnostic_array, hand_rates_from_msg,
                                                 joint_positions_from_msg, joint_state_msg,
                                                 MessageError, seconds)
from wrist_singularity.nodes.entry import run
from wrist_singularity.nodes.parameters import declare, one_of, positive, Spec

SETTINGS = tuple(field.name for field in dataclasses.fields(PolicySettings))
"""Parameters that are :class:`PolicySettings` fields, of the same names."""


def valid_topic(value):
    """
    Check a topic name, allowing the empty string (output off).

    :param value: topic name
    :returns: the reason, or None
    """
    if not value:
        return None
    try:
        validate_topic_name(value)
    except InvalidTopicNameException as error:
        return f'is not a valid topic name ({error})'
    return None


def joint_subset(value):
    """
    Check a list of distinct joint names from JOINT_NAMES.

    :param value: list of names
    :returns: the reason, or None
    """
    if not value or len(set(value)) != len(value) or not set(value) <= set(JOINT_NAMES):
        return 'needs distinct names from ' + ', '.join(JOINT_NAMES)
    return None


PARAMETERS = (
    Spec('policy', 'scaled', 'How hand rates become joint rates: raw (inverse Jacobian), '
         'scaled (time scaling to max_joint_rate), redundant (fourth joint, eq. 7) or '
         'gradient (fourth joint climbing the singularity margin) or dls (damped least '
         'squares, damping rising as the margin falls).',
         check=one_of(tuple(POLICIES)), constraints='one of: ' + ', '.join(POLICIES)),
    Spec('max_joint_rate', paper.MAX_JOINT_RATE,
         'Actuator limit on every joint rate for the limiting policies (rad/s).',
         check=positive, lower=0.0, upper=100.0),
    Spec('redundancy_rate', DEFAULT_REDUNDANCY_RATE,
         "Theta of eq. 7: the fourth joint's rate under the redundant policy (rad/s).",
         lower=0.0, upper=100.0),
    Spec('max_joint_accel', 0.0,
         'Limit on every joint rate change for the limiting policies (rad/s^2); 0: none.',
         lower=0.0, upper=100000.0),
    Spec('max_damping', DEFAULT_MAX_DAMPING,
         'dls policy: the damping lambda at the singularity (dimensionless).',
         check=positive, lower=0.0, upper=10.0),
    Spec('damping_margin', DEFAULT_DAMPING_MARGIN,
         'dls policy: |cos(theta)| below which the damping starts.',
         check=positive, lower=0.0, upper=1.0),
    Spec('joint_position_limits', list(NO_LIMITS),
         'Stops of psi, theta, phi, alpha as lower, upper pairs (rad); the limiting policies '
         'slow the wrist so that none is passed. A range of 2 pi or more: no stops.',
         check=limits_problem, constraints='8 finite numbers, lower < upper for each joint'),
    Spec('control_rate', 30.0, 'Highest rate of control steps (Hz); one step per joint state.',
         check=positive, lower=0.0, upper=10000.0),
    Spec('command_timeout', 0.5,
         'Hand rates older than this (s) count as zero, so a lost commander stops the wrist.',
         check=positive, lower=0.0, upper=3600.0),
    Spec('output_topic', '',
         'Also publish the rates as std_msgs/Float64MultiArray here (for a ros2_control '
         'velocity controller), e.g. /wrist_velocity_controller/commands; empty: off. Fixed '
         'at start.', check=valid_topic, read_only=True),
    Spec('output_joints', list(JOINT_NAMES),
         'Joint order of the Float64MultiArray output: names from psi, theta, phi, alpha.',
         check=joint_subset, constraints='distinct names from psi, theta, phi, alpha'),
    Spec('state_timeout', 0.5,
         'With no joint state for this long (s) the controller commands zero.',
         check=positive, lower=0.0, upper=3600.0),
)


class ControllerNode(Node):
    """
    Turn commanded hand rates into joint-rate commands under a policy.

    :param kwargs: passed to ``rclpy.node.Node`` (context, parameter
        overrides, arguments, ...)
    """

    def __init__(self, **kwargs):
        super().__init__('controller', **kwargs)
        values = declare(self, PARAMETERS)
        self._settings = PolicySettings(**{name: values[name] for name in SETTINGS})
        self._policy = make_policy(values['policy'], self._settings)
        self._pacer = Pacer(values['control_rate'])
        self._command_timeout = values['command_timeout']
        self._state_timeout = values['state_timeout']
        self._state_time = None
        self._state_lost = False
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._hand_rates = np.zeros(3)
        self._hand_rates_time = None
        self._command_was_stale = True
        self.monitor = ControlMonitor()

        self._command_publisher = self.create_publisher(JointState, 'joint_rate_cmd', 10)
        self._output_order = [JOINT_NAMES.index(name) for name in values['output_joints']]
        self._output_publisher = None
        if values['output_topic']:
            self._output_publisher = self.create_publisher(
                Float64MultiArray, values['output_topic'], 10)
        self._diagnostics_publisher = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_subscription(Twist, 'hand_rates', self._on_hand_rates, 10)
        self.create_subscription(JointState, 'joint_states', self._on_joint_state, 10)
        self.create_timer(1.0, self._publish_diagnostics)
        self._watchdog = self.create_timer(self._state_timeout / 10.0, self._check_states)

    @property
    def policy(self):
        """
        Return the active policy.

        :returns: a :class:`wrist_singularity.core.policies.Policy`
        """
        return self._policy

    def _apply_parameters(self, parameters):
        changed = {parameter.name: parameter.value for parameter in parameters}
        tunables = {name: changed[name] for name in SETTINGS if name in changed}
        if tunables:
            self._settings = dataclasses.replace(self._settings, **tunables)
            self._policy.settings = self._settings
        if 'policy' in changed and changed['policy'] != self._policy.name:
            self._policy = switch_policy(self._policy, changed['policy'], self._settings)
            self.monitor.restart()
            self.get_logger().info(f"policy is now '{self._policy.name}'")
        if 'control_rate' in changed:
            self._pacer.set_rate(changed['control_rate'])
        if 'command_timeout' in changed:
            self._command_timeout = changed['command_timeout']
        if 'output_joints' in changed:
            self._output_order = [JOINT_NAMES.index(name) for name in changed['output_joints']]
        if 'state_timeout' in changed:
            self._state_timeout = changed['state_timeout']
            self.destroy_timer(self._watchdog)
            self._watchdog = self.create_timer(self._state_timeout / 10.0, self._check_states)

    def _on_hand_rates(self, msg):
        try:
            self._hand_rates = hand_rates_from_msg(msg)
        except MessageError as error:
            self.get_logger().warning(f'ignoring hand_rates: {error}', throttle_duration_sec=5.0)
            return
        self._hand_rates_time = self.get_clock().now()

    def _current_hand_rates(self):
        stale = (self._hand_rates_time is None or
                 (self.get_clock().now() - self._hand_rates_time).nanoseconds * 1e-9
                 > self._command_timeout)
        if stale and not self._command_was_stale and np.any(self._hand_rates != 0.0):
            self.get_logger().warning(
                f'no hand_rates for {self._command_timeout} s: commanding zero')
        elif not stale and self._command_was_stale and self._hand_rates_time is not None:
            self.get_logger().info('hand_rates received: following them')
        self._command_was_stale = stale
        return np.zeros(3) if stale else self._hand_rates

    def _on_joint_state(self, msg):
        try:
            joints = joint_positions_from_msg(msg)
        except MessageError as error:
            self.get_logger().warning(f'ignoring joint_states: {error}',
                                      throttle_duration_sec=5.0)
            return
        self._state_time = self.get_clock().now()
        if self._state_lost:
            self._state_lost = False
            self.get_logger().info('joint_states received again: controlling')
        if not self._pacer.due(seconds(msg.header.stamp)):
            return
        hand_rates = self._current_hand_rates()
        step = self._policy.step(joints, hand_rates, self._pacer.period)
        rates = step.joint_rates
        if not np.all(np.isfinite(rates)):
            self.get_logger().error(f'policy {self._policy.name} gave {rates.tolist()}; '
                                    'commanding zero', throttle_duration_sec=5.0)
            rates = np.zeros(4)
        self._publish_rates(msg.header.stamp, rates)
        self._record(joints, rates, step, hand_rates)

    def _publish_rates(self, stamp, rates):
        self._command_publisher.publish(joint_state_msg(stamp, velocities=rates))
        if self._output_publisher is not None:
            self._output_publisher.publish(
                Float64MultiArray(data=[float(rates[i]) for i in self._output_order]))

    def _check_states(self):
        if self._state_time is None:
            return
        age = (self.get_clock().now() - self._state_time).nanoseconds * 1e-9
        if age <= self._state_timeout:
            return
        if not self._state_lost:
            self._state_lost = True
            self.get_logger().warning(
                f'no joint_states for {self._state_timeout} s: commanding zero')
        self._publish_rates(self.get_clock().now().to_msg(), np.zeros(4))

    def _record(self, joints, rates, step, hand_rates):
        for line in self.monitor.record(joints, rates, step, hand_rates, self._pacer.period):
            # rclpy ties a logging call site to one severity, so each has its own
            if line.severity == 'warning':
                self.get_logger().warning(line.text)
            else:
                self.get_logger().info(line.text)

    def diagnostic_report(self):
        """
        Return the controller's report since the last one.

        :returns: a :class:`~wrist_singularity.core.monitor.Report`
        """
        lost = (f'no joint states for {self._state_timeout} s: commanding zero'
                if self._state_lost else None)
        return self.monitor.report(self._policy.name, self._settings.max_joint_rate, lost)

    def _publish_diagnostics(self):
        self._diagnostics_publisher.publish(diagnostic_array(
            self.get_clock().now().to_msg(), f'{self.get_name()}: wrist singularity',
            self.diagnostic_report()))
        self.monitor.start_period()


def main(args=None):
    """
    Run the controller node.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run(ControllerNode, args, __doc__.split('\n\n')[0].strip())


if __name__ == '__main__':
    sys.exit(main())
