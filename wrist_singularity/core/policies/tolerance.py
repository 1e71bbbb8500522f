"""
An arm's bounded orientation tolerance: the tip keeps its path, the tool may lag a little.

Industrial controllers sell this as their wrist-singularity handling (ABB's
``SingArea`` instruction with its ``Wrist`` switch): near the singularity the
tool's orientation may deviate from the commanded one by a bounded angle while
the tool point stays on its path, and it is brought back after.

Conventions (``docs/conventions.md``, "The arm"): as in
:mod:`~wrist_singularity.core.arm`, the task the twist less its free axes; the
deviation ``e`` is the rotation vector with ``R_commanded = exp(e) R_measured``
in the base frame, its angle ``|e|`` in rad (with one free axis, the turn of
the tool's axis onto the commanded one's; with two, the part about the kept
axis); the commanded orientation is the integral of the commanded angular rate
times the share of it made.
"""

import math
from typing import Optional

import numpy as np

from wrist_singularity.core.arm import FREE_AXES, rotation_error
from wrist_singularity.core.geometry import Vector
from wrist_singularity.core.policies.base import Policy
from wrist_singularity.core.policies.limits import Bounds
from wrist_singularity.core.policies.settings import PolicySettings, PolicyStep
from wrist_singularity.core.policies.turn import BrakedTurn, NEAR_THE_SET
from wrist_singularity.core.singular import EXACT as ON_THE_SET
from wrist_singularity.core.singular import short_of_the_set

RETURN_TIME = 0.1
"""Time constant (s) with which the tool's orientation is brought back to the commanded one."""

SLOWING_WEIGHT = 1e6
"""Weight of a slow-down against a shortfall of the angular rate (rad/s) squared: the tool lags
within the tolerance before the tip slows, and the tip slows only once the tool cannot lag
further."""

RATE_WEIGHT = 1e-6
"""Weight of the joint rates' squares: the least motion among equal answers."""

EXACT = 1e-4
"""A deviation (rad) below this is none: the exact inverse is taken when it is within limits."""

CROSSING_BAND = NEAR_THE_SET
"""Smallest singular value below which a 6-joint arm passes through its singular set at the
rate it entered with, rather than turn back (the band a 1-2 deg near miss enters); a jog that
begins at rest within it did not enter it (:class:`~wrist_singularity.core.policies.turn.
BrakedTurn`)."""

TURNING_AROUND = 0.95
"""Share of its rate limit above which a wrist joint entering the crossing band is already
turning around the singular set (the wrist's spin of a near miss under way): the passage goes
that way, with no crossing, which would have to undo the turn."""

FOLDING = 'folding'
"""The crossing's state for a passage that entered the band turning around: none is kept."""

CROSSING_WEIGHT = 1e3
"""Weight of the crossing's rate kept (rad/s of the joints along the determinant's slope,
squared): above the tool's tracking, below the tip's speed."""

SPIN_WEIGHT = 1.0
"""Weight of the joints' motion along the lost direction (rad/s, squared) while a crossing has
not yet reached the set: the tool's tracking's own weight, so that the wrist does not spin
there as the exact answer does (a spin the other branch would have to undo)."""

SOLVER_ACCURACY = 1e-8
"""proxsuite's absolute accuracy (rad/s, m/s)."""

WARM_REACH = 0.01
"""Farthest (rad) a joint may be from where the last step's rates led it for the QP to start
from the last step's answer; farther, the problem is another one and is solved cold."""

CUTS = 2
"""Planes the norm's bound may add to a step's QP: each solved again with one more."""

SLACK = 1e-4
"""Rate (rad/s) the deviation's planes are widened by: a bound exactly at the answer at rest
made the solver's test of feasibility fail (a feasible set of one point)."""

UNBOUNDED = 1e20
NO_OFFSET = np.zeros(3)

SLOPE_STEPS = 10
"""Steps a slope of ``det J`` serves before it is taken again (a passage lasts a few hundred)."""

PROBE = 1e-6
"""Step of the joints (rad) for the slope of the Jacobian's determinant."""


