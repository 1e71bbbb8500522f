"""
The controller node: hand rates in, joint-rate commands out.

Topics (all relative, so namespaces and remapping work):

* subscribes ``hand_rates`` (geometry_msgs/Twist): ``angular`` = ``(p, q, r)``
  in the hand frame, rad/s; ``linear`` is ignored;
* subscribes ``joint_states`` (sensor_msgs/JointState): measured joints,
  matched by name (``psi``, ``theta``, ``phi``, optional ``alpha``);
* publishes ``joint_rate_cmd`` (sensor_msgs/JointState): ``name`` and
  ``velocity`` (rad/s) of all four joints, stamped with the time of the
  joint state it was computed from;
* publishes ``/diagnostics`` (diagnostic_msgs/DiagnosticArray) once a second
  (:class:`~wrist_singularity.core.monitor.ControlMonitor`);
* with ``output_topic`` set, also publishes the rates as
  ``std_msgs/Float64MultiArray`` on it, in the order of ``output_joints``,
  as a ros2_control ``JointGroupVelocityController`` takes them.

One control step runs per joint state taken, at most ``control_rate`` times
a second by the states' stamps, with the latest hand rates.  A step's
length is the measured time since the last step, bounded
(:func:`~wrist_singularity.core.timing.step_length`).  Hand rates smaller
than ``hand_rate_deadband`` count as zero.  The ``policy`` parameter may
change at any time and applies from the next step; ``raw`` is refused while
``output_topic`` is set, unless ``allow_raw_output`` was given at start.

Nothing moves without fresh inputs from one writer each
(:mod:`~wrist_singularity.core.timing`):

* hand rates older than ``command_timeout`` count as zero;
* joint states are judged by their stamps (zero: stepped on at arrival;
  ahead of this node's clock, older than ``state_timeout`` or out of order:
  dropped), each kind warned of at most every 5 s;
* with no joint state taken for ``state_timeout``, it publishes zero rates
  every tenth of the timeout (at most 20 a second) until states return;
* with more than one publisher on ``joint_states`` or ``hand_rates`` it
  publishes zero rates and reports ERROR until one is left;
* a jump of its clock backwards forgets every input;
* on every way out (:mod:`~wrist_singularity.nodes.entry`) it publishes
  zero rates on every output.

Every watchdog runs on the monotonic clock as well as the node's, so a
frozen or jumping clock cannot switch one off.  The decisions are the
core's (:class:`~wrist_singularity.core.controller.Controller`); this node
converts the messages, runs the timers and logs.
"""

import sys
import time

from geometry_msgs.msg import TwistStamped
from rclpy.clock import Clock, ClockType, JumpThreshold
from rclpy.duration import Duration
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import SetBool

from wrist_singularity.core import paper
from wrist_singularity.core.arm import DescriptionError, free_axes_problem, parse_free_axes
from wrist_singularity.core.configuration import (arm_mode, arm_of, arm_problem, arm_rate_limits,
                                                  chain_map, configured_arm, mapped_wrist,
                                                  output_joints_of, STOP_WITHIN)
from wrist_singularity.core.controller import Controller, SETTINGS, state_age
from wrist_singularity.core.hand_input import (BASE, HAND, HandInput, SPEED_UNITS, TwistInput,
                                               UNITLESS)
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.monitor import LEVEL_ERROR, LEVEL_STALE, Report
from wrist_singularity.core.policies import (DEFAULT_DAMPING_MARGIN, DEFAULT_MAX_DAMPING,
                                             DEFAULT_REDUNDANCY_RATE, POLICIES, PolicySettings)
from wrist_singularity.core.policies.settings import arm_settings, MAX_ORIENTATION_TOLERANCE
from wrist_singularity.core.position_limits import limits_problem, NO_LIMITS
from wrist_singularity.core.singular import DEFAULT_BAND
from wrist_singularity.core.timing import StateSteps
from wrist_singularity.nodes.conversions import (hand_rates_from_msg, HAND_RATES_MESSAGES,
                                                 JointReader, MessageError, quote, RateCommand,
                                                 stamp_ns, twist_from_msg)
