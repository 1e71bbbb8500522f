"""
Declared, described and validated ROS parameters for the nodes.

Each node lists its parameters as :class:`Spec` entries.  :func:`declare`
declares them with a ``ParameterDescriptor`` (description, range, constraint
text) and installs one on-set callback that checks every new value; a bad
value is refused with ``SetParametersResult(successful=False, reason=...)``,
which ``ros2 param set`` prints, and the old value stays.  Nodes apply a
change in a post-set callback, so state only changes after success.

A bad value given at start (``-p`` or ``--params-file``) is reported as a
:class:`ParameterError`: the node refuses to start, with the reason, instead
of driving actuators with a value nobody meant.  :func:`fix_after_start`
refuses any later change of the parameters a node cannot change safely
while it runs (``use_sim_time``, which rclpy declares itself, among them).

Units: SI (rad, rad/s, s, Hz), REP 103.
"""

from contextlib import contextmanager
from dataclasses import dataclass
import math
from typing import Callable, Optional

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              InvalidTopicNameException)
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.validate_topic_name import validate_topic_name
from std_msgs.msg import String

from wrist_singularity.core import paper
from wrist_singularity.core.arm import DescriptionError
from wrist_singularity.core.configuration import (arm_mode, arm_of, chain_map,
                                                  DEFAULT_DIRECTIONS, DEFAULT_OFFSETS,
                                                  mapped_wrist)
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.wrist import PAPER_AXES, TOOL_AXES, wrist_problem
from wrist_singularity.nodes.conversions import HAND_RATES_MESSAGES, JointReader


MAX_TIMEOUT = 5.0
"""Longest watchdog timeout (s): a lost input stops the wrist within seconds."""

MIN_TIMEOUT = 0.002
"""Shortest watchdog timeout (s); a node also needs it to span MIN_TIMEOUT_PERIODS periods."""

MIN_TIMEOUT_PERIODS = 3
"""A timeout spans at least this many periods, so one late message does not stop the wrist."""

MIN_LOOP_RATE, MAX_LOOP_RATE = 1.0, 1000.0
"""Range of the nodes' step rates (Hz)."""

MAX_WRIST_RATE = 4.0 * math.pi
"""Largest joint rate a parameter may allow (rad/s): 720 deg/s, beyond any wrist's drives."""


class ParameterError(RuntimeError):
    """A parameter given at start was refused; the text says which and why."""


@dataclass(frozen=True)
class Spec:
    """
    One parameter: name, default, description and check.

    :param name: parameter name
    :param default: default value; its type is the parameter's type
    :param description: one line for ``ros2 param describe``, units included
    :param check: returns the reason a value is bad, or None when it is good
    :param lower: lower end of a double parameter's range
    :param upper: upper end of a double parameter's range
    :param constraints: text for the descriptor's ``additional_constraints``
    :param read_only: the value is fixed at start
    :param unit: the SI unit of the value (``rad``, ``rad/s``, ``s``, ...), for the docs
    """

    name: str
    default: object
    description: str
    check: Optional[Callable[[object], Optional[str]]] = None
    lower: Optional[float] = None
    upper: Optional[float] = None
    constraints: str = ''
    read_only: bool = False
    unit: str = ''

    def descriptor(self):
        """
        Return the ``ParameterDescriptor`` of this parameter.

        :returns: descriptor with description, constraints and range
        """
        descriptor = ParameterDescriptor(description=self.description,
                                         additional_constraints=self.constraints,
                                         read_only=self.read_only)
        if self.lower is not None:
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=self.lower, to_value=self.upper, step=0.0)]
        return descriptor

    def problem(self, value):
        """
        Return the reason ``value`` is bad for this parameter, or None.

        Type and range (including inf and NaN) are checked by rclpy before,
        from the descriptor; this adds the parameter's own check.

        :param value: a proposed value
        :returns: a sentence, or None when the value is good
        """
        if self.check is not None:
            reason = self.check(value)
            if reason:
                return f'{self.name} {reason}, got {list(value) if _is_array(value) else value}'
        return None


