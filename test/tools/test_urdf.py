"""
The URDF draws the wrist the core computes: its forward kinematics checked against the core's.

The URDF is evaluated here independently, from its XML: each joint is
``Trans(xyz) Rot(rpy) Rot(axis, q)``, as ``robot_state_publisher`` composes it.
"""

import math
from pathlib import Path
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

from wrist_singularity.core.joint_map import JointMap
from wrist_singularity.core.kinematics import hand_rotation, tip_position
from wrist_singularity.core.wrist import Wrist
from wrist_singularity.tools.urdf import main, wrist_urdf

SHIPPED = Path(__file__).resolve().parents[2] / 'urdf' / 'wrist_singularity.urdf'


def axis_rotation(axis, angle):
    """Return the rotation about a unit axis (Rodrigues)."""
    x, y, z = axis / np.linalg.norm(axis)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def rpy_rotation(roll, pitch, yaw):
    """Return URDF's fixed-axis roll-pitch-yaw rotation, ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    return (axis_rotation((0, 0, 1), yaw) @ axis_rotation((0, 1, 0), pitch)
            @ axis_rotation((1, 0, 0), roll))


def link_poses(urdf, angles):
    """
    Return every link's rotation and origin in the root link, for joint angles by name.

    :param urdf: URDF text
    :param angles: dict of joint name to angle (rad)
    :returns: dict of link name to ``(R, p)``
    """
    root = ElementTree.fromstring(urdf)
    joints = {joint.find('child').get('link'): joint for joint in root.iter('joint')}
    children = set(joints)
    [base] = [link.get('name') for link in root.iter('link') if link.get('name') not in children]
    poses = {base: (np.eye(3), np.zeros(3))}

    def pose(link):
        if link not in poses:
            joint = joints[link]
            parent_r, parent_p = pose(joint.find('parent').get('link'))
            origin = joint.find('origin')
            xyz = np.array([float(v) for v in origin.get('xyz').split()])
            r = parent_r @ rpy_rotation(*(float(v) for v in origin.get('rpy').split()))
            if joint.get('type') != 'fixed':
                axis = np.array([float(v) for v in joint.find('axis').get('xyz').split()])
                r = r @ axis_rotation(axis, angles[joint.get('name')])
            poses[link] = (r, parent_p + parent_r @ xyz)
        return poses[link]

    for link in children:
        pose(link)
    return poses


WRISTS = [
    JointMap(),
    JointMap(('wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint'), (0.3, -math.pi / 2, 0.0),
             (1, -1, 1)),
    JointMap(('a', 'b', 'c', 'd'), (0.5, 1.0, -2.0, 0.25), (-1, 1, -1, -1)),
]


@pytest.mark.parametrize('joint_map', WRISTS, ids=['package', 'arm 3-axis', 'reversed 4-axis'])
def test_the_urdf_hand_and_tip_agree_with_the_core(joint_map):
    urdf = wrist_urdf(joint_map, probe_length=0.2)
    rng = np.random.default_rng(7)
    for _ in range(50):
        package = rng.uniform(-math.pi, math.pi, 4)
        if len(joint_map.names) == 3:
            package[3] = 0.0
        robot = dict(zip(joint_map.names, joint_map.robot_angles(package)))
        poses = link_poses(urdf, robot)
        np.testing.assert_allclose(poses['hand'][0], hand_rotation(package), atol=1e-9)
        np.testing.assert_allclose(poses['probe_tip'][1], tip_position(package, 0.2), atol=1e-9)


def test_a_wrong_offset_would_be_caught():
    urdf = wrist_urdf(WRISTS[1], probe_length=0.2)
    package = np.array([0.2, 0.4, 0.6, 0.0])
    robot = dict(zip(WRISTS[1].names, JointMap(WRISTS[1].names).robot_angles(package)))
    assert not np.allclose(link_poses(urdf, robot)['hand'][0], hand_rotation(package))


def test_the_shipped_urdf_is_the_generated_one_for_the_package_wrist():
    assert SHIPPED.read_text() == wrist_urdf()


def test_the_tool_refuses_a_joint_map_that_describes_no_wrist(capsys):
    with pytest.raises(SystemExit) as stop:
        main(['--joint-names', 'a', 'b'])
    assert stop.value.code == 2
    assert 'joint_names needs 3 names' in capsys.readouterr().err


@pytest.mark.parametrize('axes, tool', [('zyz', 'z'), ('yzyx', 'z'), ('xyz', 'y')])
def test_the_urdf_follows_any_wrist_and_tool_axis(axes, tool):
    names = tuple('abcd'[:len(axes)])
    joint_map = JointMap(names, (0.2,) * len(names), (1, -1, 1, -1)[:len(names)])
    wrist = Wrist(axes, tool)
    urdf = wrist_urdf(joint_map, probe_length=0.3, wrist=wrist)
    for package in np.random.default_rng(3).uniform(-math.pi, math.pi, (20, 4)):
        if len(axes) == 3:
            package[3] = 0.0
        poses = link_poses(urdf, dict(zip(names, joint_map.robot_angles(package))))
        np.testing.assert_allclose(poses['hand'][0], wrist.rotation(package), atol=1e-9)
        np.testing.assert_allclose(poses['probe_tip'][1], wrist.tip(package, 0.3), atol=1e-9)