class TolerancePolicy(BrakedTurn, Policy):
    """
    Arm, a small QP per step: the tip exact, the tool within ``orientation_tolerance``.

    With ``q_dot`` the joint rates, ``s`` the share of the command made (1: on
    time), ``(v, w)`` the commanded twist, ``J_v`` and ``J_w`` the linear and
    angular rows of the Jacobian, and ``e`` the tool's deviation from the commanded
    orientation (a rotation vector in the base frame)::

        minimise   1e6 (1 - s)^2 + |J_w q_dot - s w - e / 0.1 s|^2 + 1e-6 |q_dot|^2
        such that  J_v q_dot = s v                       (the tip on its path)
                   |e + dt (s w - J_w q_dot)| <= max(tol, |e|)    (the tool within the
                                                                    tolerance)
                   low <= q_dot <= high                  (rate limits and joint stops; the
                                                          answer clipped to them)
                   0 <= s <= 1

    The tool lags in the direction the wrist cannot turn near its singularity,
    within the tolerance, while the tip keeps its speed; the deviation is fed
    back, so it returns after the passage; only when the tool cannot lag
    further does the tip slow down, as under ``scaled``.  With a tolerance of 0
    it is time scaling, step for step, and solves no QP.

    * The norm's bound is kept by planes: the box of each axis and the plane
      square to ``e``; where the answer still leaves the ball, a plane square to
      its deviation, and the QP solved again (twice at most); still outside, the
      answer is time scaling's, which keeps the deviation as it is.
    * Near a 6-joint arm's singular set (smallest singular value below
      :data:`CROSSING_BAND`) the rate of ``det J`` the arm entered with is kept, a
      soft row, until ``det J`` has changed sign: the wrist passes through, as
      ``SingArea`` does, rather than turn back.  Past the set the rate is free,
      so the deviation comes back, but never turns back toward the set (an
      inequality).  Until the set the joints' motion along the lost direction (the
      right singular vector of the smallest singular value: the spin of the
      exact answer) is weighed as the tool's tracking is, so the tool lags
      instead.  A wrist that enters the band with a joint at
      :data:`TURNING_AROUND` of its rate limit is already turning around the
      set, and goes on that way, with no crossing.  Where no crossing is kept
      (that passage, or one moving away), a step's motion along the lost
      direction that would carry the arm across the set is cut to half the way
      (:meth:`_not_across`): the tool lags instead.
    * Near a singularity that is not the wrist's (:meth:`_wrist_near`: a straight
      elbow, the shoulder) the tool's orientation buys no reach: the answer is
      time scaling's, its escape and its stop beyond the reach included.
    * The commanded orientation is the integral of the commanded angular rate
      times the share made, from the tool's orientation at the first step after
      a start or a stop: a stop (a stale command, a pause) forgets the
      deviation, a zero command moves nothing and keeps it.  A tool found
      further off than the tolerance (the robot did not follow) has the
      commanded orientation drawn in to the tolerance: no step makes up more.
    * Where the deviation is under :data:`EXACT` and the exact inverse is within
      the limits, that is the answer, with no QP.  Off the crossing band, where
      the inverse of the twist with the deviation's return added is within the
      limits, that is the answer, the QP's own there (:meth:`_fed_back`).  Where
      the solver fails, the answer is time scaling's too (:attr:`failures`
      counts them).
    * Under ``max_joint_accel``, with no crossing kept (a jog out of the wrist
      singularity), the wrist's turn off the set is braked where it would
      overshoot (:meth:`_turn_braked_in_time`).  A jog in the direction lost that
      begins at rest within :data:`CROSSING_BAND` did not enter the band: it keeps
      no crossing, and ``det J`` keeps its sign (an inequality), the arm leaving
      the set on the side it is on.
    * With free axes (``free_axes``) ``J_w``, ``w`` and ``e`` leave out the
      tool's rotation about them: the tolerance bounds what the task constrains.

    Solved by proxsuite's dense solver (PyPI ``proxsuite``, rosdep ``proxsuite``),
    warm-started from the last step where this step's pose is the one the last
    step's rates led to (:data:`WARM_REACH`), and cold after a reset or a jump.
    """

    name = 'tolerance'
    runs_on_arm = True
    runs_on_wrist = False
    keeps_path = True
    brakes_in_band = True

    def __init__(self, settings: PolicySettings):
        self._commanded = None
        self._deviation_angle = 0.0
        self._qp = None
        self._last_step = None
        self._crossing = None
        self._wrist = None
        self.failures = 0
        """Steps whose QP the solver did not solve (the time-scaled answer was taken)."""
        super().__init__(settings)

    @property
    def deviation(self) -> float:
        """Return the tool's angle from the commanded orientation at the last step (rad)."""
        return self._deviation_angle

    def reset(self) -> None:
        """Start again from rest: the commanded orientation is the tool's, at the next step."""
        super().reset()
        self._commanded = None
        self._deviation_angle = 0.0
        self._crossing = None
        self._wrist = None
        self._forget_warm_start()

    def _forget_warm_start(self):
        # the next QP solved cold: a warm start from an unrelated problem (after a reset, or a
        # jump of the pose) stopped where a stale multiplier held a joint at its rate limit,
        # 2.2 rad/s from the optimum on an iiwa, and took 6 times as long as a cold solve
        self._qp = None
        self._last_step = None

    def rates_for(self, joints: Vector, twist: Vector, dt: float) -> PolicyStep:
        """
        Return the rates that keep the tip exact and the tool within the tolerance, limited.

        :param joints: measured chain joints (rad)
        :param twist: commanded ``(vx, vy, vz, wx, wy, wz)`` in the base frame
        :param dt: control period (s)
        :returns: a :class:`PolicyStep` whose ``scale`` is the share of the command made
        """
        return self.tolerant_step(joints, twist, dt, self.position_bounds(joints, dt))

    def tolerant_step(self, joints: Vector, twist: Vector, dt: float, bounds: Bounds,
                      wanted: Optional[np.ndarray] = None) -> PolicyStep:
        """
        Return the tolerance's step, the answer it keeps where exact being ``wanted``'s if given.

        :param joints: measured chain joints (rad)
        :param twist: commanded twist in the base frame
        :param dt: control period (s)
        :param bounds: the stops' rate range, from :meth:`position_bounds`
        :param wanted: a redundant policy's own rates (its choice in the null space): taken
            where the tool is on its orientation and they make the twist within the limits,
            leaned to in the QP, and taken near a singularity not the wrist's; None: the
            exact inverse's, and time scaling's
        :returns: a :class:`PolicyStep` whose ``scale`` is the share of the command made
        """
        arm = self.chain
        rotation = arm.pose(joints)[1]
        if self._commanded is None:
            self._commanded = rotation
        deviation = self._deviation(rotation)
        self._deviation_angle = math.sqrt(float(deviation @ deviation))
        tolerance = self.settings.orientation_tolerance
        if self._deviation_angle > tolerance * (1.0 + 1e-6) + EXACT:
            # the tool is further off than the policy let it go: the robot did not follow (a
            # stalled or held plant). The commanded orientation is drawn in to the tolerance,
            # so that no step makes up more than the tolerance, whatever was missed
            kept = deviation * (tolerance / self._deviation_angle)
            self._commanded = rotation_about_vector(kept) @ rotation
            deviation = kept
        twist = np.asarray(twist, dtype=float)
        if not any(twist.tolist()):
            self._from_rest = None
            step = self.limited(self.limits.still, dt, bounds, joints, twist)
            return step._replace(deviation=self._deviation_angle)

        def time_scaled():
            # the singular set's own answer: time scaling's (or the redundant policy's), its
            # escape and its stop beyond the reach included
            if wanted is not None:
                return wanted
            return np.asarray(self.solver.rates(joints, twist))

        share, rates, stop_at = 1.0, None, joints
        jacobian = arm.task_jacobian(joints)
        off_band = arm.margin(joints) >= CROSSING_BAND
        if off_band:
            # no crossing kept off the band, nor a judgement of whose singularity it is: a
            # passage's, left there by the exact inverse with the tool on its orientation,
            # was the next passage's at its first step in the band
            self._crossing = self._wrist = None
        # the angular rate commanded, in the base frame (a free axis's part none)
        angular = twist[3:] if not arm.free_axes else rotation @ self._embedded(twist[3:])
        if self._deviation_angle < EXACT:
            if wanted is None:
                exact = arm.exact_inverse(joints, twist, self.settings.singular_band)
            else:
                missed = np.abs(jacobian @ wanted - twist) - 1e-6 * np.abs(twist)
                exact = wanted if float(missed.max()) <= 1e-9 else None
            if exact is not None and self._within(exact, bounds):
                rates = np.asarray(exact)
        elif tolerance > 0.0 and dt < RETURN_TIME and off_band:
            rates = self._fed_back(joints, twist, jacobian, rotation, deviation, bounds, wanted)
        if rates is None and (tolerance <= 0.0 or self.solver.escape.holds_beyond(twist)
                              or not self._wrist_near(joints)):
            # no tolerance: time scaling's, with no QP (one with a bound of 0 took the solver
            # 19 ms a step); or the arm itself is near a singularity (a straight elbow, the
            # shoulder), where the tool's orientation buys no reach; or time scaling has found
            # a lost part of this command beyond the reach, which the QP does not judge (at the
            # KR 6's tool bound it answered at one step in six, A4 at up to half its limit
            # chasing that part, and back onto the set the next step)
            rates = time_scaled()
        if rates is None:
            if not self._follows(joints):
                self._forget_warm_start()
            crossing = self._crossing_row(joints)
            share, rates = self._solve(arm.jacobian(joints), twist[:3], angular, deviation, dt,
                                       bounds, crossing, wanted, self._kept_projection(rotation))
            if share is not None and crossing is None:
                rates = self._not_across(joints, rates, dt, bounds)
            # the QP's answer is within the limits, and its passage through the singular set
            # is the crossing's: no singular stop after it
            stop_at = None
            if share is None:
                # no answer within the tolerance, or the solver failed: the time-scaled
                # exact answer, as scaled gives it, which keeps the deviation as it is
                share, rates, stop_at = 1.0, time_scaled(), joints
        rates = self._turn_braked(joints, rates, twist, dt)
        step = self.limited(rates, dt, bounds, stop_at, twist * share)
        # the joints copied: a caller may refill its array for the next step
        self._last_step = (joints.tolist() if isinstance(joints, np.ndarray) else tuple(joints),
                           step.joint_rates, dt)
        # the commanded orientation moves on by the share of the command made this step
        if any(angular.tolist()):
            turn = step.scale * share * angular * dt
            self._commanded = rotation_about_vector(turn) @ self._commanded
        return PolicyStep(step.joint_rates, step.scale * share, step.path_kept,
                          step.stopped_joint, deviation=self._deviation_angle,
                          beyond_reach=step.beyond_reach)

    def _passing_through(self):
        # a crossing passes through at the rate it entered with
        return self._crossing is not None

    def _fed_back(self, joints, twist, jacobian, rotation, deviation, bounds, wanted):
        """
        Return the QP's answer off the crossing band where it is an inverse: or None.

        Off the band the QP keeps no crossing, and where the tool's deviation is fed
        back exactly (``J_w q_dot = w + e / 0.1 s``) with the tip on its path and the
        whole command made, its cost is the rates' term alone: the least motion (from
        the redundant policy's own rates, if given) that makes the twist with the
        deviation's return added.  That is an inverse of the task's Jacobian; where it
        is within the limits it is the answer, with no QP.  The QP's own answer differs
        from it by the QP's damping, its rates' weight of 1e-6 against the smallest
        singular value squared (a quarter of a percent at the band's edge), and along a
        redundant arm's self-motion by the solver's accuracy there.  The deviation
        shrinks by ``dt / 0.1 s`` of itself, within its bound.  Along a path the
        plant's integration leaves the tool a few hundredths of a degree off, and every
        such step solved the QP.
        """
        arm = self.chain
        returning = deviation / RETURN_TIME
        if arm.free_axes:
            returning = (rotation.T @ returning)[self._kept()]
        fed = np.array(twist, dtype=float)
        fed[3:] += returning
        if wanted is None:
            exact = arm.exact_inverse(joints, fed, self.settings.singular_band)
            exact = None if exact is None else np.array(exact)
        else:
            # the least change from the policy's own rates: the pseudo-inverse of what they miss
            u, values, vt = arm.decomposition(joints)
            if float(values[-1]) < self.settings.singular_band:
                return None
            exact = wanted + vt[:len(values)].T @ ((u.T @ (fed - jacobian @ wanted)) / values)
        if exact is None or not self._within(exact, bounds):
            return None
        return exact

    def _follows(self, joints):
        """Say whether the pose is the one the last step's rates led to, within WARM_REACH."""
        if self._last_step is None:
            return False
        before, rates, dt = self._last_step
        return len(before) == len(joints) and all(
            abs(now - (then + dt * rate)) <= WARM_REACH
            for now, then, rate in zip(joints, before, rates))

    def _not_across(self, joints, rates, dt, bounds):
        """
        Return the QP's rates with their spin cut short of the singular set, where none is kept.

        With no crossing kept (a passage that turns around the set, or one moving away)
        a 6-joint arm's step that would carry it across the set is cut along the lost
        direction (:func:`~wrist_singularity.core.singular.short_of_the_set`): the
        QP, chasing the tool's lost rotation at the rate limit, crossed the set and
        came straight back, step after step (a KR 6 stretched at its wrist singularity, A4
        and A6 reversing at their limits for 0.35 s).  The tool lags instead.
        """
        if len(rates) != self.chain.task_size:
            return rates
        return short_of_the_set(self.chain, joints, rates, dt, CROSSING_BAND, self.limits.caps,
                                bounds)

    def _deviation(self, rotation):
        """
        Return the tool's deviation from the commanded orientation, a rotation vector (base frame).

        With no free axes, the rotation from the tool to the commanded orientation.  With
        one free axis, the turn of the tool's axis onto the commanded one's (the angle
        :meth:`~wrist_singularity.core.arm.Arm.orientation_deviation` reads); with two,
        the rotation's part about the kept axis.
        """
        arm = self.chain
        if not arm.free_axes:
            return rotation_error(self._commanded, rotation)
        if arm.free_axis is not None:
            actual = rotation[:, arm.free_axis]
            target = self._commanded[:, arm.free_axis]
            across = np.cross(actual, target)
            size = float(np.linalg.norm(across))
            if size < 1e-15:
                return NO_OFFSET.copy()
            return across * (math.atan2(size, float(actual @ target)) / size)
        error = rotation.T @ rotation_error(self._commanded, rotation)
        return rotation @ self._embedded(error[self._kept()])

    def _kept(self):
        return [index for index, name in enumerate(FREE_AXES) if name not in self.chain.free_axes]

    def _embedded(self, kept_components):
        # the kept axes' components as a vector in the tip link's frame, 0 about a free axis
        vector = np.zeros(3)
        vector[self._kept()] = kept_components
        return vector

    def _kept_projection(self, rotation):
        # the base-frame projector that leaves out the tip link's free axes: the tracking and
        # the tolerance are on what the task constrains
        if not self.chain.free_axes:
            return None
        kept = rotation[:, self._kept()]
        return kept @ kept.T

    def _within(self, rates, bounds):
        values = rates.tolist() if isinstance(rates, np.ndarray) else [float(r) for r in rates]
        # a loop, not any() over a generator: once a step, where the generators cost most
        for rate, cap in zip(values, self.limits.caps):
            if abs(rate) > cap:
                return False
        if bounds is None:
            return True
        for rate, low, high in zip(values, bounds[0].tolist(), bounds[1].tolist()):
            if not low <= rate <= high:
                return False
        return True

    def _wrist_near(self, joints):
        """
        Say whether the singularity near, if any, is the wrist's: what the tolerance is for.

        Within :data:`CROSSING_BAND` of the singular set, by the arm's own judgement
        (:meth:`~wrist_singularity.core.arm.Arm.singularity_in_wrist`), judged again every
        :data:`SLOPE_STEPS` steps in the band.
        """
        if self.chain.margin(joints) >= CROSSING_BAND:
            self._wrist = None
            return True
        if self._wrist is None or self._wrist[1] >= SLOPE_STEPS:
            self._wrist = (self.chain.singularity_in_wrist(joints), 0)
        self._wrist = (self._wrist[0], self._wrist[1] + 1)
        return self._wrist[0]

    def _crossing_row(self, joints):
        """
        Return ``(g, rate, lost)``: the passage goes on at ``g . q_dot = rate``; or None.

        Near its singular set a square Jacobian's determinant ``det J`` goes through
        zero on a passage and turns back on a fold.  Entering the band, the rate of
        ``det J`` is kept (in sign and size) until ``det J`` has changed sign: the
        wrist goes through, at the rate it entered with, and the tool's deviation
        (within the tolerance) pays for what the wrist cannot turn meanwhile.  Not
        where a wrist joint enters at its rate limit (:meth:`_wrist_turning_around`):
        that passage turns around the set, as the exact answer does, to the band's end.

        ``lost`` is the unit joint motion the arm loses at the set (the right
        singular vector of the smallest singular value) until ``det J`` has changed
        sign: the exact answer spins the wrist along it as it passes near, a spin
        which, once the wrist is through on the other branch, it would have to undo
        (seed 13's fifth random UR5e-class path: 0.415 s late with the spin free, on
        time with it weighed).  It is None past the set, where the rate is no longer
        kept, but its sign is (:meth:`_solve`): kept on to the band's end, the rate
        held a wrist that entered slowly in the band, where the tool's deviation
        cannot come back (seed 13's fourth KR 6 path, a 1.9 deg miss: 0.070 s late,
        the tool 1.92 deg off at its end); with no row at all, the QP chased the
        deviation back across the set where a wrist joint was held at its stop, and
        stood the arm still there.
        """
        # asked only with a tolerance above 0: at 0 the step is time scaling's, with no QP
        jacobian = self.chain.task_jacobian(joints)
        if jacobian.shape[0] != jacobian.shape[1]:
            return None
        if self.chain.margin(joints) >= CROSSING_BAND:
            self._crossing = None
            return None
        if self._crossing is FOLDING:
            return None
        if self._from_rest is not None:
            return self._own_side_row(jacobian, joints)
        if self._crossing is None and self._wrist_turning_around():
            self._crossing = FOLDING
            return None
        determinant = float(np.linalg.det(jacobian))
        if self._crossing is not None and self._crossing[2] < SLOPE_STEPS:
            entering, slope, age, lost = self._crossing
            self._crossing = (entering, slope, age + 1, lost)
        else:
            slope = self._slope(jacobian, joints, determinant)
            if self._crossing is None:
                entering = float(slope @ np.asarray(self.previous_rates))
                if entering * determinant >= 0.0:
                    return None  # moving away from the set, or not moving: nothing to keep
            else:
                entering = self._crossing[0]
            lost = self.chain.decomposition(joints)[2][jacobian.shape[0] - 1]
            self._crossing = (entering, slope, 1, lost)
        size = float(np.linalg.norm(slope))
        if size <= 0.0:
            return None
        # before the set, det J has the sign opposite to the rate it is kept at
        return slope / size, entering / size, lost if entering * determinant < 0.0 else None

    def _own_side_row(self, jacobian, joints):
        # a jog that began at rest in the band leaves the set on the side it is on: det J's
        # rate of its own sign, or none. From rest under max_joint_accel the first step's
        # ramp made a crossing of a creep toward the set, kept while the tool lagged, and
        # the QP's tracking carried the KR 6's A5 across the set, where its turn had to undo
        # itself: from 0.001 rad off the set 3 of 12 random lost jogs to their end
        if self.chain.margin(joints) <= ON_THE_SET:
            return None  # on the set: its first step chooses the side
        determinant = float(np.linalg.det(jacobian))
        slope = self._slope(jacobian, joints, determinant)
        size = float(np.linalg.norm(slope))
        if size <= 0.0:
            return None
        return slope / size, math.copysign(1.0, determinant), None

    def _wrist_turning_around(self):
        # a near miss's exact answer spins the two outer wrist joints against each other, the
        # faster the closer it passes; one at its rate limit has turned a good part of the way
        # round (1.6 deg of miss on a UR5e-class arm: 0.9 rad), which a crossing, on the other
        # branch, would turn back while the tip waits (0.36 s late)
        caps = np.asarray(self.limits.caps, dtype=float)[-3:]
        rates = np.abs(np.asarray(self.previous_rates, dtype=float)[-3:])
        return bool(np.any(rates >= TURNING_AROUND * caps))  # the limits are above 0

    def _slope(self, jacobian, joints, determinant):
        joints = np.asarray(joints, dtype=float)
        slope = np.array([(np.linalg.det(self.chain.task_jacobian(joints + PROBE * step))
                           - determinant) / PROBE for step in np.eye(len(joints))])
        # the probes moved the Jacobian's cache: back to this pose for the steps that follow
        self.chain.task_jacobian(joints)
        return slope

    def _solve(self, jacobian, linear, angular, deviation, dt, bounds, crossing, wanted=None,
               projection=None):
        count = jacobian.shape[1]
        size = count + 1  # x = (q_dot, s)
        tracking = np.empty((3, size))
        tracking[:, :count] = jacobian[3:] if projection is None else projection @ jacobian[3:]
        tracking[:, count] = -angular
        hessian = tracking.T @ tracking
        hessian.flat[::size + 1] += RATE_WEIGHT
        hessian[count, count] += SLOWING_WEIGHT - RATE_WEIGHT
        gradient = tracking.T @ (deviation / -RETURN_TIME)
        gradient[count] -= SLOWING_WEIGHT
        if wanted is not None:
            # the least motion away from the redundant policy's own rates, not from rest
            gradient[:count] -= RATE_WEIGHT * wanted
        if crossing is not None and crossing[2] is not None:
            # before the set, a soft row: the crossing's rate kept, above the tool's tracking,
            # below its speed; and the spin along the lost direction weighed
            row = np.append(crossing[0], 0.0)
            hessian += CROSSING_WEIGHT * np.outer(row, row)
            gradient -= CROSSING_WEIGHT * crossing[1] * row
            spin = np.append(crossing[2], 0.0)
            hessian += SPIN_WEIGHT * np.outer(spin, spin)
        equality = np.empty((3, size))
        equality[:, :count] = jacobian[:3]
        equality[:, count] = -linear
        # the deviation after the step, e + dt (s w - J_w q_dot): each axis, along e, and
        # the cuts that the norm's bound adds where the step's answer leaves it (rows 0-3,
        # and 5 on; row 4 is det J's sense past the set, below); in rad/s, the rate at
        # which it changes over the step (per step, the solver's tests of feasibility were
        # fooled by bounds of 1e-5)
        rows = 5 + CUTS
        inequality = np.zeros((rows, size))
        rate = inequality[:3]
        rate[:] = -tracking
        tolerance = self.settings.orientation_tolerance
        allowed = np.maximum(tolerance, np.abs(deviation))
        upper, lower = np.full(rows, UNBOUNDED), np.full(rows, -UNBOUNDED)
        upper[:3] = (allowed - deviation) / dt + SLACK
        lower[:3] = (-allowed - deviation) / dt - SLACK
        length = self._deviation_angle
        limit = max(tolerance, length)
        if length > EXACT:
            inequality[3] = (deviation / length) @ rate
            upper[3] = (limit - length) / dt + SLACK
        if crossing is not None and crossing[2] is None:
            # past the set: det J's rate free, but of the crossing's sign or none (no turning
            # back toward the set)
            inequality[4, :count] = math.copysign(1.0, crossing[1]) * crossing[0]
            lower[4] = 0.0
        caps = np.asarray(self.limits.caps)
        low, high = np.zeros(size), np.ones(size)
        low[:count], high[:count] = -caps, caps
        if bounds is not None:
            low[:count] = np.maximum(low[:count], bounds[0])
            high[:count] = np.minimum(high[:count], bounds[1])
        # a stop's bounds may exclude 0 by a rounding: the QP must stay feasible at rest
        np.minimum(low, 0.0, out=low)
        np.maximum(high, 0.0, out=high)
        for cut in range(CUTS + 1):
            solution = self._solved(size, hessian, gradient, equality, inequality, lower, upper,
                                    low, high)
            if solution is None:
                return None, None
            after = deviation + dt * (rate @ solution)
            reach = float(np.linalg.norm(after))
            if reach <= limit * (1.0 + 1e-6):
                break
            if cut == CUTS:
                # still outside the ball: time scaling, which keeps the deviation as it is
                return None, None
            # a plane of the ball's at the answer's deviation: the norm's bound, linearly
            direction = after / reach
            inequality[5 + cut] = direction @ rate
            upper[5 + cut] = (limit - float(direction @ deviation)) / dt + SLACK
        # within the solver's accuracy of its bounds, and exactly within them: a joint held at
        # its stop answered -1e-9 rad/s past it, and the stops' common factor for that, 0,
        # stood the whole arm still there for good
        rates = np.clip(solution[:count], low[:count], high[:count])
        return float(min(1.0, max(0.0, solution[count]))), rates

    def _solved(self, size, hessian, gradient, equality, inequality, lower, upper, low, high):
        from proxsuite import proxqp
        problem = (hessian, gradient, equality, NO_OFFSET, inequality, lower, upper, low, high)
        if self._qp is not None and self._qp.model.dim == size:
            # warm: last step's answer and preconditioner, a few iterations
            self._qp.update(*problem, update_preconditioner=False)
            self._qp.solve()
            if self._qp.results.info.status == proxqp.QPSolverOutput.PROXQP_SOLVED:
                return np.array(self._qp.results.x)
        # cold: a new solver for this problem (once in a few hundred steps of a passage)
        self._qp = proxqp.dense.QP(size, 3, inequality.shape[0], True)
        self._qp.settings.eps_abs = SOLVER_ACCURACY
        self._qp.settings.verbose = False
        self._qp.settings.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        self._qp.init(*problem)
        self._qp.solve()
        solution = np.array(self._qp.results.x)
        if (self._qp.results.info.status != proxqp.QPSolverOutput.PROXQP_SOLVED
                or not np.all(np.isfinite(solution))):
            self.failures += 1
            self._qp = None
            return None
        return solution