def _is_array(value):
    return not isinstance(value, (str, bytes)) and hasattr(value, '__len__')


def positive(value):
    """
    Check that a number is positive.

    :param value: number
    :returns: the reason, or None
    """
    return None if value > 0.0 else 'must be positive'


def one_of(choices):
    """
    Return a check that a string is one of ``choices``.

    :param choices: the allowed strings
    :returns: check function
    """
    def check(value):
        return None if value in choices else 'must be one of: ' + ', '.join(choices)
    return check


def finite_array(length=None, multiple_of=None, minimum=1):
    """
    Return a check for an array of finite doubles of a given length.

    :param length: exact length, or None
    :param multiple_of: length must be a multiple of this, or None
    :param minimum: smallest length
    :returns: check function
    """
    def check(value):
        if length is not None and len(value) != length:
            return f'needs exactly {length} numbers'
        if multiple_of is not None and (len(value) % multiple_of or len(value) < minimum):
            return f'needs a multiple of {multiple_of} numbers, at least {minimum}'
        if not all(math.isfinite(x) for x in value):
            return 'needs finite numbers'
        return None
    return check


def declare(node, specs, consistent=None):
    """
    Declare parameters on a node and validate every later change.

    :param node: the ``rclpy.node.Node``
    :param specs: iterable of :class:`Spec`
    :param consistent: optional check across parameters: given all values
        by name (the proposed ones merged in), returns the reason they do not
        fit together, or None
    :returns: dict of the declared values, by name
    :raises ParameterError: when a value given at start is refused
    """
    by_name = {spec.name: spec for spec in specs}

    def on_set(parameters):
        for parameter in parameters:
            spec = by_name.get(parameter.name)
            reason = spec.problem(parameter.value) if spec else None
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        if consistent is not None and all(node.has_parameter(name) for name in by_name):
            merged = {name: node.get_parameter(name).value for name in by_name}
            merged.update({p.name: p.value for p in parameters if p.name in by_name})
            reason = consistent(merged)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    values = {}
    for spec in by_name.values():
        try:
            values[spec.name] = node.declare_parameter(
                spec.name, spec.default, spec.descriptor()).value
        except InvalidParameterTypeException as error:
            raise ParameterError(f"{node.get_name()}: parameter '{spec.name}' has the wrong "
                                 f'type: {error}') from None
        except InvalidParameterValueException as error:
            raise ParameterError(f"{node.get_name()}: parameter '{spec.name}' refused: "
                                 f'{error}') from None
    reason = consistent(values) if consistent is not None else None
    if reason:
        raise ParameterError(f'{node.get_name()}: parameters refused: {reason}')
    return values


def fix_after_start(node, names):
    """
    Refuse, from now on, every change of the named parameters, with the reason.

    :param node: the ``rclpy.node.Node``, fully started
    :param names: parameter names
    """
    names = frozenset(names)

    def on_set(parameters):
        for parameter in parameters:
            if parameter.name in names and (
                    parameter.value != node.get_parameter(parameter.name).value):
                return SetParametersResult(
                    successful=False,
                    reason=f'{parameter.name} is fixed after start: restart the node to '
                           'change it')
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)


@contextmanager
def destroyed_on_failure(node):
    """
    Destroy a node whose construction fails, then let the error go on.

    A node left half-built keeps its entry in rcl's /rosout table, and later
    nodes of the same name would log into it.

    :param node: the ``rclpy.node.Node`` being built
    :yields: nothing
    """
    try:
        yield
    except BaseException:
        node.destroy_node()
        raise


@contextmanager
def type_clash_refused(node, parameter, topic, msg_type):
    """
    Turn a topic's type clash (in one process) into a refusal with the parameter to change.

    :param node: the ``rclpy.node.Node`` creating the publisher or subscription
    :param parameter: the parameter that chose the topic or its type
    :param topic: the topic's name
    :param msg_type: the message class the node wanted
    :yields: nothing
    :raises ParameterError: when rclpy refused the topic
    """
    try:
        yield
    except Exception as error:  # rclpy raises several kinds for a clash
        raise ParameterError(f'{node.get_name()}: {parameter}: {topic} cannot carry '
                             f'{msg_type.__module__.split(".")[0]}/{msg_type.__name__} '
                             f'here: {error}') from None


