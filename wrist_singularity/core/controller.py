"""
The controller's decisions, without ROS: which states are stepped on, with which command.

The controller node converts messages and runs timers; everything it decides
is made here, so it can be run and tested without rclpy.  Times are integer
nanoseconds on two clocks (:mod:`~wrist_singularity.core.timing`): the
monotonic clock of the process, on which every watchdog runs, and the node's
clock, which the stamps are on.  Nothing moves without fresh inputs:

* task rates older than ``command_timeout`` count as zero
  (:class:`~wrist_singularity.core.hand_input.HandInput`);
* states are judged by their stamps, paced and measured
  (:class:`~wrist_singularity.core.timing.StateSteps`); with none taken for
  ``state_timeout`` the controller commands zero until they return;
* while an input has more than one publisher (:attr:`Controller.blocked`),
  or while paused, every state is answered with zero rates;
* a jump of the node's clock backwards forgets every input.

What to log comes back as :class:`~wrist_singularity.core.monitor.LogLine`
values; a line with a ``kind`` is one of many alike, which the node throttles.
"""

import dataclasses
from typing import List, NamedTuple, Optional, Tuple

from wrist_singularity.core.geometry import all_finite, Vector
from wrist_singularity.core.hand_input import HandInput, Taken
from wrist_singularity.core.monitor import ControlMonitor, LogLine, Report
from wrist_singularity.core.policies import make_policy, PolicySettings, switch_policy
from wrist_singularity.core.timing import RateWatch, StateSteps

SETTINGS = tuple(field.name for field in dataclasses.fields(PolicySettings)
                 if field.name != 'chain')
"""The tunables that are :class:`~wrist_singularity.core.policies.PolicySettings` fields."""


class Answer(NamedTuple):
    """
    What to do with one state.

    :param stamp_ns: the stamp of the command to publish, or None to publish nothing
    :param rates: the joint rates to command (rad/s), or None
    :param lines: what to log
    """

    stamp_ns: Optional[int]
    rates: Optional[Tuple[float, ...]]
    lines: List[LogLine]