from wrist_singularity.nodes.diagnostics import Diagnostics
from wrist_singularity.nodes.entry import log_lines, node_time_ns, run, Throttled
from wrist_singularity.nodes.parameters import (arm_specs, declare, DESCRIPTION_QOS,
                                                destroyed_on_failure, distinct_names,
                                                fix_after_start, hand_rates_specs, joint_map_specs,
                                                MAX_LOOP_RATE, MAX_TIMEOUT, MAX_WRIST_RATE,
                                                MIN_LOOP_RATE, MIN_TIMEOUT, MIN_TIMEOUT_PERIODS,
                                                non_empty, one_of, ParameterError, positive, Spec,
                                                type_clash_refused, valid_topic,
                                                wrist_specs)
from wrist_singularity.nodes.publishers import PublisherCheck, warn_unacknowledged

DEFAULT_DEADBAND = 1e-3
"""Hand rates below this (rad/s, 0.06 deg/s) count as zero: joystick noise, float residue."""


def free_axes_check(value):
    """
    Check ``free_axes``: rotations among rx, ry, rz, each once, not all three.

    :param value: the names, separated by spaces or commas
    :returns: the reason, or None
    """
    return free_axes_problem(parse_free_axes(value))


def rate_limits_problem(value):
    """
    Check per-joint rate limits.

    :param value: list of limits (rad/s)
    :returns: the reason, or None
    """
    if not 1 <= len(value) <= MAX_CHAIN_JOINTS:
        return ('needs one limit per joint name (3 or 4 on a wrist, one per chain joint on an '
                'arm)')
    if not all(0.0 < limit <= MAX_WRIST_RATE for limit in value):
        return f'needs limits above 0 and at most {MAX_WRIST_RATE:.6g} rad/s'
    return None


