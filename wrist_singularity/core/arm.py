"""
A serial arm from its URDF: the chain between two links, its limits and its kinematics.

Conventions (``docs/conventions.md``, "The arm"):

* The chain is every movable joint from ``base_link`` down to ``tip_link``,
  base first: revolute, continuous and prismatic joints; fixed joints are
  folded into the links; a joint with ``<mimic>`` follows its master
  (``q = multiplier * q_master + offset``) and is not a coordinate of its own.
* Joints in rad (prismatic: m), rates in rad/s (m/s), in chain order, under
  the URDF's names.
* The task is the twist of the tip link's origin, ``(vx, vy, vz, wx, wy,
  wz)``: linear m/s, then angular rad/s, both in the base link's frame
  (REP 103).  :meth:`Arm.jacobian` is its 6 x n Jacobian.
* The tip pose is the tip link's origin and rotation in the base link's frame.
* Singular where the Jacobian loses rank; :meth:`Arm.margin` is its smallest
  singular value (m/s or rad/s per joint unit, the units mixed as the twist's).
* Free axes (``free_axes``, any of ``rx``, ``ry``, ``rz``): rotations of the
  tool about those axes of the tip link's frame are left free.  The task is
  then the linear twist in the base frame and the angular components about
  the tip link's other axes: :meth:`Arm.task_rates` maps a twist to it,
  :meth:`Arm.task_jacobian` is its Jacobian, :meth:`Arm.jacobian` the full
  6 x n one.

The URDF is read twice: with the standard library, for the chain's structure
and every reason to refuse it, in words a user can act on; then by pinocchio
(PyPI ``pin``, rosdep ``pinocchio``) for the kinematics.  Pinocchio is
imported here only, when an arm is built: the wrist never needs it.  The task
Jacobian's singular values and vectors come from Eigen's Jacobi SVD through
eigenpy, pinocchio's own Eigen bindings (:class:`Decomposer`).
"""

from dataclasses import dataclass
import math
from typing import Dict, List, Optional, Sequence, Tuple
import xml.etree.ElementTree as ElementTree

import numpy as np

from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.position_limits import FULL_TURN

MOVABLE = ('revolute', 'continuous', 'prismatic')
REFUSED = ('floating', 'planar')
"""Joint types a chain may not hold: six or three degrees of freedom no motor drives."""

DEFAULT_BASE_LINK = 'base_link'
DEFAULT_TIP_LINK = 'tool0'
"""The links a chain runs between by default, as ROS-Industrial names them."""


FREE_AXES = ('rx', 'ry', 'rz')
"""The rotations of the tool a task may leave free: about the tip link's x, y, z axes."""

RECENT_POSES = 4
"""Poses whose Jacobian and singular values are kept: a step's own, and the neighbours its
probes ask for, so that the step's pose is not computed again after them."""

LAST_AXIS_ALIGNED = math.cos(math.radians(1.0))
"""A freed axis within 1 deg of the last joint's axis gains no freedom: the last joint alone
turns the tool about it."""

WRIST_SHARE = 0.9
"""Share, by length, of a singularity's lost joint motion or of its smallest singular value's
slope that lies in the last three joints, at and above which the singularity is the wrist's."""


class DescriptionError(ValueError):
    """A robot description the package refuses, with the reason."""


def parse_free_axes(text: str) -> Tuple[str, ...]:
    """
    Return the free axes a parameter names: ``'rz'``, ``'rx rz'``, ``'rx, rz'`` or ``''``.

    :param text: names separated by spaces or commas
    :returns: the names, as given
    """
    return tuple(text.replace(',', ' ').split())


def free_axes_problem(free_axes: Sequence[str]) -> Optional[str]:
    """
    Return why a list of free axes is refused, or None.

    :param free_axes: names among :data:`FREE_AXES`
    :returns: the reason, after the words "free_axes", or None
    """
    unknown = [axis for axis in free_axes if axis not in FREE_AXES]
    if unknown:
        return f'names {unknown}: each must be one of {", ".join(FREE_AXES)}'
    if len(set(free_axes)) != len(free_axes):
        return f'names an axis twice: {list(free_axes)}'
    if len(free_axes) == len(FREE_AXES):
        return 'frees all three rotations: keep at least one, or the tool is a point'
    return None


@dataclass(frozen=True)
class ChainJoint:
    """
    One movable joint of the chain, as the URDF gives it.

    :param name: the joint's name
    :param kind: ``revolute``, ``continuous`` or ``prismatic``
    :param lower: lower position limit (rad or m); -inf for a continuous joint
    :param upper: upper position limit; +inf for a continuous joint
    :param velocity: velocity limit (rad/s or m/s), above 0
    :param mimic: the master joint's name for a mimic joint, else ''
    :param multiplier: the mimic's factor
    :param offset: the mimic's offset
    """

    name: str
    kind: str
    lower: float
    upper: float
    velocity: float
    mimic: str = ''
    multiplier: float = 1.0
    offset: float = 0.0


