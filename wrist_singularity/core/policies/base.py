"""
The interface every policy has: :meth:`Policy.step`, and what it shares.

Conventions as in :mod:`~wrist_singularity.core.policies.settings`.
"""

from typing import Optional, Tuple

import numpy as np

from wrist_singularity.core.checks import finite_values, positive_number
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.limits import Bounds, Limits, RateLimit
from wrist_singularity.core.policies.settings import PolicySettings, PolicyStep
from wrist_singularity.core.singular import Solver
from wrist_singularity.core.wrist import Wrist


class Policy:
    """
    Interface of a policy: :meth:`step` maps joints and task rates to joint rates.

    A policy is one class with a :attr:`name`; the registry
    :data:`~wrist_singularity.core.policies.POLICIES` maps the ``policy``
    parameter's values to the classes.  The limiting policies (all but
    ``raw``) send their rates through :attr:`limits`
    (:class:`~wrist_singularity.core.policies.limits.Limits`).

    :param settings: the tunables, a :class:`PolicySettings`
    """

    name = ''
    """Value of the controller's ``policy`` parameter that selects it."""

    needs_redundant_joint = False
    """Whether the policy turns the wrist's fourth joint, so a 3-axis wrist cannot run it."""

    runs_on_arm = False
    """Whether the policy runs on a whole arm (:class:`~wrist_singularity.core.arm.Arm`): only
    those that need nothing of a wrist's geometry."""

    runs_on_wrist = True
    """Whether the policy runs on a wrist: all but those that need an arm's tip and tool."""

    @classmethod
    def unsupported(cls: type, chain: Wrist) -> Optional[str]:
        """
        Return why the policy cannot run on a chain, or None.

        :param chain: the robot's kinematics
        :returns: the reason, or None
        """
        if getattr(chain, 'kind', 'wrist') == 'arm' and not cls.runs_on_arm:
            from wrist_singularity.core.policies import POLICIES
            usable = ', '.join(name for name, policy in POLICIES.items() if policy.runs_on_arm
                               and (chain.redundant or not policy.needs_redundant_joint))
            return (f'policy {cls.name} runs on a wrist only; on an arm choose one of: '
                    f'{usable}')
        if getattr(chain, 'kind', 'wrist') != 'arm' and not cls.runs_on_wrist:
            return (f'policy {cls.name} runs on an arm only (robot_description): on a wrist '
                    'choose raw, scaled or dls, or a 4-axis policy')
        if cls.needs_redundant_joint and not chain.redundant:
            if getattr(chain, 'kind', 'wrist') == 'arm':
                return (f'policy {cls.name} moves in the null space of the task, and this arm '
                        f'has {len(chain.joint_names)} joints for {chain.task_size} task '
                        f'components: it needs exactly {chain.task_size + 1} (7 joints, or '
                        'free_axes on 6); choose raw, scaled, dls or tolerance')
            return (f'policy {cls.name} turns the redundant fourth joint, and the wrist has '
                    'three: choose raw, scaled or dls for a 3-axis wrist')
        return None

    escapes = True
    """Whether the policy turns off the singular set for what its inverse loses there
    (:class:`~wrist_singularity.core.singular.Escape`); a policy with its own way out says no."""

    keeps_path = False
    """Whether the policy slows down near its singular set rather than leave the path (time
    scaling: ``scaled``, ``pinv``, ``nullspace``)."""

    def __init__(self, settings: PolicySettings):
        self.limits = None
        self.settings = settings

    @property
    def settings(self) -> PolicySettings:
        """Return the :class:`PolicySettings` in force; new ones take effect next step."""
        return self._settings

    @settings.setter
    def settings(self, settings: PolicySettings) -> None:
        self._settings = settings
        self.chain = settings.chain
        previous = None if self.limits is None else self.limits.previous
        driven = (tuple(range(len(self.chain.joint_names))) if self.needs_redundant_joint
                  else self.chain.primary_joints)
        self.limits = Limits(settings, self.chain.joint_names, driven)
        if previous is not None:
            self.limits.previous = previous
        position = self.limits.stops.limits
        centre = [0.0 if free else 0.5 * (low + high)
                  for free, low, high in zip(position.continuous, position.lower, position.upper)]
        self.solver = Solver(self.chain, driven, settings.singular_band, self.limits.caps,
                             centre, self.escapes, self.keeps_path)

    @property
    def rate_limits(self) -> RateLimit:
        """Return the rate limit (rad/s): one for every joint, or a tuple of one per joint."""
        return self.limits.rate_limit

    @property
    def previous_rates(self) -> Tuple[float, ...]:
        """Return the rates the last limited step commanded (zero after a reset)."""
        return self.limits.previous

    @previous_rates.setter
    def previous_rates(self, rates: Vector) -> None:
        self.limits.previous = tuple(float(rate) for rate in rates)

    def step(self, joints: Vector, task_rates: Vector, dt: float) -> PolicyStep:
        """
        Return the joint rates for one control step, the arguments checked first.

        :param joints: measured joints (rad), one per joint
        :param task_rates: commanded task rates (on a wrist ``(p, q, r)``, rad/s)
        :param dt: control period (s), above 0
        :returns: a :class:`PolicyStep`
        :raises ValueError: naming the argument, for a non-finite value, a wrong length
            or a ``dt`` that is not above 0
        """
        if len(joints) != len(self.chain.joint_names):
            raise ValueError(f'joints needs {len(self.chain.joint_names)} angles, got '
                             f'{len(joints)}')
        if len(task_rates) != self.chain.task_size:
            raise ValueError(f'task_rates needs {self.chain.task_size} components, got '
                             f'{len(task_rates)}: {self.chain.task_words}')
        finite_values('joints', joints)
        finite_values('task_rates', task_rates)
        positive_number('dt', dt)
        # one array of the joints for the whole step: a tuple (a message's) was made one again
        # by each of the step's parts, about twenty times
        joints = np.array(joints, dtype=float)
        # this step's own: a stop beyond the reach, then a command the pose can make, went on
        # saying beyond_reach while the arm moved, where the answer bypassed the solver's escape
        self.solver.scale = 1.0
        self.solver.escape.beyond_reach = False
        if self.limits.acceleration.max_accel > 0.0:
            # the escape and the slow-down planned at the full rate limits, then cut to what the
            # acceleration allows, left an iiwa straight up dithering at the set for 2.5 s; the
            # pose for the rates nearest the wanted ones where no common factor meets the limit
            self.solver.plan_within(self.limits.reachable(dt))
            self.limits.pose = joints
        step = self.rates_for(joints, task_rates, dt)
        if self.solver.scale != 1.0:
            # the solve slowed the rates down near the singular set: that is time lost too
            step = step._replace(scale=step.scale * self.solver.scale)
        if self.solver.escape.beyond_reach:
            step = step._replace(beyond_reach=True)
        return step

    def rates_for(self, joints: Vector, task_rates: Vector, dt: float) -> PolicyStep:
        """
        Return the joint rates for one control step: the policy's own rule, on checked arguments.

        :param joints: measured joints (rad)
        :param task_rates: commanded task rates
        :param dt: control period (s)
        :returns: a :class:`PolicyStep`
        """
        raise NotImplementedError

    def reset(self) -> None:
        """Start again from rest: the last rates commanded count as zero."""
        self.limits.reset()
        self.solver.reset()

    def limited(self, rates: Vector, dt: float, bounds: Bounds = None, joints: Vector = None,
                task_rates: Vector = None) -> PolicyStep:
        """
        Return a step's rates within the rate, singular-set, position and acceleration limits.

        :param rates: the wanted joint rates (rad/s)
        :param dt: the control period (s)
        :param bounds: the stops' rate range, from :meth:`position_bounds`
        :param joints: the measured joints (rad), for the singular stop
        :param task_rates: the command, for the singular stop
        :returns: a :class:`PolicyStep`
        """
        return self.limits.apply(rates, dt, bounds, joints, task_rates)

    def position_bounds(self, joints: Vector, dt: float) -> Bounds:
        """
        Return the range of rates the joints' stops allow this step, or None without stops.

        :param joints: measured joints (rad)
        :param dt: the control period (s)
        :returns: ``(low, high)`` numpy arrays, or None
        """
        return self.limits.bounds(joints, dt)