PARAMETERS = (
    Spec('policy', 'scaled', 'How hand rates become joint rates: raw (inverse Jacobian), '
         'scaled (time scaling to the rate limits), redundant (fourth joint, eq. 7), gradient '
         '(fourth joint climbing the 3-axis margin), pinv (pseudo-inverse of the 4-joint '
         'Jacobian), nullspace (pinv moved away from the 4-axis singularity; recommended with a '
         'fourth joint) or dls (damped least squares). raw is refused while output_topic is '
         'set, unless allow_raw_output.',
         check=one_of(tuple(POLICIES)), constraints='one of: ' + ', '.join(POLICIES)),
    Spec('max_joint_rate', paper.MAX_JOINT_RATE,
         'Actuator limit on every joint rate for the limiting policies (rad/s).',
         check=positive, lower=0.0, upper=MAX_WRIST_RATE, unit='rad/s'),
    Spec('joint_rate_limits', [MAX_WRIST_RATE] * 4,
         'Per joint name, first to last: its own rate limit (rad/s); a joint is held to the '
         'smaller of this and max_joint_rate. Four values fit three joint names too.',
         check=rate_limits_problem,
         constraints=f'one per joint name, each in (0, {MAX_WRIST_RATE:.6g}]', unit='rad/s'),
    Spec('redundancy_rate', DEFAULT_REDUNDANCY_RATE,
         "Theta of eq. 7: the fourth joint's rate under the redundant policy (rad/s).",
         lower=0.0, upper=MAX_WRIST_RATE, unit='rad/s'),
    Spec('max_joint_accel', 0.0,
         'Limit on every joint rate change for the limiting policies (rad/s^2); 0: none. '
         f'Otherwise at least max_joint_rate / {STOP_WITHIN:g} s (on an arm, its fastest '
         "joint's rate limit), so every joint can stop within a second.",
         lower=0.0, upper=1000.0, unit='rad/s^2'),
    Spec('max_damping', DEFAULT_MAX_DAMPING,
         'dls policy: the damping lambda at the singularity (dimensionless).',
         check=positive, lower=0.0, upper=10.0),
    Spec('damping_margin', DEFAULT_DAMPING_MARGIN,
         'dls policy: |cos(theta)| below which the damping starts.',
         check=positive, lower=0.0, upper=1.0),
    Spec('singular_band', DEFAULT_BAND,
         'Singular values of the wrist Jacobian below this are filtered to zero at the '
         'singular set, where the inverse has no value, and the wrist turns off the set for '
         'what they lose (hand rad/s per joint rad/s; 0.01 is about 0.6 deg of theta).',
         check=positive, lower=0.0, upper=0.1),
    Spec('joint_position_limits', list(NO_LIMITS),
         'Stops of psi, theta, phi, alpha as lower, upper pairs (rad); the limiting policies '
         'slow the wrist so that none is passed. A range of exactly 2 pi: no stops.',
         check=limits_problem, constraints='8 finite numbers, lower < upper for each joint',
         unit='rad'),
    Spec('control_rate', 30.0, 'Highest rate of control steps (Hz); one step per joint state.',
         lower=MIN_LOOP_RATE, upper=MAX_LOOP_RATE, unit='Hz'),
    Spec('command_timeout', 0.5,
         'Hand rates older than this (s) count as zero, so a lost commander stops the wrist. '
         f'At least {MIN_TIMEOUT_PERIODS} control periods.',
         lower=MIN_TIMEOUT, upper=MAX_TIMEOUT, unit='s'),
    Spec('state_timeout', 0.5,
         'With no joint state taken for this long (s) the controller commands zero. At least '
         f'{MIN_TIMEOUT_PERIODS} control periods.', lower=MIN_TIMEOUT, upper=MAX_TIMEOUT,
         unit='s'),
    Spec('hand_rate_deadband', DEFAULT_DEADBAND,
         'Hand rates whose magnitude is below this (rad/s) count as zero, under every policy.',
         lower=0.0, upper=0.1, unit='rad/s'),
    *hand_rates_specs('takes'),
    Spec('base_frame', 'forearm',
         "frame_id of a TwistStamped given in the base frame {F}, tip_pose's frame; turned "
         'into the hand frame with the measured orientation. Fixed at start.',
         check=non_empty, read_only=True),
    Spec('command_in_type', SPEED_UNITS,
         f'Units of hand_rates: {SPEED_UNITS} (rad/s) or {UNITLESS} (each component in '
         '[-1, 1], times unitless_scale), as MoveIt Servo. Fixed at start.',
         check=one_of((SPEED_UNITS, UNITLESS)),
         constraints=f'one of: {SPEED_UNITS}, {UNITLESS}', read_only=True),
    Spec('unitless_scale', paper.HAND_RATE,
         'Hand rate of a unitless component of 1 (rad/s).', check=positive, lower=0.0,
         upper=MAX_WRIST_RATE, unit='rad/s'),
    Spec('start_paused', False,
         'Start paused: zero rates until ~/pause is called with false. Fixed at start.',
         read_only=True),
    Spec('output_topic', '',
         'Also publish the rates as std_msgs/Float64MultiArray here (for a ros2_control '
         'velocity controller), e.g. /wrist_velocity_controller/commands; empty: off. Fixed '
         'at start.', check=valid_topic, read_only=True),
    *joint_map_specs('joint_states and joint_rate_cmd'),
    *wrist_specs(tool=False),
    Spec('output_joints', list(JOINT_NAMES),
         'Joint order of the Float64MultiArray output, as the velocity controller takes it: '
         'robot joint names, every wrist joint among them; the others get 0. Left at its '
         'default: joint_names. Fixed at start.',
         check=distinct_names, constraints='distinct names, every joint_names among them',
         read_only=True),
    Spec('unitless_linear_scale', 0.4,
         "Arm: tip speed of a unitless linear component of 1 (m/s), as MoveIt Servo's "
         'scale.linear.', check=positive, lower=0.0, upper=10.0, unit='m/s'),
    *arm_specs('drives'),
    Spec('orientation_tolerance', 0.0,
         "Arm, policies tolerance, pinv and nullspace: how far the tool's orientation may "
         'deviate from the commanded one (rad) while the tip keeps its path; the deviation is '
         'fed back and reported as orientation_deviation. 0: none, the tip slows instead (time '
         'scaling). With free_axes, on the rotations the task constrains.',
         lower=0.0, upper=MAX_ORIENTATION_TOLERANCE, unit='rad'),
    Spec('free_axes', '',
         "Arm: rotations of the tool left free, about the tip link's axes: any of rx, ry, rz, "
         "separated by spaces or commas (a torch or a drill: 'rz'); their twist components are "
         'ignored, and the spare degree of freedom serves pinv and nullspace. Empty: none. '
         'Fixed at start.', check=free_axes_check, read_only=True),
    Spec('allow_raw_output', False,
         'Accept the raw policy while output_topic is set (its rates are unbounded near the '
         'singularity). Fixed at start.', read_only=True),
)

