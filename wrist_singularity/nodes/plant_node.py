"""
The kinematic plant node: integrates joint-rate commands, publishes the pose.

Topics (relative):

* subscribes ``joint_rate_cmd`` (sensor_msgs/JointState): ``name`` and
  ``velocity`` (rad/s); joints it does not name stand still;
* publishes ``joint_states`` (sensor_msgs/JointState): stamped, the four
  joints' ``position`` (rad) and applied ``velocity`` (rad/s);
* publishes ``tip_pose`` (geometry_msgs/PoseStamped) in ``frame_id``
  (default ``forearm``): position = probe tip, orientation = hand.

* publishes ``/diagnostics`` once a second: steps and missed commands;
* with ``simulated_time``, publishes ``/clock`` (rosgraph_msgs/Clock).

Service ``~/reset`` (std_srvs/Trigger) puts the joints back to
``initial_positions``.  Each step integrates the latest command (saturated
at ``max_joint_rate`` per joint, as real drives are) over ``1 /
integration_rate`` and publishes; a command older than ``command_timeout``
is dropped and the joints stand still.  A step whose command was not computed
from the state published just before (the command's stamp tells) counts as
a missed command.

Time: by default a wall-clock timer at ``integration_rate`` paces the steps,
and each state is stamped with its step's nominal time on the node's clock
(the first step's time plus whole periods), so stamps are evenly spaced
even when the timer's callback runs late.  With ``simulated_time`` the plant owns the
time: it starts at 0, is published on ``/clock`` and advances by one period
per step, and each step waits for the command computed from the last state
(lock step), at most ``step_timeout`` wall seconds.  The other nodes then
run with ``use_sim_time:=true`` and the loop runs as fast as the machine
carries it, the same sequence of states every run.
"""

import math
import sys
import time

from geometry_msgs.msg import PoseStamped
import numpy as np
from rclpy.clock import Clock, ClockType, JumpThreshold
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger

from wrist_singularity.core import paper
from wrist_singularity.core.arm import DescriptionError
from wrist_singularity.core.arm_model import ArmModel
from wrist_singularity.core.configuration import (arm_mode, arm_of, chain_map, configured_arm,
                                                  mapped_wrist)
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.monitor import LEVEL_ERROR, LEVEL_OK, LEVEL_STALE, LEVEL_WARN, Report
from wrist_singularity.core.position_limits import limits_problem, NO_LIMITS, PositionLimits
from wrist_singularity.core.timing import Freshness, StepGrid
from wrist_singularity.core.wrist_model import INTEGRATORS, WristModel
from wrist_singularity.nodes.conversions import (JointReader, MessageError, PlantState,
                                                 stamp_ns, time_msg)
from wrist_singularity.nodes.diagnostics import Diagnostics
from wrist_singularity.nodes.entry import node_time_ns, run, Throttled
from wrist_singularity.nodes.parameters import (arm_specs, declare, DESCRIPTION_QOS,
                                                destroyed_on_failure, finite_array,
                                                fix_after_start, joint_map_specs, MAX_LOOP_RATE,
                                                MAX_TIMEOUT, MAX_WRIST_RATE, MIN_LOOP_RATE,
                                                MIN_TIMEOUT, MIN_TIMEOUT_PERIODS, one_of, positive,
                                                Spec, tip_pose_specs, wrist_specs)
from wrist_singularity.nodes.publishers import PublisherCheck

PARAMETERS = (
    Spec('initial_positions', list(paper.START),
         'Joint angles psi, theta, phi, alpha at start and on ~/reset (rad). On an arm: one '
         'per chain joint, in chain order; left at the default, every joint at 0 (or at its '
         'nearer limit).',
         check=finite_array(), constraints='4 finite numbers; on an arm one per chain joint',
         unit='rad'),
    Spec('joint_position_limits', list(NO_LIMITS),
         'Stops of psi, theta, phi, alpha as lower, upper pairs (rad); a joint stops there. '
         'A range of exactly 2 pi: no stops, the angle wraps.',
         check=limits_problem, constraints='8 finite numbers, lower < upper for each joint',
         unit='rad'),
    *joint_map_specs('joint_rate_cmd and joint_states'),
    *wrist_specs(),
    *tip_pose_specs(),
    Spec('integration_rate', 30.0, 'Rate of integration steps and published states (Hz).',
         lower=MIN_LOOP_RATE, upper=MAX_LOOP_RATE, unit='Hz'),
    Spec('max_joint_rate', paper.MAX_JOINT_RATE,
         'Actuator saturation: the fastest each joint turns (rad/s).',
         check=positive, lower=0.0, upper=MAX_WRIST_RATE, unit='rad/s'),
    Spec('integrator', 'euler',
         "euler, or adams_bashforth2 (the paper's eq. 8 predictor).",
         check=one_of(INTEGRATORS), constraints='one of: ' + ', '.join(INTEGRATORS)),
    Spec('command_timeout', 0.5,
         'A rate command older than this (s) is dropped and the joints stand still. At least '
         f'{MIN_TIMEOUT_PERIODS} integration periods.', lower=MIN_TIMEOUT, upper=MAX_TIMEOUT,
         unit='s'),
    Spec('simulated_time', False,
         'Own the time: publish /clock and step in lock with the controller (fixed at start).',
         read_only=True),
    *arm_specs('integrates'),
    Spec('step_timeout', 0.1,
         'With simulated_time, wall seconds a step waits for its command before going on.',
         lower=0.001, upper=MAX_TIMEOUT, unit='s'),
)