HAND_RATES_TYPES = tuple(HAND_RATES_MESSAGES)
"""Values of ``hand_rates_type``."""


def hand_rates_specs(what):
    """
    Return the parameters that say how ``hand_rates`` is sent: its type and the hand frame.

    :param what: what the node does with hand_rates, for the descriptions
    :returns: tuple of :class:`Spec`
    """
    return (
        Spec('hand_rates_type', 'twist',
             f'Message type of hand_rates, which this node {what}: twist (geometry_msgs/Twist, '
             'in the hand frame) or twist_stamped (geometry_msgs/TwistStamped with a frame_id '
             'and a stamp, as teleop devices and MoveIt Servo send). The same on every node of '
             'a wrist. Fixed at start.', check=one_of(HAND_RATES_TYPES),
             constraints='one of: ' + ', '.join(HAND_RATES_TYPES), read_only=True),
        Spec('hand_frame', 'hand', 'frame_id of a TwistStamped in the hand frame {H}. Fixed at '
             'start.', check=non_empty, read_only=True),
    )


def non_empty(value):
    """
    Check a non-empty name.

    :param value: text
    :returns: the reason, or None
    """
    return None if value else 'must not be empty'


def distinct_names(value):
    """
    Check a list of distinct, non-empty names.

    :param value: list of names
    :returns: the reason, or None
    """
    if not value or any(not name for name in value) or len(set(value)) != len(value):
        return 'needs distinct, non-empty names'
    return None


def _axes_problem(value):
    # the Spec names the parameter itself
    reason = wrist_problem(value)
    return reason.replace('wrist_axes ', '', 1) if reason else None


def wrist_specs(tool=True):
    """
    Return the parameters that describe the wrist's geometry: its axes, and the tool's.

    :param tool: include ``tool_axis`` (the nodes that place the tip)
    :returns: tuple of :class:`Spec`
    """
    axes = Spec('wrist_axes', PAPER_AXES,
                'Joint axes from first to last, each about the axis of that name left by the '
                'joints before it: an Euler or Tait-Bryan sequence (zyx: the paper; zyz, yzy: '
                'roll-pitch-roll), and a fourth letter for the redundant joint (zyxz). With '
                'three joint_names the first three. Fixed at start.',
                check=_axes_problem, read_only=True,
                constraints='3 or 4 of x, y, z, no letter twice in a row')
    if not tool:
        return (axes,)
    return (axes, Spec('tool_axis', 'x', 'The hand axis the probe or tool lies along (x in '
                                         'the paper; most tools z). Fixed at start.',
                       check=one_of(TOOL_AXES), constraints='one of: x, y, z', read_only=True))


def tip_pose_specs():
    """
    Return the two parameters that place the tip pose: probe length and frame.

    :returns: tuple of :class:`Spec`
    """
    return (
        Spec('probe_length', paper.PROBE_LENGTH,
             'Distance of the probe tip from the wrist centre.', check=positive, lower=0.0,
             upper=1e6),
        Spec('frame_id', 'forearm', 'Frame of tip_pose: the fixed forearm frame {F}.',
             check=non_empty),
    )


def joint_map_specs(what):
    """
    Return the three parameters that map the package's joints to a robot's.

    :param what: which node's messages they describe, for the descriptions
    :returns: tuple of :class:`Spec`
    """
    return (
        Spec('joint_names', list(JOINT_NAMES),
             f"The robot's names of the wrist joints in {what}, first to last: three (a "
             '3-axis wrist) or four (with the redundant joint); left at the default with three '
             'wrist_axes, the first three. Other joints are ignored. Fixed at start.',
             check=distinct_names, read_only=True),
        Spec('joint_offsets', list(DEFAULT_OFFSETS),
             "Per joint name: added to the package's angle (after the direction) to get the "
             "robot's (rad). Fixed at start.", check=finite_array(), read_only=True, unit='rad'),
        Spec('joint_directions', list(DEFAULT_DIRECTIONS),
             "Per joint name: +1 if the robot's joint turns as the package's, -1 if the other "
             'way. Fixed at start.', read_only=True),
    )


