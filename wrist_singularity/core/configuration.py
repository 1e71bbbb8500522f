"""
The wrist a node drives, built from its parameter values: its joint map and its geometry.

The nodes hold their parameters by name (``joint_names``, ``joint_offsets``,
``joint_directions``, ``wrist_axes``, ``tool_axis``); this module turns
those values into a :class:`~wrist_singularity.core.joint_map.JointMap` and a
:class:`~wrist_singularity.core.wrist.Wrist`, checked together, so every node
builds its wrist the same way and a library user can too.
Conventions as in ``docs/conventions.md``.
"""

import functools
from typing import Mapping, Optional, Sequence, Tuple

from wrist_singularity.core.arm import Arm, DescriptionError, parse_free_axes
from wrist_singularity.core.joint_map import joint_map_problem, JointMap
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.wrist import Wrist, wrist_problem

DEFAULT_OFFSETS = (0.0, 0.0, 0.0, 0.0)
DEFAULT_DIRECTIONS = (1, 1, 1, 1)
"""The joint map's defaults: the package's own convention."""


def joint_names_of(values: Mapping) -> Tuple[str, ...]:
    """
    Return the robot's wrist joint names: ``joint_names``, whose default follows ``wrist_axes``.

    Left at the package's four names, with three ``wrist_axes``, they are the first three.

    :param values: parameter values with ``joint_names`` and optionally ``wrist_axes``
    :returns: the names
    """
    names = tuple(values['joint_names'])
    if names == JOINT_NAMES and len(values.get('wrist_axes', 'zyxz')) == 3:
        return names[:3]
    return names


def output_joints_of(values: Mapping, joint_map: JointMap) -> Tuple[str, ...]:
    """
    Return the joints of the controller's output array: ``output_joints``, default ``joint_names``.

    :param values: parameter values with ``output_joints``
    :param joint_map: the robot's joint map
    :returns: the names, in the array's order
    """
    names = tuple(values['output_joints'])
    return joint_map.names if names == JOINT_NAMES else names


def joint_map_of(values: Mapping) -> Tuple[Optional[JointMap], Optional[str]]:
    """
    Return the robot's joint map from parameter values.

    Offsets and directions left at their 4-joint defaults fit 3 joint names too.

    :param values: parameter values with ``joint_names``, ``joint_offsets``, ``joint_directions``
        and optionally ``wrist_axes``
    :returns: ``(JointMap or None, reason or None)``
    """
    names = joint_names_of(values)
    offsets = tuple(float(x) for x in values['joint_offsets'])
    directions = tuple(int(x) for x in values['joint_directions'])
    if len(names) == 3 and offsets == DEFAULT_OFFSETS:
        offsets = offsets[:3]
    if len(names) == 3 and directions == DEFAULT_DIRECTIONS:
        directions = directions[:3]
    reason = joint_map_problem(names, offsets, directions)
    return (None, reason) if reason else (JointMap(names, offsets, directions), None)


def wrist_of(values: Mapping) -> Tuple[Optional[Wrist], Optional[str]]:
    """
    Return the wrist's geometry from parameter values.

    Four ``wrist_axes`` with three ``joint_names`` describe the 3-axis wrist
    of the first three.

    :param values: parameter values with ``wrist_axes``, ``joint_names`` and
        optionally ``tool_axis``
    :returns: ``(Wrist or None, reason or None)``
    """
    axes, names = values['wrist_axes'], joint_names_of(values)
    if len(names) == 4 and len(axes) == 3:
        return None, (f'joint_names names 4 joints and wrist_axes {axes!r} only 3: give the '
                      'redundant joint its axis, e.g. zyxz')
    reason = wrist_problem(axes, values.get('tool_axis', 'x'))
    if reason:
        return None, reason
    return Wrist(axes[:len(names)] if len(names) in (3, 4) else axes,
                 values.get('tool_axis', 'x')), None


def mapped_wrist(values: Mapping) -> Tuple[Optional[JointMap], Optional[Wrist], Optional[str]]:
    """
    Return the joint map and the wrist's geometry from parameter values, checked together.

    :param values: parameter values of the joint map and the wrist's geometry
    :returns: ``(JointMap or None, Wrist or None, reason or None)``
    """
    joint_map, reason = joint_map_of(values)
    if reason:
        return None, None, reason
    wrist, reason = wrist_of(values)
    return joint_map, wrist, reason