def timing_problem(values):
    """
    Check that the command timeout spans enough integration periods.

    :param values: the plant's parameter values by name
    :returns: the reason, or None
    """
    periods = MIN_TIMEOUT_PERIODS / values['integration_rate']
    if values['command_timeout'] < periods:
        return (f"command_timeout {values['command_timeout']} s is shorter than "
                f'{MIN_TIMEOUT_PERIODS} periods of integration_rate '
                f"{values['integration_rate']} Hz ({periods:.3g} s)")
    return None


def arm_start_problem(values, arm):
    """
    Check the plant's start against an arm: ``initial_positions``, unless left at the default.

    The one check for a description given at start and one arriving on the topic.

    :param values: the plant's parameter values by name
    :param arm: the arm
    :returns: the reason, or None
    """
    positions = values['initial_positions']
    if list(positions) == list(paper.START):
        return None  # the default: every joint at 0, or at its nearer limit
    if len(positions) != len(arm.joint_names):
        return (f'initial_positions has {len(positions)} values for the '
                f"{len(arm.joint_names)} joints of the chain ({', '.join(arm.joint_names)})")
    outside = PositionLimits(arm.position_limits, arm.joint_names).outside(positions)
    if outside is not None:
        return (f'initial_positions puts {arm.joint_names[outside]} outside its URDF '
                'position limits')
    return None


def arm_consistent(values):
    """
    Check the plant's parameters for an arm.

    :param values: the plant's parameter values by name
    :returns: the reason, or None
    """
    reason = timing_problem(values)
    if reason:
        return reason
    arm, reason = configured_arm(values)
    return reason if arm is None else arm_start_problem(values, arm)


def consistent(values):
    """
    Check the plant's parameters against each other.

    :param values: the plant's parameter values by name
    :returns: the reason, or None
    """
    if arm_mode(values):
        return arm_consistent(values)
    if len(values['initial_positions']) != len(JOINT_NAMES):
        return (f'initial_positions needs exactly {len(JOINT_NAMES)} numbers on a wrist, got '
                f"{list(values['initial_positions'])}")
    reason = mapped_wrist(values)[2]
    if reason:
        return reason
    index = PositionLimits(values['joint_position_limits']).outside(values['initial_positions'])
    if index is not None:
        return f'initial_positions puts {JOINT_NAMES[index]} outside joint_position_limits'
    return timing_problem(values)