DEFAULT_RATE_LIMITS = [MAX_WRIST_RATE] * len(JOINT_NAMES)
"""``joint_rate_limits``' default: on an arm, left so, the URDF's limits alone."""

WRIST_LIMITS = ('max_joint_rate', 'joint_position_limits')
"""The wrist's limits, which an arm takes from its URDF instead."""

MAX_CHAIN_JOINTS = 16
"""Most joints a chain's per-joint parameters may list."""

FIXED_AFTER_START = ('use_sim_time',)
"""Parameters rclpy declares that this node holds fixed once it runs."""

WATCHDOG_PERIOD = (0.05, 0.005)
"""Longest and shortest period (s) of the joint-state watchdog while the states are lost."""


def consistent(values):
    """
    Check the controller's parameters against each other.

    :param values: every parameter's value, by name
    :returns: the reason they do not fit together, or None
    """
    periods = MIN_TIMEOUT_PERIODS / values['control_rate']
    for name in ('command_timeout', 'state_timeout'):
        if values[name] < periods:
            return (f'{name} {values[name]} s is shorter than {MIN_TIMEOUT_PERIODS} periods of '
                    f"control_rate {values['control_rate']} Hz ({periods:.3g} s)")
    accel, rate = values['max_joint_accel'], values['max_joint_rate']
    if 0.0 < accel < rate / STOP_WITHIN and not arm_mode(values):
        return (f'max_joint_accel {accel} rad/s^2 cannot stop the wrist from max_joint_rate '
                f'{rate} rad/s within {STOP_WITHIN:g} s: use 0 (none) or at least '
                f'{rate / STOP_WITHIN:.3g}')
    if values['hand_frame'] == values['base_frame']:
        return f"hand_frame and base_frame are both {values['hand_frame']!r}: name two frames"
    if values['policy'] == 'raw' and values['output_topic'] and not values['allow_raw_output']:
        return ('policy raw is refused while output_topic is set: its rates are unbounded near '
                'the singularity (start with allow_raw_output:=true to accept it)')
    if arm_mode(values):
        return arm_consistent(values)
    joint_map, wrist, reason = mapped_wrist(values)
    if reason:
        return reason
    if len(values['joint_rate_limits']) not in (3, 4):
        return 'joint_rate_limits needs one limit per joint name (3 or 4 on a wrist)'
    if len(values['joint_rate_limits']) < len(joint_map.names):
        return (f"joint_rate_limits has {len(values['joint_rate_limits'])} values for "
                f'{len(joint_map.names)} joint names')
    reason = POLICIES[values['policy']].unsupported(wrist)
    if reason:
        return reason
    outputs = output_joints_of(values, joint_map)
    missing = [name for name in joint_map.names if name not in outputs]
    if values['output_topic'] and missing:
        return f'output_joints lacks the wrist joints {missing}: their rates would be lost'
    return None