def _number(element, attribute, default=None):
    text = None if element is None else element.get(attribute)
    if text is None:
        return default
    try:
        return float(text)
    except ValueError:
        raise DescriptionError(f"'{text}' is not a number ({element.tag} {attribute})") from None


def _parse(description: str):
    if not isinstance(description, str) or not description.strip():
        raise DescriptionError('the robot description is empty')
    try:
        root = ElementTree.fromstring(description)
    except ElementTree.ParseError as error:
        raise DescriptionError(f'the robot description is not XML: {error}') from None
    if root.tag != 'robot':
        raise DescriptionError(f"the robot description's root is <{root.tag}>, not <robot>")
    return root


def _joint_of(element) -> Tuple[str, str, str, str]:
    name = element.get('name', '')
    parent, child = element.find('parent'), element.find('child')
    if not name or parent is None or child is None:
        raise DescriptionError(f"joint '{name}' lacks a name, a parent or a child")
    return name, element.get('type', ''), parent.get('link', ''), child.get('link', '')


def chain_joints(description: str, base_link: str = DEFAULT_BASE_LINK,
                 tip_link: str = DEFAULT_TIP_LINK) -> Tuple[ChainJoint, ...]:
    """
    Return the movable joints from the base link down to the tip link, base first.

    :param description: the URDF's XML
    :param base_link: the link the chain starts from
    :param tip_link: the link it ends at
    :returns: the joints, mimic joints included
    :raises DescriptionError: with the reason: not XML, an unknown link, a tip not
        below the base, a floating or planar joint, no movable joint, a missing or
        non-positive velocity limit, a revolute or prismatic joint without position
        limits, a mimic joint whose master is off the chain
    """
    root = _parse(description)
    links = {element.get('name') for element in root.findall('link')}
    for role, link in (('base', base_link), ('tip', tip_link)):
        if link not in links:
            known = ', '.join(sorted(name for name in links if name)) or 'none'
            raise DescriptionError(f"{role} link '{link}' is not in the robot description "
                                   f'(its links: {known})')
    by_child = {}
    for element in root.findall('joint'):
        by_child[_joint_of(element)[3]] = element
    path = []
    link = tip_link
    while link != base_link:
        element = by_child.get(link)
        if element is None or len(path) > len(by_child):
            raise DescriptionError(f"tip link '{tip_link}' is not below base link "
                                   f"'{base_link}'")
        path.append(element)
        link = _joint_of(element)[2]
    path.reverse()
    joints = []
    for element in path:
        name, kind, _, _ = _joint_of(element)
        if kind in REFUSED:
            raise DescriptionError(f"joint '{name}' is {kind}: a chain holds only revolute, "
                                   'continuous, prismatic and fixed joints')
        if kind == 'fixed':
            continue
        if kind not in MOVABLE:
            raise DescriptionError(f"joint '{name}' has the unknown type '{kind}'")
        joints.append(_movable(element, name, kind))
    if not joints:
        raise DescriptionError(f"no movable joint between '{base_link}' and '{tip_link}'")
    names = [joint.name for joint in joints if not joint.mimic]
    for joint in joints:
        if joint.mimic and joint.mimic not in names:
            raise DescriptionError(f"joint '{joint.name}' mimics '{joint.mimic}', which is "
                                   'not a joint of the chain')
    return tuple(joints)


def chain_links(description: str, base_link: str, tip_link: str) -> Tuple[str, ...]:
    """
    Return the links from the base link down to the tip link, both included.

    :param description: a URDF :func:`chain_joints` accepts
    :param base_link: the first link
    :param tip_link: the last
    :returns: link names, base first
    """
    by_child = {}
    for element in _parse(description).findall('joint'):
        _, _, parent, child = _joint_of(element)
        by_child[child] = parent
    links = [tip_link]
    while links[-1] != base_link:
        links.append(by_child[links[-1]])
    return tuple(reversed(links))


def _movable(element, name, kind) -> ChainJoint:
    limit = element.find('limit')
    velocity = _number(limit, 'velocity')
    mimic = element.find('mimic')
    if mimic is not None:
        return ChainJoint(name, kind, -math.inf, math.inf, math.inf, mimic.get('joint', ''),
                          _number(mimic, 'multiplier', 1.0), _number(mimic, 'offset', 0.0))
    if velocity is None or not velocity > 0.0 or not math.isfinite(velocity):
        given = 'none' if velocity is None else f'{velocity:g}'
        raise DescriptionError(f"joint '{name}' needs a velocity limit above 0 in its <limit> "
                               f'(it has {given}): the rate limit comes from it')
    if kind == 'continuous':
        return ChainJoint(name, kind, -math.inf, math.inf, velocity)
    lower, upper = _number(limit, 'lower', 0.0), _number(limit, 'upper', 0.0)
    if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
        raise DescriptionError(f"joint '{name}' needs a lower position limit below its upper "
                               f'one (it has {lower:g} and {upper:g})')
    return ChainJoint(name, kind, lower, upper, velocity)