class PlantNode(Node):
    """
    A kinematic 4-joint wrist driven by joint-rate commands.

    :param kwargs: passed to ``rclpy.node.Node`` (context, parameter
        overrides, arguments, ...)
    """

    def __init__(self, **kwargs):
        super().__init__('plant', **kwargs)
        with destroyed_on_failure(self):
            self._throttled = Throttled(self)
            values = declare(self, PARAMETERS, consistent=consistent)
            self.model = None
            """The joints it integrates; None while an arm's description has not arrived."""
            self._description = ''
            if not arm_mode(values):
                self._joint_map, wrist, _ = mapped_wrist(values)
                self._install(self._joint_map, WristModel(
                    values['initial_positions'], values['probe_length'],
                    values['max_joint_rate'], values['integrator'],
                    values['joint_position_limits'], wrist))
                self._frame_id = values['frame_id']
            elif values['robot_description']:
                self._install_arm(values['robot_description'], values)
            self._command_freshness = Freshness(values['command_timeout'])
            self._monotonic = Clock(clock_type=ClockType.STEADY_TIME)
            self._step_timeout = values['step_timeout']
            self.simulated = values['simulated_time']
            self._command_stamp_ns = None
            self._state_stamp_ns = None
            self._sim_time_ns = 0
            self.steps = 0
            self.missed_commands = 0
            self.add_post_set_parameters_callback(self._apply_parameters)

            self._state_publisher = self.create_publisher(JointState, 'joint_states', 10)
            self._pose_publisher = self.create_publisher(PoseStamped, 'tip_pose', 10)
            self._publisher_check = PublisherCheck(self, self._publishers_changed)
            self._publisher_check.subscribe(JointState, 'joint_rate_cmd', self._on_command)
            if values['robot_description_topic']:
                self.create_subscription(String, values['robot_description_topic'],
                                         self._on_description, DESCRIPTION_QOS)
            self.create_service(Trigger, '~/reset', self._on_reset)
            self._timer = None
            self._period = 1.0 / values['integration_rate']
            self._grid = StepGrid(self._period)
            if self.simulated:
                self._clock_publisher = self.create_publisher(ClockMsg, '/clock', 10)
                self.set_parameters([Parameter('use_sim_time', value=True)])
                self._waiting_since = self._monotonic.now()
                self.create_timer(self._step_timeout / 4.0, self._check_step_timeout,
                                  clock=self._monotonic)
                if self.model is not None:
                    self.publish_state()
            else:
                self._start_timer(values['integration_rate'])
            # simulated time may stand still while the plant waits: its reports run on the
            # monotonic clock then
            self._diagnostics = Diagnostics(self, 'wrist model', self.diagnostic_report,
                                            self.now_ns,
                                            self._monotonic if self.simulated else None)
            self._jump_handle = self.get_clock().create_jump_callback(
                JumpThreshold(min_forward=None, min_backward=Duration(nanoseconds=-1)),
                post_callback=self._on_clock_jump)
            fix_after_start(self, ('use_sim_time',))
            self._node_ns = node_time_ns(self)
            if self.model is None:
                robot = f"an arm whose description comes on {values['robot_description_topic']}"
            elif arm_mode(values):
                robot = (f'an arm of {len(self.model.joints)} joints from '
                         f"{values['base_link']} to {values['tip_link']}")
            else:
                robot = f'a {wrist.axes} wrist'
            self.get_logger().info(
                f"{robot} at {values['integration_rate']:g} Hz"
                + (', owning simulated time' if self.simulated else ''))

    def _install(self, joint_map, model):
        self._joint_map = joint_map
        self._messages = PlantState(joint_map)
        self._command_reader = JointReader(joint_map, 'velocity')
        self.model = model
        self._command = np.zeros(len(model.joints))

    def _install_arm(self, description, values):
        arm = arm_of(description, values['base_link'], values['tip_link'])
        positions = values['initial_positions']
        start = None if list(positions) == list(paper.START) else positions
        self._install(chain_map(arm), ArmModel(arm, start, values['integrator']))
        self._frame_id = arm.base_link
        self._description = description

    def _on_description(self, msg):
        if msg.data == self._description:
            return
        values = {spec.name: self.get_parameter(spec.name).value for spec in PARAMETERS}
        try:
            arm = arm_of(msg.data, values['base_link'], values['tip_link'])
            problem = arm_start_problem(values, arm)
            if not problem:
                self._install_arm(msg.data, values)
        except (DescriptionError, ValueError) as error:
            problem = str(error)
        if problem:
            self.get_logger().error(f'robot description refused: {problem}; the joints stand '
                                    'still')
            if self.model is not None:
                self.stop_motion()
            return
        self.get_logger().info(f'robot description: {len(arm.joint_names)} joints from '
                               f'{arm.base_link} to {arm.tip_link}, at the initial positions')
        if self.simulated:
            self.publish_state()

    def _start_timer(self, rate):
        self._period = 1.0 / rate
        self._grid.set_period(self._period)
        if self.simulated:
            return
        if self._timer is not None:
            self.destroy_timer(self._timer)
        self._timer = self.create_timer(self._period, self._step)

    def _apply_parameters(self, parameters):
        if self.model is None or isinstance(self.model, ArmModel):
            for parameter in parameters:
                if parameter.name == 'robot_description':
                    self._on_description(String(data=parameter.value))
                elif parameter.name in ('command_timeout', 'step_timeout', 'integration_rate'):
                    self._apply_timing(parameter.name, parameter.value)
            return
        for parameter in parameters:
            name, value = parameter.name, parameter.value
            if name == 'initial_positions':
                self.model.initial_joints = np.array(value, dtype=float)
            elif name == 'joint_position_limits':
                self.model.limits = PositionLimits(value)
            elif name == 'probe_length':
                self.model.probe_length = value
            elif name == 'max_joint_rate':
                self.model.max_joint_rate = value
            elif name == 'integrator':
                self.model.integrator = value
            elif name == 'frame_id':
                self._frame_id = value
            else:
                self._apply_timing(name, value)

    def _apply_timing(self, name, value):
        if name == 'command_timeout':
            self._command_freshness.timeout = value
        elif name == 'step_timeout':
            self._step_timeout = value
        elif name == 'integration_rate':
            self._start_timer(value)

    def now_ns(self):
        """
        Return the plant's time: simulated time, or the node's clock.

        :returns: integer nanoseconds
        """
        return self._sim_time_ns if self.simulated else self._node_ns()

    def _step_time_ns(self):
        """Return this step's nominal time: on a grid of whole periods."""
        if self.simulated:
            return self._sim_time_ns
        return self._grid.stamp(self._node_ns())

    def _on_command(self, msg):
        if self.model is None:
            return
        try:
            self._command = self._command_reader.read(msg)
        except MessageError as error:
            self._throttled.warning('bad command', f'ignoring joint_rate_cmd: {error}')
            return
        self._command_freshness.arrived(time.monotonic_ns(), self.now_ns())
        self._command_stamp_ns = stamp_ns(msg.header.stamp)
        if self.simulated and self._command_stamp_ns == self._state_stamp_ns:
            self._step()

    def _check_step_timeout(self):
        waited = (self._monotonic.now() - self._waiting_since).nanoseconds * 1e-9
        if waited > self._step_timeout:
            self._step()

    def _fresh_command(self):
        still = np.zeros(len(self.model.joints))
        if self._publisher_check.problem:
            return still
        fresh = self._command_freshness.fresh(time.monotonic_ns(), self.now_ns())
        return self._command if fresh else still

    def _forget_command(self):
        if self.model is not None:
            self._command = np.zeros(len(self.model.joints))
        self._command_freshness.forget()

    def stop_motion(self):
        """Stand the joints still: forget the command, as a drive's watchdog would."""
        self._forget_command()
        if self.model is not None:
            self.model.rates = np.zeros(len(self.model.joints))

    def _publishers_changed(self, before, problem):
        if problem:
            self.get_logger().error(f'{problem}: the joints stand still until one is left')
        elif before:
            # the last command may be the one that left: only one sent from now on moves
            self._forget_command()
            self.get_logger().info('one publisher on joint_rate_cmd again: following commands '
                                   'sent from now on')

    def _on_clock_jump(self, jump):
        self._throttled.warning(
            'clock jump', f'clock jumped by {jump.delta.nanoseconds * 1e-9:.3g} s: the joints '
            'stand still until a fresh command arrives')
        self._command_freshness.forget()

    def _step(self):
        if self.model is None:
            if self.simulated:
                self._waiting_since = self._monotonic.now()
            return
        answered = self._command_stamp_ns == self._state_stamp_ns
        if self._command_stamp_ns is not None and not answered:
            self.missed_commands += 1
        self.model.step(self._fresh_command(), self._period)
        self.steps += 1
        if self.simulated:
            self._sim_time_ns += round(self._period * 1e9)
        self.publish_state()

    def publish_state(self):
        """Publish the joints and the tip pose (and the clock when simulating)."""
        stamp = self._state_stamp_ns = self._step_time_ns()
        if self.simulated:
            self._clock_publisher.publish(ClockMsg(clock=time_msg(stamp)))
            self._waiting_since = self._monotonic.now()
        self._state_publisher.publish(self._messages.joint_state(
            stamp, self.model.joints.tolist(), self.model.rates.tolist()))
        self._pose_publisher.publish(self._messages.pose(stamp, self._frame_id,
                                                         *self.model.pose()))

    def diagnostic_report(self):
        """
        Return the plant's report: steps, missed commands, steps at a stop, its time.

        :returns: a :class:`~wrist_singularity.core.monitor.Report`
        """
        self._publisher_check.check(refresh=True)
        self._publisher_check.check_types()
        if self.model is None:
            return self._publisher_check.reported(Report(
                LEVEL_STALE, 'waiting for the robot description on '
                f"{self.get_parameter('robot_description_topic').value}", {}))
        level, message = LEVEL_OK, 'stepping'
        if self._publisher_check.problem:
            level, message = LEVEL_ERROR, f'{self._publisher_check.problem}: standing still'
        elif self.missed_commands:
            level, message = LEVEL_WARN, f'{self.missed_commands} steps without a fresh command'
        return self._publisher_check.reported(Report(level, message, {
            'steps': self.steps, 'missed_commands': self.missed_commands,
            'steps_at_joint_stop': self.model.stops, 'time': f'{self.now_ns() * 1e-9:.6f}',
            'simulated_time': self.simulated}))

    def _publish_diagnostics(self):
        self._diagnostics.publish()

    def _on_reset(self, request, response):
        if self.model is None:
            response.success = False
            response.message = 'no robot description yet'
            return response
        self.model.reset()
        self._forget_command()
        response.success = True
        names = self._joint_map.names if isinstance(self.model, ArmModel) else JOINT_NAMES
        response.message = 'joints reset to ' + ', '.join(
            f'{name}={math.degrees(angle):.1f} deg'
            for name, angle in zip(names, self.model.joints))
        self.get_logger().info(response.message)
        return response


def main(args=None):
    """
    Run the plant node.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run(PlantNode, args, __doc__.split('\n\n')[0].strip())


if __name__ == '__main__':
    sys.exit(main())