class Controller:
    """
    A policy stepped on fresh states with a fresh command, and what it reports.

    :param settings: the policy's settings, its chain included
    :param policy: the policy's name
    :param command: the task-rate command in force, its frame, units and freshness
    :param steps: the states' freshness and the steps taken on them
    :param paused: start paused: zero rates until :meth:`pause` is called with False
    """

    def __init__(self, settings: PolicySettings, policy: str, command: HandInput,
                 steps: StateSteps, paused: bool = False):
        self.settings = settings
        self.policy = make_policy(policy, settings)
        self.command = command
        self.steps = steps
        self.paused = paused
        self.blocked: Optional[str] = None
        """Why the inputs cannot be trusted (more than one publisher on one), or None."""
        self.states_lost = False
        self.monitor = ControlMonitor(wrist=settings.chain)
        self._state_rate = RateWatch(steps.pacer.rate)
        self._command_was_stale = True

    @property
    def still(self) -> Tuple[float, ...]:
        """Return the joint rates of a robot at rest."""
        return self.policy.limits.still

    def take_command(self, rates: Vector, frame: str, monotonic_ns: int, node_ns: int,
                     stamp_ns: Optional[int] = None) -> List[LogLine]:
        """
        Take a task-rate command that has just arrived.

        :param rates: its components, finite
        :param frame: the frame it is given in (``hand_input.HAND`` or ``BASE``)
        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :param stamp_ns: its stamp on the node's clock, or None if unstamped
        :returns: what to log
        """
        taken: Taken = self.command.take(rates, frame, monotonic_ns, node_ns, stamp_ns)
        return [LogLine('warning', taken.problem, 'command stamp')] if taken.problem else []

    def take_state(self, joints: Vector, stamp_ns: int, monotonic_ns: int,
                   node_ns: int) -> Answer:
        """
        Take a state that has just arrived, and say what to command.

        :param joints: the measured joints (rad)
        :param stamp_ns: the state's stamp
        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :returns: an :class:`Answer`: the command stamped with the state's time (the
            time it arrived, for a zero stamp), or nothing when no step is due
        """
        time_ns, dt, problem = self.steps.take(stamp_ns, monotonic_ns, node_ns)
        lines = [LogLine('warning', problem, 'state stamp')] if problem else []
        if time_ns is None:
            return Answer(None, None, lines)
        if self.states_lost:
            self.states_lost = False
            lines.append(LogLine('info', 'joint_states received again: controlling'))
        if self.blocked or self.paused:
            return Answer(time_ns, self.hold_still(), lines)
        if dt is None:
            return Answer(None, None, lines)
        task_rates = self.command.current(joints, monotonic_ns, node_ns)
        if (task_rates is None) != self._command_was_stale:
            lines += self._command_changed(task_rates is None)
        if task_rates is None:
            task_rates = self.command.none
        step = self.policy.step(joints, task_rates, dt)
        rates = step.joint_rates
        if not all_finite(rates):
            lines.append(LogLine('error', f'policy {self.policy.name} gave {list(rates)[:8]}; '
                                          'commanding zero', 'non-finite'))
            rates = self.still
            self.policy.reset()
        # recorded step by step: a batch of them in one step made that step late at 1 kHz
        lines += self._record(joints, rates, step, task_rates, dt)
        return Answer(time_ns, rates, lines)

    def _record(self, joints, rates, step, task_rates, dt):
        interval_ns = self.steps.interval_ns
        lines = []
        if interval_ns is not None:
            warning = self._state_rate.interval(interval_ns * 1e-9)
            if warning:
                lines.append(LogLine('warning', f'joint_states: {warning}', 'state rate'))
        return lines + self.monitor.record(joints, rates, step, task_rates, dt)

    def _command_changed(self, stale):
        self._command_was_stale = stale
        if stale and any(self.command.rates):
            return [LogLine('warning', f'no hand_rates for {self.command.timeout} s: '
                                       'commanding zero')]
        if not stale:
            return [LogLine('info', 'hand_rates received: following them')]
        return []

    def hold_still(self) -> Tuple[float, ...]:
        """
        Stand still: the policy starts again from rest, and the next step is a first step.

        No limit then ramps back to the old rates, and the time held still is no step length.

        :returns: the zero rates to command
        """
        self.policy.reset()
        self.steps.restart()
        return self.still

    def check_states(self, monotonic_ns: int, node_ns: int) -> Tuple[bool, List[LogLine]]:
        """
        Say whether the states are lost, so zero must be commanded.

        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :returns: ``(hold still, what to log)``; states never received are not lost
        """
        if not self.steps.ever and not self.states_lost:
            return False, []
        if self.steps.fresh(monotonic_ns, node_ns):
            return False, []
        lines = []
        if not self.states_lost:
            self.states_lost = True
            lines.append(LogLine('warning', f'no joint_states for {self.steps.timeout} s: '
                                            'commanding zero'))
        self.hold_still()
        return True, lines

    def pause(self, paused: bool) -> Tuple[bool, str]:
        """
        Pause (command zero) or run again (follow commands sent from now on, from rest).

        :param paused: True to pause
        :returns: ``(changed, sentence)``; when it pauses, command :meth:`hold_still`'s rates
        """
        if paused == self.paused:
            return False, 'already paused' if paused else 'already running'
        self.paused = paused
        self.command.forget()
        if paused:
            self.hold_still()
            return True, 'paused: commanding zero'
        return True, 'running: following hand_rates sent from now on'

    def publishers_changed(self, before: Optional[str], problem: Optional[str]) -> List[LogLine]:
        """
        Take note that the inputs' publishers changed.

        :param before: the problem before, or None
        :param problem: the problem now (more than one publisher on an input), or None
        :returns: what to log
        """
        self.blocked = problem
        if problem:
            return [LogLine('error', f'{problem}: commanding zero until one is left')]
        if before:
            # the command in force may be the one that left: only those sent from now on move
            self.command.forget()
            return [LogLine('info', 'one publisher per input again: following hand_rates sent '
                                    'from now on')]
        return []

    def forget_inputs(self) -> None:
        """Forget the command and the states (after a clock jump): wait for fresh ones."""
        self.command.forget()
        self.steps.forget()
        self.policy.reset()

    def update(self, changed: dict) -> List[LogLine]:
        """
        Apply parameters that changed while running (already checked).

        :param changed: parameter name to its new value; names this class does
            not use are ignored
        :returns: what to log
        """
        lines = []
        tunables = {name: changed[name] for name in SETTINGS if name in changed}
        if tunables:
            self.settings = dataclasses.replace(self.settings, **tunables)
            self.policy.settings = self.settings
        if 'policy' in changed and changed['policy'] != self.policy.name:
            self.policy = switch_policy(self.policy, changed['policy'], self.settings)
            self.monitor.restart()
            lines.append(LogLine('info', f"policy is now '{self.policy.name}'"))
        if 'control_rate' in changed:
            self.steps.pacer.set_rate(changed['control_rate'])
            self._state_rate = RateWatch(changed['control_rate'])
        if 'command_timeout' in changed:
            self.command.timeout = changed['command_timeout']
        if 'hand_rate_deadband' in changed:
            self.command.deadband = changed['hand_rate_deadband']
        if 'unitless_scale' in changed:
            self.command.unitless_scale = changed['unitless_scale']
        return lines

    def report(self) -> Report:
        """
        Return the report since the last period began (``monitor.start_period`` begins one).

        :returns: the :class:`~wrist_singularity.core.monitor.Report`
        """
        lost = None
        if self.blocked:
            lost = f'{self.blocked}: commanding zero'
        elif self.states_lost:
            lost = f'no joint states for {self.steps.timeout} s: commanding zero'
        return self.monitor.report(self.policy.name, self.policy.rate_limits, lost, self.paused)


def state_age(state_timeout: float, control_rate: float, periods: int) -> float:
    """
    Return the oldest state the controller steps on.

    A state older than a few control periods (one that waited in a queue
    while the controller was stalled) would command the robot from where it
    no longer is.

    :param state_timeout: the states' timeout (s)
    :param control_rate: the highest rate of control steps (Hz)
    :param periods: how many control periods a state may be old
    :returns: seconds
    """
    return min(state_timeout, periods / control_rate)