def arm_consistent(values):
    """
    Check the controller's parameters for an arm.

    :param values: every parameter's value, by name
    :returns: the reason they do not fit the arm, or None
    """
    if not POLICIES[values['policy']].runs_on_arm:
        usable = ', '.join(name for name, policy in POLICIES.items() if policy.runs_on_arm)
        return f"policy {values['policy']} runs on a wrist only; on an arm choose one of: {usable}"
    arm, reason = configured_arm(values)
    if arm is None:
        return reason
    return (arm_problem(values, arm, DEFAULT_RATE_LIMITS)
            or POLICIES[values['policy']].unsupported(arm))


OWN_TOPICS = ('joint_states', 'hand_rates', 'joint_rate_cmd')
"""The controller's inputs and its JointState output, which ``output_topic`` must not name."""


def refuse_own_topic(node, output_topic):
    """
    Refuse an ``output_topic`` that resolves to one of the controller's own topics.

    rclpy would fail later with "invalid allocator"; a foreign topic of another
    type is refused by :func:`type_clash_refused`.

    :param node: the controller
    :param output_topic: the parameter's value
    :raises ParameterError: naming the clash
    """
    resolved = node.resolve_topic_name(output_topic)
    for name in OWN_TOPICS:
        if node.resolve_topic_name(name) == resolved:
            raise ParameterError(f'{node.get_name()}: output_topic {output_topic!r} is the '
                                 f"controller's own {resolved}: name the velocity interface's "
                                 'topic, e.g. /forward_velocity_controller/commands')