class LendsTolerance:
    """
    A redundant policy (``pinv``, ``nullspace``) with the orientation tolerance, where one is set.

    On an arm, with ``orientation_tolerance`` above 0, the policy's own rates
    (its choice in the null space, before the limits) go through
    :meth:`TolerancePolicy.tolerant_step`: they are the answer wherever the
    tool is on its orientation and they make the task's rates within the
    limits; where they would be slowed down, the tolerance's QP lets the tool
    lag instead, leaning to them (with free axes, in the rotations the task
    constrains).  A policy using this gives its rates by :meth:`wanted_rates`.
    """

    def rates_for(self, joints: Vector, task_rates: Vector, dt: float) -> PolicyStep:
        """
        Return the policy's own rates, limited, or through the tolerance where one is set.

        :param joints: measured joints (rad)
        :param task_rates: the command
        :param dt: control period (s)
        :returns: a :class:`PolicyStep`
        """
        bounds = self.position_bounds(joints, dt)
        wanted = self.wanted_rates(joints, task_rates, dt, bounds)
        lent = self._lent_tolerance()
        if lent is None or self.solver.stopped:
            return self.limited(wanted, dt, bounds, joints, task_rates)
        return lent.tolerant_step(joints, task_rates, dt, bounds,
                                  np.asarray(wanted, dtype=float))

    def wanted_rates(self, joints: Vector, task_rates: Vector, dt: float,
                     bounds: Bounds) -> np.ndarray:
        """Return the policy's own joint rates for the command, before the limits."""
        raise NotImplementedError

    def _lent_tolerance(self) -> Optional[TolerancePolicy]:
        settings = self.settings
        chain = self.chain
        if settings.orientation_tolerance <= 0.0 or getattr(chain, 'kind', 'wrist') != 'arm':
            self.__dict__.pop('_lent', None)
            return None
        lent = self.__dict__.get('_lent')
        if lent is None:
            lent = self._lent = TolerancePolicy(settings)
        elif lent.settings is not settings:
            lent.settings = settings
        # the one set of limits and solver: the acceleration limit's last rates, the escape
        lent.limits, lent.solver = self.limits, self.solver
        return lent

    def reset(self) -> None:
        """Start again from rest, the tolerance's commanded orientation forgotten too."""
        super().reset()
        if self.__dict__.get('_lent') is not None:
            self._lent.reset()


def rotation_about_vector(vector: np.ndarray) -> np.ndarray:
    """
    Return the rotation by a rotation vector (axis times angle).

    :param vector: (3,) rad
    :returns: 3 x 3 rotation matrix
    """
    x, y, z = (float(component) for component in vector)
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-15:
        return np.eye(3)
    # Rodrigues, I + sin(a) K + (1 - cos(a)) K^2 with K^2 = k k^T - I, written out: a step's
    # turn of the commanded orientation, once a step
    x, y, z = x / angle, y / angle, z / angle
    sine, versine = math.sin(angle), 1.0 - math.cos(angle)
    return np.array([
        [1.0 - versine * (y * y + z * z), versine * x * y - sine * z, versine * x * z + sine * y],
        [versine * x * y + sine * z, 1.0 - versine * (x * x + z * z), versine * y * z - sine * x],
        [versine * x * z - sine * y, versine * y * z + sine * x, 1.0 - versine * (x * x + y * y)]])
