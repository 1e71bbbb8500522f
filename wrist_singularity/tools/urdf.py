r"""
Write the URDF of the wrist, for ``robot_state_publisher`` and RViz.

The chain follows :class:`~wrist_singularity.core.wrist.Wrist`: ``forearm``
(the frame {F} of ``tip_pose``), then one continuous joint per wrist joint
about its axis (``z``, ``y``, ``x`` and ``z`` on the paper's wrist), ending
in the ``hand`` link {H}; a fixed joint puts ``probe_tip`` on the hand's
tool axis at the probe length.  The joints carry the robot's names, and each
joint's offset and direction (:mod:`~wrist_singularity.core.joint_map`) go
into its origin and axis, so ``robot_state_publisher`` fed the robot's own
``joint_states`` draws the same wrist the controller computes with::

    robot_angle = direction * package_angle + offset
    Rot(u, package_angle) = Rot(u, -direction * offset) Rot(direction * u, robot_angle)

Usage::

    python -m wrist_singularity.tools.urdf --output urdf/wrist_singularity.urdf
    python -m wrist_singularity.tools.urdf --joint-names wrist_1_joint wrist_2_joint \
        wrist_3_joint --joint-offsets 0.3 -1.5708 0 --joint-directions 1 -1 1 \
        --wrist-axes yzy --tool-axis z --probe-length 0.2
"""

import argparse
import math
import sys
from xml.sax.saxutils import quoteattr

from wrist_singularity.core import paper
from wrist_singularity.core.joint_map import joint_map_problem, JointMap
from wrist_singularity.core.kinematics import JOINT_NAMES
from wrist_singularity.core.wrist import AXIS_INDEX, PAPER_WRIST, Wrist, wrist_problem

PROBE_TURN = {'x': (0.0, math.pi / 2, 0.0), 'y': (-math.pi / 2, 0.0, 0.0), 'z': (0.0, 0.0, 0.0)}
"""rpy that lays a URDF cylinder (along its z) along each hand axis."""

BASE_LINK, HAND_LINK, TIP_LINK = 'forearm', 'hand', 'probe_tip'
"""Names of the fixed frame {F}, the hand frame {H} and the probe tip's frame."""

WRIST_RADIUS = 0.05
"""Radius of the wrist's drawn sphere and the probe's width, as a share of the probe length."""


def _numbers(values):
    return ' '.join(f'{float(value):.12g}' for value in values)


def _joint(name, parent, child, axis, direction, offset):
    angle = -direction * offset
    rpy = [angle * component + 0.0 for component in axis]  # + 0.0: no '-0' in the text
    return (f'  <joint name={quoteattr(name)} type="continuous">\n'
            f'    <parent link={quoteattr(parent)}/>\n'
            f'    <child link={quoteattr(child)}/>\n'
            f'    <origin xyz="0 0 0" rpy="{_numbers(rpy)}"/>\n'
            f'    <axis xyz="{_numbers(direction * c for c in axis)}"/>\n'
            '  </joint>\n')


def _unit(letter):
    return tuple(1 if i == AXIS_INDEX[letter] else 0 for i in range(3))


def wrist_urdf(joint_map: JointMap = JointMap(), probe_length: float = paper.PROBE_LENGTH,
               name: str = 'wrist_singularity', wrist: Wrist = PAPER_WRIST) -> str:
    """
    Return the URDF text of a wrist.

    :param joint_map: the robot's joint names, offsets and directions;
        three names for a 3-axis wrist, four with the redundant joint
    :param probe_length: distance of the tip from the wrist centre, in the
        unit of ``tip_pose`` (metres for RViz)
    :param name: the robot's name
    :param wrist: the wrist's axes and tool axis
    :returns: the URDF, as text
    """
    radius = WRIST_RADIUS * probe_length
    links = [BASE_LINK] + [f'{joint}_link' for joint in joint_map.names[:-1]] + [HAND_LINK]
    text = [f'<?xml version="1.0"?>\n<robot name={quoteattr(name)}>\n',
            '  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>\n']
    for link in links:
        visual = ''
        if link == HAND_LINK:
            tool = _unit(wrist.tool_axis)
            visual = (f'    <visual><origin xyz="{_numbers(probe_length / 2 * c for c in tool)}" '
                      f'rpy="{_numbers(PROBE_TURN[wrist.tool_axis])}"/>'
                      f'<geometry><cylinder radius="{radius / 2:.12g}" '
                      f'length="{probe_length:.12g}"/></geometry>'
                      '<material name="grey"/></visual>\n')
        elif link == BASE_LINK:
            visual = (f'    <visual><geometry><sphere radius="{radius:.12g}"/></geometry>'
                      '<material name="grey"/></visual>\n')
        text.append(f'  <link name={quoteattr(link)}>\n{visual}  </link>\n')
    text.append(f'  <link name={quoteattr(TIP_LINK)}/>\n')
    for index, joint in enumerate(joint_map.names):
        text.append(_joint(joint, links[index], links[index + 1], _unit(wrist.axes[index]),
                           joint_map.directions[index], joint_map.offsets[index]))
    text.append(f'  <joint name={quoteattr(TIP_LINK + "_joint")} type="fixed">\n'
                f'    <parent link={quoteattr(HAND_LINK)}/>\n'
                f'    <child link={quoteattr(TIP_LINK)}/>\n'
                f'    <origin xyz="{_numbers(probe_length * c for c in _unit(wrist.tool_axis))}" '
                'rpy="0 0 0"/>\n'
                '  </joint>\n</robot>\n')
    return ''.join(text)


def main(args=None):
    """
    Write the URDF.

    :param args: command-line arguments, or None for ``sys.argv``
    :returns: exit status: 0, or 2 for arguments that describe no wrist
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--joint-names', nargs='+', default=list(JOINT_NAMES))
    parser.add_argument('--joint-offsets', nargs='+', type=float, default=None,
                        help='rad, one per name (default 0)')
    parser.add_argument('--joint-directions', nargs='+', type=int, default=None,
                        help='+1 or -1, one per name (default +1)')
    parser.add_argument('--wrist-axes', default=PAPER_WRIST.axes,
                        help='joint axes, first to last (default zyxz; zyz, yzy, ...)')
    parser.add_argument('--tool-axis', default='x', help='the hand axis of the tool')
    parser.add_argument('--probe-length', type=float, default=paper.PROBE_LENGTH)
    parser.add_argument('--output', default='-', help='file to write, - for standard output')
    options = parser.parse_args(args)
    names = tuple(options.joint_names)
    offsets = tuple(options.joint_offsets or (0.0,) * len(names))
    directions = tuple(options.joint_directions or (1,) * len(names))
    problem = joint_map_problem(names, offsets, directions)
    if problem is None:
        problem = wrist_problem(options.wrist_axes, options.tool_axis)
    if problem is None and len(names) > len(options.wrist_axes):
        problem = f'{len(names)} joint names but wrist axes {options.wrist_axes!r}'
    if problem is None and not 0.0 < options.probe_length < math.inf:
        problem = 'the probe length must be positive and finite'
    if problem:
        parser.error(problem)
    wrist = Wrist(options.wrist_axes[:len(names)], options.tool_axis)
    text = wrist_urdf(JointMap(names, offsets, directions), options.probe_length, wrist=wrist)
    if options.output == '-':
        sys.stdout.write(text)
    else:
        try:
            with open(options.output, 'w') as output:
                output.write(text)
        except OSError as error:
            parser.error(f'--output {options.output}: cannot be written '
                         f'({error.strerror or error})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