class ControllerNode(Node):
    """
    Turn commanded hand rates into joint-rate commands under a policy.

    :param kwargs: passed to ``rclpy.node.Node`` (context, parameter
        overrides, arguments, ...)
    """

    def __init__(self, **kwargs):
        super().__init__('controller', **kwargs)
        with destroyed_on_failure(self):
            self._throttled = Throttled(self)
            values = declare(self, PARAMETERS, consistent=consistent)
            self.core = None
            """The decisions (:class:`~wrist_singularity.core.controller.Controller`); None
            while an arm's description has not arrived on its topic."""
            self.arm = None
            self._description = ''
            self._description_problem = None
            self._blocked = None
            self._monotonic = Clock(clock_type=ClockType.STEADY_TIME)
            self.add_post_set_parameters_callback(self._apply_parameters)
            self._command_publisher = self.create_publisher(JointState, 'joint_rate_cmd', 10)
            self._output_publisher = None
            if values['output_topic']:
                refuse_own_topic(self, values['output_topic'])
                with type_clash_refused(self, 'output_topic', values['output_topic'],
                                        Float64MultiArray):
                    self._output_publisher = self.create_publisher(
                        Float64MultiArray, values['output_topic'], 10)
            if not arm_mode(values):
                joint_map, wrist, _ = mapped_wrist(values)
                self._install(wrist, joint_map, HandInput(
                    values['command_timeout'], values['hand_rate_deadband'],
                    values['command_in_type'], values['unitless_scale'], wrist),
                    PolicySettings(chain=wrist, **{name: values[name] for name in SETTINGS}),
                    output_joints_of(values, joint_map),
                    {values['hand_frame']: HAND, values['base_frame']: BASE},
                    values['start_paused'])
            elif values['robot_description']:
                self._install_arm(configured_arm(values)[0], values['start_paused'])
                self._description = values['robot_description']
            self._start_paused = values['start_paused']
            self._hand_rates_type = HAND_RATES_MESSAGES[values['hand_rates_type']]
            self._publisher_check = PublisherCheck(self, self._publishers_changed)
            with type_clash_refused(self, 'hand_rates_type', 'hand_rates',
                                    self._hand_rates_type):
                self._publisher_check.subscribe(self._hand_rates_type, 'hand_rates',
                                                self._on_hand_rates, chosen_by='hand_rates_type')
            self.create_service(SetBool, '~/pause', self._on_pause)
            self._publisher_check.subscribe(JointState, 'joint_states', self._on_joint_state)
            if values['robot_description_topic']:
                with type_clash_refused(self, 'robot_description_topic',
                                        values['robot_description_topic'], String):
                    self.create_subscription(String, values['robot_description_topic'],
                                             self._on_description, DESCRIPTION_QOS)
            # a frozen node clock (a dead simulated-time source) must not silence the reports
            self._diagnostics = Diagnostics(self, 'wrist singularity', self._period_report,
                                            lambda: self._node_ns(), backstop=self._monotonic)
            self._sim_time = self.get_parameter('use_sim_time').value
            self._watchdog = None
            self._watching = False
            self._start_watchdog(values['state_timeout'])
            self._jump_handle = self.get_clock().create_jump_callback(
                JumpThreshold(min_forward=None, min_backward=Duration(nanoseconds=-1),
                              on_clock_change=True), post_callback=self._on_clock_jump)
            fix_after_start(self, FIXED_AFTER_START)
            self._node_ns = node_time_ns(self)
            # the first line rclpy logs looks up every loaded module (about 25 ms here): at start,
            # not in a control step
            if self.arm is not None:
                robot = (f'an arm of {len(self.arm.joint_names)} joints from '
                         f'{self.arm.base_link} to {self.arm.tip_link}')
            elif arm_mode(values):
                robot = f"an arm whose description comes on {values['robot_description_topic']}"
            else:
                robot = f'a {self.core.settings.chain.axes} wrist'
            self.get_logger().info(
                f"policy {values['policy']} on {robot}, at most "
                f"{values['control_rate']:g} Hz; commands stale after "
                f"{values['command_timeout']:g} s")

    def _install(self, chain, joint_map, command, settings, output_joints, frames, paused):
        values = {name: self.get_parameter(name).value
                  for name in ('state_timeout', 'control_rate', 'policy')}
        steps = StateSteps(state_age(values['state_timeout'], values['control_rate'],
                                     MIN_TIMEOUT_PERIODS),
                           values['state_timeout'], values['control_rate'], 'joint_states')
        self.core = Controller(settings, values['policy'], command, steps, paused)
        self.core.blocked = self._blocked
        self._joint_map = joint_map
        self._frames = frames
        self._state_reader = JointReader(joint_map, 'position')
        self._messages = RateCommand(joint_map, output_joints)

    def _install_arm(self, arm, paused):
        values = {spec.name: self.get_parameter(spec.name).value for spec in PARAMETERS}
        tunables = {name: values[name] for name in SETTINGS
                    if name not in WRIST_LIMITS + ('joint_rate_limits',)}
        settings = arm_settings(arm, arm_rate_limits(values, DEFAULT_RATE_LIMITS), **tunables)
        command = TwistInput(values['command_timeout'], values['hand_rate_deadband'],
                             values['command_in_type'], values['unitless_scale'], arm,
                             values['unitless_linear_scale'])
        outputs = tuple(values['output_joints'])
        frames = {link: link for link in arm.links}
        frames[arm.base_link] = BASE
        self.arm = arm
        warning = arm.free_axis_problem()
        if warning:
            self.get_logger().warning(warning)
        self._install(arm, chain_map(arm), command, settings,
                      arm.joint_names if outputs == JOINT_NAMES else outputs, frames, paused)

    def _on_description(self, msg):
        self._take_description(msg.data, self.get_parameter('robot_description_topic').value)

    def _take_description(self, text, source):
        if text == self._description and self._description_problem is None:
            return
        values = {spec.name: self.get_parameter(spec.name).value for spec in PARAMETERS}
        try:
            arm = arm_of(text, values['base_link'], values['tip_link'],
                         parse_free_axes(values['free_axes']))
            problem = arm_problem(values, arm, DEFAULT_RATE_LIMITS) or (
                POLICIES[values['policy']].unsupported(arm))
        except DescriptionError as error:
            problem = str(error)
        paused = self.core.paused if self.core is not None else self._start_paused
        if self.core is not None:
            # stop on the description in force before anything changes
            self._publish_rates(self._node_ns(), self.core.hold_still())
        if problem:
            self._description_problem = f'robot description from {source} refused: {problem}'
            self.get_logger().error(f'{self._description_problem}; commanding zero until a '
                                    'description that fits arrives')
            return
        changed = self.core is not None
        self._description_problem = None
        self._description = text
        self._install_arm(arm, paused)
        self.get_logger().info(
            f"{'new ' if changed else ''}robot description from {source}: "
            f'{len(arm.joint_names)} joints from {arm.base_link} to {arm.tip_link} '
            f"({', '.join(arm.joint_names)}){'; following it from rest' if changed else ''}")

    @property
    def policy(self):
        """
        Return the active policy, or None while there is no robot yet.

        :returns: a :class:`wrist_singularity.core.policies.Policy`
        """
        return None if self.core is None else self.core.policy

    def _now(self):
        # time.monotonic_ns is the steady clock the watchdog timers run on, at a tenth of the cost
        return time.monotonic_ns(), self._node_ns()

    def _log(self, lines):
        log_lines(self, self._throttled, lines)

    def _start_watchdog(self, state_timeout):
        if self._watchdog is not None:
            self.destroy_timer(self._watchdog)
        self._watch_period = min(WATCHDOG_PERIOD[0], max(WATCHDOG_PERIOD[1], state_timeout / 10))
        self._watchdog = self.create_timer(self._watch_period, self._on_watchdog,
                                           clock=self._monotonic)
        self._watch_states()

    def _watch_states(self):
        # the watchdog wakes only when the states may have gone stale: at the deadline of the
        # latest one while they come, every tenth of the timeout while they are lost (the zero
        # rates go out again each time), never before the first one
        if self.core is None:
            self._watchdog.cancel()
            self._watching = False
            return
        steps = self.core.steps
        if self.core.states_lost:
            delay = self._watch_period
        elif steps.ever:
            delay = steps.remaining(*self._now())
            if self._sim_time:
                # simulated time may run faster than the monotonic clock the timer is on
                delay = min(delay, self._watch_period)
        else:
            self._watchdog.cancel()
            self._watching = False
            return
        self._watchdog.timer_period_ns = round(max(delay, WATCHDOG_PERIOD[1]) * 1e9)
        self._watchdog.reset()
        self._watching = True

    def _on_watchdog(self):
        if self.core is None:
            return
        hold, lines = self.core.check_states(*self._now())
        self._log(lines)
        if hold:
            self._publish_rates(self._node_ns(), self.core.still)
        self._watch_states()

    def _apply_parameters(self, parameters):
        changed = {parameter.name: parameter.value for parameter in parameters}
        if 'robot_description' in changed:
            self._take_description(changed.pop('robot_description'), 'robot_description')
        if self.core is None:
            return
        if self.arm is not None:
            # an arm's limits are its URDF's: joint_rate_limits may only lower them
            for name in WRIST_LIMITS:
                changed.pop(name, None)
            if 'joint_rate_limits' in changed:
                changed['joint_rate_limits'] = arm_settings(
                    self.arm, arm_rate_limits(changed, DEFAULT_RATE_LIMITS)).joint_rate_limits
        self._log(self.core.update(changed))
        if 'state_timeout' in changed or 'control_rate' in changed:
            values = {name: changed.get(name, self.get_parameter(name).value)
                      for name in ('state_timeout', 'control_rate')}
            steps = self.core.steps
            steps.timeout = values['state_timeout']
            steps.stamps.max_age = state_age(values['state_timeout'], values['control_rate'],
                                             MIN_TIMEOUT_PERIODS)
            self._start_watchdog(values['state_timeout'])

    def _on_clock_jump(self, jump):
        self._throttled.warning(
            'clock jump', f'clock jumped by {jump.delta.nanoseconds * 1e-9:.3g} s: forgetting '
            'the inputs, commanding zero until fresh ones arrive')
        if self.core is not None:
            self.core.forget_inputs()

    def _refuse_hand_rates(self, error):
        self._throttled.warning('bad hand rates', f'ignoring hand_rates: {error}')

    def _on_hand_rates(self, msg):
        if self.core is None:
            return
        stamp, frame = None, (HAND if self.arm is None else BASE)
        if self._hand_rates_type is TwistStamped:
            frame = self._frames.get(msg.header.frame_id)
            if frame is None:
                self._throttled.warning(
                    'frame',
                    f'ignoring hand_rates in frame {quote([msg.header.frame_id])}: expected '
                    f'{quote(list(self._frames))}')
                return
            stamp, msg = stamp_ns(msg.header.stamp), msg.twist
        try:
            rates = hand_rates_from_msg(msg) if self.arm is None else twist_from_msg(msg)
        except MessageError as error:
            self._refuse_hand_rates(error)
            return
        self._log(self.core.take_command(rates, frame, *self._now(), stamp_ns=stamp))

    def _on_pause(self, request, response):
        if self.core is None:
            self._start_paused = request.data
            response.success = True
            response.message = (f"{'paused' if request.data else 'running'}: no robot "
                                'description yet')
            return response
        changed, response.message = self.core.pause(request.data)
        response.success = True
        if changed:
            if request.data:
                self._publish_rates(self._node_ns(), self.core.still)
            self.get_logger().info(response.message)
        return response

    def _on_joint_state(self, msg):
        if self.core is None:
            self._throttled.warning('no description', 'ignoring joint_states: no robot '
                                    'description yet on '
                                    f"{self.get_parameter('robot_description_topic').value}")
            return
        if self._description_problem:
            self._publish_rates(stamp_ns(msg.header.stamp) or self._node_ns(),
                                self.core.hold_still())
            return
        try:
            joints = self._state_reader.read(msg)
        except MessageError as error:
            self._throttled.warning('bad state', f'ignoring joint_states: {error}')
            return
        resumed = self.core.states_lost
        stamp, rates, lines = self.core.take_state(joints, stamp_ns(msg.header.stamp),
                                                   *self._now())
        if rates is not None:
            self._publish_rates(stamp, rates)
        if lines:
            self._log(lines)
        if resumed or not self._watching:
            self._watch_states()

    def _publish_rates(self, stamp, rates):
        self._command_publisher.publish(self._messages.joint_state(stamp, rates))
        if self._output_publisher is not None:
            self._output_publisher.publish(self._messages.array(rates))

    def stop_motion(self):
        """Publish zero rates on every output, wait briefly for them to be received, or warn."""
        if self.core is None:
            return
        self._publish_rates(self._node_ns(), self.core.hold_still())
        warn_unacknowledged(self.get_logger(), 'zero rates',
                            (self._command_publisher, self._output_publisher))

    def _publishers_changed(self, before, problem):
        self._blocked = problem
        if self.core is not None:
            self._log(self.core.publishers_changed(before, problem))

    def diagnostic_report(self):
        """
        Return the controller's report since the last one.

        :returns: a :class:`~wrist_singularity.core.monitor.Report`
        """
        self._publisher_check.check(refresh=True)
        self._publisher_check.check_types()
        return self._publisher_check.reported(self._own_report())

    def _own_report(self):
        if self.core is None:
            return Report(LEVEL_STALE, 'waiting for the robot description on '
                          f"{self.get_parameter('robot_description_topic').value}", {})
        report = self.core.report()
        if self._description_problem:
            return Report(LEVEL_ERROR, f'{self._description_problem}: commanding zero',
                          report.values)
        return report

    def _period_report(self):
        report = self.diagnostic_report()
        if self.core is not None:
            self.core.monitor.start_period()
        return report

    def _publish_diagnostics(self):
        self._diagnostics.publish()


def main(args=None):
    """
    Run the controller node.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status
    """
    return run(ControllerNode, args, __doc__.split('\n\n')[0].strip())


if __name__ == '__main__':
    sys.exit(main())