def arm_mode(values: Mapping) -> bool:
    """
    Say whether the parameters describe a whole arm: a robot description, or its topic.

    :param values: parameter values with ``robot_description`` and ``robot_description_topic``
    :returns: True for an arm, False for the wrist
    """
    return bool(values.get('robot_description') or values.get('robot_description_topic'))


@functools.lru_cache(maxsize=4)
def arm_of(description: str, base_link: str, tip_link: str,
           free_axes: Tuple[str, ...] = ()) -> Arm:
    """
    Return the arm of a description between two links, built once for the same arguments.

    Pinocchio is imported here, when an arm is asked for, never for the wrist.

    :param description: the URDF's XML
    :param base_link: the chain's first link
    :param tip_link: its last link
    :param free_axes: rotations of the tool left free (``rx``, ``ry``, ``rz``)
    :returns: an :class:`~wrist_singularity.core.arm.Arm`
    :raises DescriptionError: with the reason
    """
    return Arm(description, base_link, tip_link, free_axes)


def configured_arm(values: Mapping) -> Tuple[Optional[Arm], Optional[str]]:
    """
    Return the arm ``robot_description`` describes from ``base_link`` to ``tip_link``, or why not.

    :param values: parameter values with ``robot_description``, ``base_link``, ``tip_link``
    :returns: ``(arm, None)``; ``(None, reason)`` for a description refused; ``(None, None)``
        without one (it comes on its topic later)
    """
    if not values.get('robot_description'):
        return None, None
    try:
        return arm_of(values['robot_description'], values['base_link'], values['tip_link'],
                      parse_free_axes(values.get('free_axes', ''))), None
    except DescriptionError as error:
        return None, f'robot_description refused: {error}'


def robot_problem(values: Mapping) -> Optional[str]:
    """
    Return why the parameters describe no robot: an arm's description refused, or a wrist's.

    :param values: parameter values of an arm's description or a wrist's geometry and joints
    :returns: the reason, or None
    """
    if arm_mode(values):
        return configured_arm(values)[1]
    return mapped_wrist(values)[2]


def chain_map(arm: Arm) -> JointMap:
    """
    Return the joint map of an arm: its URDF names, in chain order, as they are.

    :param arm: an :class:`~wrist_singularity.core.arm.Arm`
    :returns: the map (no offsets, no sense turned)
    """
    count = len(arm.joint_names)
    return JointMap(tuple(arm.joint_names), (0.0,) * count, (1,) * count)


STOP_WITHIN = 1.0
"""An acceleration limit must stop every joint from its rate limit within this (s)."""


def arm_problem(values: Mapping, arm: Arm, default_rate_limits: Sequence[float] = ()
                ) -> Optional[str]:
    """
    Return why the controller's parameters do not fit an arm, or None.

    :param values: the controller's parameter values
    :param arm: the arm
    :param default_rate_limits: ``joint_rate_limits``' default: left so, the URDF's rule
    :returns: the reason, or None
    """
    count = len(arm.joint_names)
    limits = list(values.get('joint_rate_limits', ()))
    if limits != list(default_rate_limits) and len(limits) != count:
        return (f'joint_rate_limits has {len(limits)} values for the {count} joints of the '
                f"chain ({', '.join(arm.joint_names)})")
    accel = float(values.get('max_joint_accel', 0.0))
    if accel > 0.0:
        caps = arm.lowered_rate_limits(arm_rate_limits(values, default_rate_limits))
        fastest = max(range(count), key=caps.__getitem__)
        if accel < caps[fastest] / STOP_WITHIN:
            return (f'max_joint_accel {accel:g} rad/s^2 cannot stop '
                    f'{arm.joint_names[fastest]} from its rate limit {caps[fastest]:g} rad/s '
                    f'within {STOP_WITHIN:g} s: use 0 (none) or at least '
                    f'{caps[fastest] / STOP_WITHIN:.3g}')
    outputs = tuple(values.get('output_joints', ()))
    if values.get('output_topic') and outputs != JOINT_NAMES:
        missing = [name for name in arm.joint_names if name not in outputs]
        if missing:
            return f'output_joints lacks the chain joints {missing}: their rates would be lost'
    return None


def arm_rate_limits(values: Mapping, default_rate_limits: Sequence[float]) -> Tuple[float, ...]:
    """
    Return the per-joint rate limits a user gave for an arm, or none when left at the default.

    :param values: parameter values with ``joint_rate_limits``
    :param default_rate_limits: its default
    :returns: the limits (rad/s), which may only lower the URDF's
    """
    limits = tuple(float(limit) for limit in values.get('joint_rate_limits', ()))
    return () if list(limits) == list(default_rate_limits) else limits