class Arm:
    """
    The chain of a URDF between two links, with its Jacobian and its tip pose.

    Implements the solver's chain
    (:class:`~wrist_singularity.core.singular.Chain`): the policies run on it as
    on a wrist, the task being the tip's 6-D twist.

    :param description: the URDF's XML
    :param base_link: the link the chain starts from
    :param tip_link: the link it ends at
    :param free_axes: rotations of the tool left free, among :data:`FREE_AXES`
    :raises DescriptionError: for a description :func:`chain_joints` refuses or
        pinocchio cannot build, or free axes :func:`free_axes_problem` refuses
    """

    kind = 'arm'

    margin_name = 'smallest singular value'

    status_thresholds = {'approaching': (0.05, 0.06), 'at singularity': (0.01, 0.015)}
    """The controller's singularity levels on an arm: entered below, left above the smallest
    singular value (the filtering band, 0.01, is where the policies start to act)."""

    relative_steering = True
    """The null-space policies climb their measure's relative slope: an arm's ``det(J J^T)`` is
    the product of its singular values squared, about 1e-3 on a 7-joint arm, and its slope
    alone moved the joints by a few thousandths of a rad/s."""

    bounded_task = True
    """The tip's position has a reach: a command beyond it, as from a straight elbow outward,
    is refused rather than escaped for (:func:`~wrist_singularity.core.singular.beyond_reach`)."""

    def __init__(self, description: str, base_link: str = DEFAULT_BASE_LINK,
                 tip_link: str = DEFAULT_TIP_LINK, free_axes: Sequence[str] = ()):
        reason = free_axes_problem(free_axes)
        if reason:
            raise DescriptionError(f'free_axes {reason}')
        joints = chain_joints(description, base_link, tip_link)
        import pinocchio
        self._pin = pinocchio
        try:
            self.model = pinocchio.buildModelFromXML(description)
        except (RuntimeError, ValueError) as error:
            first = str(error).strip().splitlines()[0] if str(error).strip() else 'no reason'
            raise DescriptionError(f'pinocchio cannot build the robot: {first}') from None
        self.data = self.model.createData()
        self.base_link, self.tip_link = base_link, tip_link
        self.description = description
        self.chain = joints
        self._links = chain_links(description, base_link, tip_link)
        self.actuated = tuple(joint for joint in joints if not joint.mimic)
        self.joint_names = tuple(joint.name for joint in self.actuated)
        self.primary_joints = tuple(range(len(self.joint_names)))
        self.free_axes = tuple(axis for axis in FREE_AXES if axis in free_axes)
        self.free_axis = FREE_AXES.index(self.free_axes[0]) if len(self.free_axes) == 1 else None
        """The one free axis's index (0, 1, 2 for x, y, z), or None for none or two."""
        self._kept_axes = [index for index, axis in enumerate(FREE_AXES)
                           if axis not in self.free_axes]
        self.task_size = 6 - len(self.free_axes)
        """Components of the task: 6, less one per free axis."""
        self.task_words = (f"the twist less its free axes {', '.join(self.free_axes)} "
                           '(Arm.task_rates turns a twist into them)' if self.free_axes
                           else 'the twist (vx, vy, vz, wx, wy, wz)')
        """What the task's components are, for a refusal of the wrong number of them."""
        self.redundant = len(self.joint_names) == self.task_size + 1
        """One joint more than the task needs (a 7-joint arm, or 6 joints and a free axis): the
        null-space policies (pinv, nullspace) run, on a one-dimensional null space."""
        self.velocity_limits = tuple(joint.velocity for joint in self.actuated)
        self._fastest = max(self.velocity_limits, default=0.0)
        self.continuous = tuple(joint.kind == 'continuous' for joint in self.actuated)
        self._base = self.model.getFrameId(base_link, pinocchio.BODY)
        self._tip = self.model.getFrameId(tip_link, pinocchio.BODY)
        index = {name: i for i, name in enumerate(self.joint_names)}
        self._coordinates = []
        for joint in joints:
            pin_joint = self.model.joints[self.model.getJointId(joint.name)]
            master = index[joint.mimic or joint.name]
            factor, offset = ((joint.multiplier, joint.offset) if joint.mimic else (1.0, 0.0))
            self._coordinates.append((pin_joint.idx_q, pin_joint.nq, pin_joint.idx_v, master,
                                      factor, offset))
        self._neutral = pinocchio.neutral(self.model)
        # the chain's joints all lie below the base: its placement is that of the neutral pose
        self._placements(self._neutral_joints())
        self._base_placement = self.data.oMf[self._base].copy()
        rotation = np.array(self.data.oMf[self._base].rotation).T
        self._to_base = (None if np.array_equal(rotation, np.eye(3))
                         else np.kron(np.eye(2), rotation))
        plain = len(self._coordinates) == len(self.joint_names) and all(
            nq == 1 for _, nq, _, _, _, _ in self._coordinates)
        # without mimic or continuous joints, the Jacobian's columns are pinocchio's, picked
        self._columns = (np.array([idx_v for _, _, idx_v, _, _, _ in self._coordinates])
                         if plain else None)
        self._direct = (np.array([idx_q for idx_q, _, _, _, _, _ in self._coordinates])
                        if plain else None)
        count = len(self.joint_names)
        self._whole_model = (plain and self.model.nq == self.model.nv == count and
                             list(self._direct) == list(range(count)) and
                             list(self._columns) == list(range(count)))
        """The model holds the chain's joints alone, in its order: no coordinate to pick."""
        self._last_key, self._last_jacobian, self._task = None, None, None
        self._keeps_placement = False
        self._recent: Dict[bytes, list] = {}
        """Per pose: its Jacobian, its task Jacobian, (once asked for) its singular values
        and decomposition, and the tip's placement."""
        self._decomposer = Decomposer()

    def _neutral_joints(self):
        return [0.0] * len(self.joint_names)

    @property
    def links(self) -> Tuple[str, ...]:
        """Return the links from the base to the tip: the frames a command may name."""
        return self._links

    def report_values(self) -> dict:
        """Return what the controller's diagnostics say of the robot."""
        return {'base_link': self.base_link, 'tip_link': self.tip_link,
                'chain_joints': len(self.joint_names)}

    def link_rotation(self, joints: Vector, link: str) -> np.ndarray:
        """
        Return a chain link's rotation in the base link's frame.

        :param joints: chain joints
        :param link: one of :attr:`links`
        :returns: 3 x 3 rotation matrix
        """
        _, base, _ = self._placements(joints)
        frame = self.model.getFrameId(link, self._pin.BODY)
        return np.array(base.rotation.T @ self.data.oMf[frame].rotation)

    def __repr__(self):
        free = f', free {list(self.free_axes)}' if self.free_axes else ''
        return (f'Arm({len(self.joint_names)} joints, {self.base_link!r} to '
                f'{self.tip_link!r}{free})')

    @property
    def position_limits(self) -> Tuple[float, ...]:
        """
        Return the flat ``lower_0, upper_0, ...`` limits; a continuous joint has ``-pi, pi``.

        :returns: two numbers per chain joint (rad or m)
        """
        flat: List[float] = []
        for joint in self.actuated:
            if joint.kind == 'continuous':
                flat += [-math.pi, math.pi]
            elif math.isclose(joint.upper - joint.lower, FULL_TURN, rel_tol=0.0, abs_tol=1e-9):
                # a revolute joint exactly a turn between stops (a UR's elbow, +-pi) keeps them:
                # taken a nanoradian inside, it is not read as continuous
                flat += [joint.lower, joint.upper - 2e-9]
            else:
                flat += [joint.lower, joint.upper]
        return tuple(flat)

    def configuration(self, joints: Vector) -> np.ndarray:
        """
        Return pinocchio's configuration vector for the chain's joints.

        :param joints: one value per chain joint (rad or m), chain order
        :returns: numpy array of ``model.nq``; joints off the chain at their neutral value
        """
        q = self._neutral.copy()
        for idx_q, nq, _, master, factor, offset in self._coordinates:
            value = factor * float(joints[master]) + offset
            if nq == 2:
                q[idx_q], q[idx_q + 1] = math.cos(value), math.sin(value)
            else:
                q[idx_q] = value
        return q

    def _placements(self, joints):
        q = self.configuration(joints)
        self._pin.framesForwardKinematics(self.model, self.data, q)
        return q, self.data.oMf[self._base], self.data.oMf[self._tip]

    def pose(self, joints: Vector) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the tip link's position (m) and rotation matrix in the base link's frame.

        :param joints: chain joints
        :returns: ``(position (3,), rotation (3, 3))``
        """
        recent = self._recent.get(np.asarray(joints, dtype=float).tobytes())
        if recent is not None and recent[4] is not None:
            # the tip's placement that the pose's Jacobian computed on its way
            relative = self._base_placement.actInv(recent[4])
        else:
            _, base, tip = self._placements(joints)
            relative = base.actInv(tip)
            # a user of both (the tolerance): the Jacobians from now on keep their placements
            self._keeps_placement = True
        return np.array(relative.translation), np.array(relative.rotation)

    def pose_of_joint(self, joints: Vector, index: int) -> np.ndarray:
        """
        Return the origin of one chain joint in the base link's frame (m).

        :param joints: chain joints
        :param index: the joint, by chain index (mimic joints not counted)
        :returns: position (3,)
        """
        _, base, _ = self._placements(joints)
        placement = self.data.oMi[self.model.getJointId(self.joint_names[index])]
        return np.array(base.actInv(placement).translation)

    def jacobian(self, joints: Vector) -> np.ndarray:
        """
        Return the 6 x n Jacobian of the tip's twist in the base frame over the chain's joints.

        :param joints: chain joints
        :returns: numpy array, rows ``(vx, vy, vz, wx, wy, wz)``, one column per joint
        """
        values = np.asarray(joints, dtype=float)
        key = values.tobytes()
        if key == self._last_key:
            # a control step asks for it several times (solve, stops, margin): one computation
            return self._last_jacobian
        recent = self._recent.get(key)
        if recent is not None:
            # a pose of this step again after a probe of a neighbour (the null-space slope)
            self._last_key, self._last_jacobian, self._task = key, recent[0], recent[1]
            return self._last_jacobian
        full = self._pin.computeFrameJacobian(self.model, self.data, self._model_joints(values),
                                              self._tip, self._pin.LOCAL_WORLD_ALIGNED)
        # computeFrameJacobian placed the tip on its way: the pose's, kept with it where the
        # pose is asked for too (a copy costs about 1 us, a pose 7 us), and where the free axes'
        # rows are turned into the tip's frame
        placement = (self.data.oMf[self._tip].copy() if self._keeps_placement or self.free_axes
                     else None)
        jacobian = self._chain_columns(full)
        jacobian.flags.writeable = False
        self._last_key, self._last_jacobian = key, jacobian
        self._task = self._kept_rows(placement, jacobian) if self.free_axes else jacobian
        if len(self._recent) >= RECENT_POSES:
            self._recent.pop(next(iter(self._recent)))
        self._recent[key] = [jacobian, self._task, None, None, placement]
        return jacobian

    def _model_joints(self, values):
        """Return pinocchio's configuration vector for chain joints (a numpy array)."""
        if self._whole_model:
            return values.copy()  # the model is the chain: pinocchio's q is the joints themselves
        if self._direct is not None:
            # one revolute or prismatic coordinate per joint: pinocchio's q is the joints
            q = self._neutral.copy()
            q[self._direct] = values
            return q
        return self.configuration(values)

    def _chain_columns(self, full):
        """
        Return pinocchio's 6 x nv matrix in the world's axes as the chain's 6 x n in the base's.

        The chain's columns, a mimic joint's added to its master's.
        """
        if self._to_base is not None:
            full = self._to_base @ full
        if self._whole_model:
            # column-major, as picking the columns gives it: the decompositions then see the
            # same memory layout, and give the same values to the last bit
            return np.asfortranarray(full)
        if self._columns is not None:
            return full[:, self._columns]
        chain = np.zeros((6, len(self.joint_names)))
        for _, _, idx_v, master, factor, _ in self._coordinates:
            chain[:, master] += factor * full[:, idx_v]
        return chain

    def task_jacobian_derivative(self, joints: Vector, direction: Vector) -> np.ndarray:
        """
        Return how the task Jacobian changes as the joints move along a direction.

        ``d task_jacobian(joints + c * direction) / dc`` at ``c = 0``: pinocchio's
        Jacobian time variation with ``direction`` as the joint rates, exact where
        a difference of two Jacobians is not (1e-3 rad from an iiwa's straight
        elbow, the null-space slope from probes 1e-4 rad apart read 3.2 times it).

        :param joints: chain joints
        :param direction: one value per chain joint
        :returns: numpy array shaped as :meth:`task_jacobian`'s
        """
        values = np.asarray(joints, dtype=float)
        along = np.asarray(direction, dtype=float)
        if self._whole_model:
            rates = along
        else:
            rates = np.zeros(self.model.nv)
            for _, _, idx_v, master, factor, _ in self._coordinates:
                rates[idx_v] += factor * along[master]
        self._pin.computeJointJacobiansTimeVariation(self.model, self.data,
                                                     self._model_joints(values), rates)
        change = self._chain_columns(self._pin.getFrameJacobianTimeVariation(
            self.model, self.data, self._tip, self._pin.LOCAL_WORLD_ALIGNED))
        if not self.free_axes:
            return change
        # the kept rows are R^T J_w, and R turns at w = J_w direction:
        # d(R^T J_w) = R^T (dJ_w - w x J_w)
        jacobian = self.jacobian(values)
        turn = jacobian[3:] @ along
        angular = self.pose(values)[1].T @ (change[3:] - np.cross(turn, jacobian[3:], axis=0))
        return np.vstack((change[:3], angular[self._kept_axes]))

    def singular_value_slope(self, joints: Vector, left: Vector, right: Vector) -> np.ndarray:
        """
        Return how a singular value of the task Jacobian changes with each joint.

        A singular value ``s`` with singular vectors ``u``, ``v`` moves at
        ``u^T (dJ/dq_k) v`` per unit of joint ``k``'s motion
        (:meth:`task_jacobian_derivative` along that joint).

        :param joints: chain joints
        :param left: its left singular vector ``u`` (task rows)
        :param right: its right singular vector ``v`` (one value per joint)
        :returns: one value per chain joint
        """
        values = np.asarray(joints, dtype=float)
        return np.array([left @ self.task_jacobian_derivative(values, unit) @ right
                         for unit in np.eye(len(values))])

    def singularity_in_wrist(self, joints: Vector) -> bool:
        """
        Say whether the singularity at or near ``joints`` is the wrist's.

        The wrist's is one the wrist alone turns the arm off: where :data:`WRIST_SHARE` of
        the joint motion the arm loses (the right singular vector ``v`` of the smallest
        singular value) lies in the last three joints, or where that much of the value's slope
        over the joints (:meth:`singular_value_slope`) does.
        The first alone misjudges a UR-class arm, whose wrist axes lie parallel to its
        shoulder's and elbow's at the singularity: at 28 of 99 random wrist-singular poses of
        the UR5e-class arm less than 0.9 of the lost motion was the wrist's (0.31 at the
        least), while the slope's share is 1.00 at every one and 0.00 at a straight elbow.
        The slope, a Jacobian derivative per joint, is taken only where the first says no.

        :param joints: chain joints, at or near a singular configuration
        :returns: True where the singularity is the wrist's
        """
        u, values, vt = self.decomposition(joints)
        last = len(values) - 1
        lost = vt[last]
        if float(np.linalg.norm(lost[-3:])) >= WRIST_SHARE:
            return True
        slope = self.singular_value_slope(joints, u[:, last], lost)
        size = float(np.linalg.norm(slope))
        return size > 0.0 and float(np.linalg.norm(slope[-3:])) >= WRIST_SHARE * size

    def _kept_rows(self, placement, jacobian):
        rotation = self._base_placement.actInv(placement).rotation
        kept = np.vstack((jacobian[:3], (rotation.T @ jacobian[3:])[self._kept_axes]))
        kept.flags.writeable = False
        return kept

    def task_jacobian(self, joints: Vector) -> np.ndarray:
        """
        Return the task's Jacobian: :meth:`jacobian`, less the rows of the free axes.

        :param joints: chain joints
        :returns: numpy array of :attr:`task_size` rows: ``(vx, vy, vz)`` in the base
            frame, then the kept angular components about the tip link's axes; one column
            per joint
        """
        self.jacobian(joints)
        return self._task

    def task_rates(self, joints: Vector, twist: Vector) -> Tuple[float, ...]:
        """
        Return the task's components of a twist: the twist itself without free axes.

        :param joints: chain joints, for the tip link's orientation
        :param twist: ``(vx, vy, vz, wx, wy, wz)`` in the base frame
        :returns: :attr:`task_size` components, as :meth:`task_jacobian`'s rows
        """
        if not self.free_axes:
            return tuple(float(value) for value in twist)
        rotation = self.pose(joints)[1]
        angular = rotation.T @ np.asarray(twist[3:], dtype=float)
        return tuple(float(value) for value in twist[:3]) + tuple(
            float(angular[index]) for index in self._kept_axes)

    def lowered_rate_limits(self, lowered: Sequence[float] = ()) -> Tuple[float, ...]:
        """
        Return each chain joint's rate limit: its URDF velocity limit, or a lower one given.

        :param lowered: a limit per joint, first to last (rad/s); each only lowers the URDF's,
            and joints beyond the list keep theirs
        :returns: one limit per chain joint (rad/s)
        """
        caps = [float(limit) for limit in self.velocity_limits]
        for index, limit in enumerate(lowered[:len(caps)]):
            caps[index] = min(caps[index], float(limit))
        return tuple(caps)

    def free_axis_problem(self) -> Optional[str]:
        """
        Return why a free axis gains nothing, or None: it is the last joint's axis.

        The last joint's axis is fixed in the tip link's frame, so this holds at every pose.

        :returns: a warning with the reason, or None
        """
        joints = self._neutral_joints()
        rotation = self.pose(joints)[1]
        last = self.jacobian(joints)[3:, -1]
        if not self.free_axes or np.linalg.norm(last) < 1e-9:
            return None
        last = rotation.T @ (last / np.linalg.norm(last))
        for axis in self.free_axes:
            if abs(last[FREE_AXES.index(axis)]) >= LAST_AXIS_ALIGNED:
                return (f'free axis {axis} of {self.tip_link} is the axis of the last joint '
                        f'{self.joint_names[-1]}: that joint alone turns the tool about it, so '
                        'freeing it gains no freedom and the task loses rank where the full '
                        'one does (free an axis of a bent tool, or none)')
        return None

    def orientation_deviation(self, target: np.ndarray, actual: np.ndarray) -> float:
        """
        Return how far the tool's orientation is from a target, the free axes left out.

        :param target: rotation matrix wanted
        :param actual: rotation matrix measured
        :returns: the angle (rad): of the whole rotation without free axes; with one free
            axis, between the target's and the actual axis; otherwise of the rotation's
            components about the kept axes
        """
        if not self.free_axes:
            return float(np.linalg.norm(rotation_error(target, actual)))
        if self.free_axis is not None:
            column = self.free_axis
            cosine = float(np.asarray(target)[:, column] @ np.asarray(actual)[:, column])
            return math.acos(max(-1.0, min(1.0, cosine)))
        error = np.asarray(actual).T @ rotation_error(target, actual)
        return float(np.linalg.norm(error[self._kept_axes]))

    def singular_values(self, joints: Vector) -> np.ndarray:
        """
        Return the task Jacobian's singular values, largest first.

        :param joints: chain joints
        :returns: numpy array of ``min(6, n)`` values
        """
        jacobian = self.task_jacobian(joints)
        entry = self._recent[self._last_key]
        if entry[2] is None:
            # one decomposition per pose: the margin, the stop and the monitor all ask for it
            entry[2] = self._decomposer.values(jacobian)
        return entry[2]

    def decomposition(self, joints: Vector) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return the task Jacobian's singular value decomposition, its null space included.

        :param joints: chain joints
        :returns: ``(u, s, vt)`` shaped as ``numpy.linalg.svd`` gives them (full matrices),
            ``J = u[:, :k] diag(s) vt[:k]``: ``vt``'s rows beyond :attr:`task_size` span the
            null space of a redundant chain
        """
        jacobian = self.task_jacobian(joints)
        entry = self._recent[self._last_key]
        if entry[3] is None:
            # one per pose: a redundant policy's inverse and its null direction both read it
            entry[3] = self._decomposer.decomposition(jacobian)
            entry[2] = entry[3][1]
        return entry[3]

    def margin(self, joints: Vector) -> float:
        """
        Return the distance to the singular set: the smallest singular value.

        :param joints: chain joints
        :returns: ``sigma_min`` (0 on the singular set)
        """
        values = self.singular_values(joints)
        return float(values[-1]) if len(values) >= self.task_size else 0.0

    least_singular_value = margin

    def exact_inverse(self, joints: Vector, task_rates: Vector,
                      band: float) -> Optional[Tuple[float, ...]]:
        """
        Return the minimum-norm joint rates where nothing is filtered, else None.

        Outside the filter's band the solver's inverse is the exact one; a
        linear solve gives it without the full decomposition.

        :param joints: chain joints
        :param task_rates: the task's components (:meth:`task_rates`)
        :param band: the filter's band (:func:`~wrist_singularity.core.singular.solve`)
        :returns: one rate per joint, or None when a singular value lies inside the band
        """
        twist = np.asarray(task_rates, dtype=float)
        if self.redundant:
            # the decomposition a null-space policy reads next for its null direction
            u, values, vt = self.decomposition(joints)
            if values[-1] < band:
                return None
            return tuple((vt[:len(values)].T @ ((u.T @ twist) / values)).tolist())
        values = self.singular_values(joints)
        if len(values) < self.task_size or values[-1] < band:
            return None
        jacobian = self.task_jacobian(joints)
        if jacobian.shape[1] == self.task_size:
            return tuple(np.linalg.solve(jacobian, twist).tolist())
        return tuple((jacobian.T @ np.linalg.solve(jacobian @ jacobian.T, twist)).tolist())

    def stop_reach(self, dt: float) -> float:
        """
        Return the smallest singular value within which one step can reach the singular set.

        A joint step moves a singular value by about its length times the arm's
        reach (m per rad), taken as 1 m here: three steps at the fastest joint's
        limit, and no less than twice the filter band.

        :param dt: the step's length (s)
        :returns: the reach of the singular stop's check
        """
        return max(0.02, 3.0 * dt * self._fastest)

    def hand_rates(self, joints: Vector, rates: Vector) -> np.ndarray:
        """
        Return the tip's twist for joint rates (the controller's name for the task rates made).

        :param joints: chain joints
        :param rates: chain joint rates
        :returns: the task's components (:meth:`task_rates`): the twist without free axes
        """
        return self.task_jacobian(joints) @ np.asarray(rates, dtype=float)

    def twist(self, joints: Vector, rates: Vector) -> np.ndarray:
        """
        Return the tip's twist for joint rates.

        :param joints: chain joints
        :param rates: chain joint rates
        :returns: ``(vx, vy, vz, wx, wy, wz)`` in the base frame
        """
        return self.jacobian(joints) @ np.asarray(rates, dtype=float)

    def condition_number(self, joints: Vector) -> float:
        """
        Return ``sigma_max / sigma_min`` of the task Jacobian, inf on the singular set.

        :param joints: chain joints
        :returns: the condition number MoveIt Servo's singularity rule reads
        """
        values = self.singular_values(joints)
        if len(values) < self.task_size or values[-1] <= 0.0:
            return math.inf
        return float(values[0] / values[-1])


def arm_problem(description: str, base_link: str, tip_link: str) -> Optional[str]:
    """
    Return why an arm cannot be built from a description and two links, or None.

    :param description: the URDF's XML
    :param base_link: the chain's first link
    :param tip_link: its last link
    :returns: the reason, or None
    """
    try:
        Arm(description, base_link, tip_link)
    except DescriptionError as error:
        return str(error)
    return None


class Decomposer:
    """
    Singular value decompositions of an arm's task Jacobian, by Eigen's Jacobi SVD.

    The decomposition is a redundant policy's largest single cost per step.
    ``numpy.linalg.svd`` (LAPACK's) takes 18 us on an iiwa's 6 x 7 Jacobian in a
    loop of its own (the arm benchmark), and timers around the calls read 33-38
    us inside a control step, where the rest of the step leaves the caches cold;
    a pose's Jacobian with its decomposition took 50-55 us there.  With Eigen's
    two-sided Jacobi SVD (``JacobiSVD`` with its column-pivoting QR
    preconditioner, Eigen's default), through pinocchio's own bindings
    ``eigenpy``, the SVD alone takes 11 us and the pair took 31-35 us.
    The singular values agree with LAPACK's to 1e-14.  The singular vectors of
    a repeated or zero singular value, and every vector's sign, are each
    method's own choice: nothing here reads them as more than a basis.
    """

    def __init__(self) -> None:
        import eigenpy
        self._eigenpy = eigenpy
        options = eigenpy.DecompositionOptions
        self._full = int(options.ComputeFullU) | int(options.ComputeFullV)
        self._success = eigenpy.ComputationInfo.Success
        self._fresh_solvers()

    def _fresh_solvers(self):
        # two solvers, not one: one solver asked for vectors and for values alone in turn
        # reallocates on each change, 1-5 us more a pair
        self._with_vectors = self._eigenpy.ColPivHhJacobiSVD()
        self._values_only = self._eigenpy.ColPivHhJacobiSVD()

    def _after_a_report(self, matrix):
        # Eigen's answer to a NaN is the last matrix's decomposition, and its report of the
        # bad input stays on every later one: after a report, new solvers, and an error for a
        # matrix that is not finite (numpy's SVD answers an infinity with NaNs); numpy's
        # answer for any other
        self._fresh_solvers()
        if not np.all(np.isfinite(matrix)):
            raise np.linalg.LinAlgError('a matrix to decompose is not finite')

    def decomposition(self, matrix: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Return ``(u, s, vt)`` of a matrix, full, as ``numpy.linalg.svd(matrix)`` shapes them.

        :param matrix: m x n
        :returns: ``u`` (m x m), ``s`` (min(m, n), largest first), ``vt`` (n x n)
        :raises numpy.linalg.LinAlgError: for a matrix that is not finite
        """
        solver = self._with_vectors.compute(matrix, self._full)
        if solver.info() != self._success:
            self._after_a_report(matrix)
            return np.linalg.svd(matrix)
        return solver.matrixU(), solver.singularValues(), solver.matrixV().T

    def values(self, matrix: np.ndarray) -> np.ndarray:
        """
        Return a matrix's singular values, largest first.

        :param matrix: m x n
        :returns: min(m, n) values
        :raises numpy.linalg.LinAlgError: for a matrix that is not finite
        """
        solver = self._values_only.compute(matrix, 0)
        if solver.info() != self._success:
            self._after_a_report(matrix)
            return np.linalg.svd(matrix, compute_uv=False)
        return solver.singularValues()


def rotation_error(target: np.ndarray, actual: np.ndarray) -> np.ndarray:
    """
    Return the rotation vector that turns ``actual`` into ``target``, in the base frame.

    :param target: rotation matrix wanted
    :param actual: rotation matrix measured
    :returns: axis times angle (rad), ``log(target actual^T)``
    """
    relative = np.asarray(target) @ np.asarray(actual).T
    # read as Python floats: a tolerance step takes one, and numpy's trace and indexing were
    # most of its cost
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = relative.tolist()
    cosine = max(-1.0, min(1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    angle = math.acos(cosine)
    x, y, z = r21 - r12, r02 - r20, r10 - r01
    if angle < 1e-9:
        return np.array([0.5 * x, 0.5 * y, 0.5 * z])
    if math.pi - angle < 1e-6:
        # near a half turn the antisymmetric part vanishes: the axis from the symmetric part
        column = int(np.argmax(np.diag(relative)))
        axis = relative[:, column] + np.eye(3)[column]
        return angle * axis / np.linalg.norm(axis)
    across = 2.0 * math.sin(angle)
    return np.array([angle * x / across, angle * y / across, angle * z / across])


def joints_of_chain(arm: Arm, positions: Sequence[float]) -> Tuple[float, ...]:
    """
    Return the chain's joints as floats, checked for length.

    :param arm: the arm
    :param positions: one value per chain joint
    :returns: tuple of floats
    :raises ValueError: for a wrong length
    """
    if len(positions) != len(arm.joint_names):
        raise ValueError(f'the chain has {len(arm.joint_names)} joints '
                         f'({", ".join(arm.joint_names)}), got {len(positions)} values')
    return tuple(float(value) for value in positions)