def description_problem(value):
    """
    Check a URDF given as ``robot_description``: empty (the wrist), or XML with a robot.

    The chain itself is checked with ``base_link`` and ``tip_link`` (the node's
    cross-check), where the reason can name the links.

    :param value: the XML, or ''
    :returns: the reason, or None
    """
    if not value:
        return None
    if len(value) > MAX_DESCRIPTION:
        return f'is longer than {MAX_DESCRIPTION} characters'
    return None


MAX_DESCRIPTION = 10_000_000
"""Longest robot description taken (characters): a large arm's URDF with its meshes named is
well under a megabyte."""


DESCRIPTION_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""How robot_state_publisher publishes /robot_description: the last one kept for late
joiners, as every node that takes ``robot_description_topic`` subscribes."""


def follow_robot(node, values, take):
    """
    Give a node that only looks at the robot (tip_pose, markers) its robot, now and as it comes.

    :param node: the node
    :param values: its parameter values
    :param take: callable taking a description's XML, called with ``robot_description`` now
        (for an arm) and with every ``std_msgs/String`` on ``robot_description_topic``
    :returns: the wrist's joint map and geometry, or ``(None, None)`` for an arm
    """
    joint_map = wrist = None
    if not arm_mode(values):
        joint_map, wrist, _ = mapped_wrist(values)
    elif values['robot_description']:
        take(values['robot_description'])
    if values['robot_description_topic']:
        node.create_subscription(String, values['robot_description_topic'],
                                 lambda msg: take(msg.data), DESCRIPTION_QOS)
    return joint_map, wrist


def arm_and_reader(node, values, text, what):
    """
    Return the arm a description gives between the node's links, and its joint reader.

    :param node: the node, to log a refusal on
    :param values: its parameter values, with ``base_link`` and ``tip_link``
    :param text: the description's XML
    :param what: what the node publishes, for the refusal's words
    :returns: ``(arm, JointReader)``, or ``(None, None)`` after logging why it is refused
    """
    try:
        arm = arm_of(text, values['base_link'], values['tip_link'])
    except DescriptionError as error:
        node.get_logger().error(f'robot description refused: {error}; no {what} until one '
                                'that fits arrives')
        return None, None
    return arm, JointReader(chain_map(arm))


def arm_specs(what):
    """
    Return the parameters that give a node a whole arm: its description and its chain.

    :param what: what the node does with the arm, for the descriptions
    :returns: tuple of :class:`Spec`
    """
    return (
        Spec('robot_description', '',
             f'The robot URDF (its XML, as MoveIt and robot_state_publisher take it): the node '
             f'{what} the chain from base_link to tip_link, every movable joint, under the '
             "URDF's names, rate and position limits. Empty: the wrist (the other parameters). "
             'May change while running: the robot stops, then follows the new one; a '
             'description that does not fit is refused with the reason.',
             check=description_problem),
        Spec('robot_description_topic', '',
             'Take the URDF from this std_msgs/String topic instead (reliable, transient '
             'local, as robot_state_publisher publishes /robot_description); nothing moves '
             'before it arrives. Empty: the robot_description parameter. Fixed at start.',
             check=valid_topic, read_only=True),
        Spec('base_link', 'base_link', "The arm chain's first link; twists and tip_pose are in "
             'its frame. Fixed at start.', check=non_empty, read_only=True),
        Spec('tip_link', 'tool0', "The arm chain's last link: the tool point the twist moves. "
             'Fixed at start.', check=non_empty, read_only=True),
    )


def valid_topic(value):
    """
    Check a topic name, allowing the empty string (off).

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
