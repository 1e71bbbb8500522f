"""
Time on a wrist that must stop: fresh inputs, trustworthy stamps, measured steps.

Times are integer nanoseconds; durations and rates in s and Hz.  Two clocks:

* the **monotonic** clock of this process (``time.monotonic_ns``), which
  cannot freeze or jump: every watchdog runs on it, so a frozen simulated
  clock or an operator's ``use_sim_time`` cannot switch one off;
* the **node's** clock (wall or simulated time), which the stamps of the
  inputs are on: an input older than its timeout on either clock is stale.

A jump of the node's clock backwards (a simulated-time restart, a bag played
again) makes every input stale: the node forgets them and waits for new
ones.  What is done with each kind of joint-state stamp is
:meth:`StampCheck.judge`'s table.
"""

import math
from typing import Optional, Tuple

from wrist_singularity.core.pacing import Pacer

STAMP_TOLERANCE = 0.5
"""Seconds a stamp may lie ahead of the node's clock (another clock's jitter)."""


def whole_ns(seconds: float) -> int:
    """
    Return a time bound in whole nanoseconds, for comparing integer times against it.

    Rounded down, so that ``t <= whole_ns(s)`` and ``t > whole_ns(s)`` give, for
    an integer ``t``, what comparing ``t`` with ``s * 1e9`` gives.

    :param seconds: the bound (s)
    :returns: nanoseconds
    """
    return math.floor(seconds * 1e9)


TOLERANCE_NS = whole_ns(STAMP_TOLERANCE)
""":data:`STAMP_TOLERANCE` in nanoseconds."""

RATE_WARNING_RATIO = 2.0
"""An input rate off the configured one by more than this factor either way is warned of."""


class Freshness:
    """
    When an input last arrived, on both clocks, and whether it is still fresh.

    :param timeout: the age (s) beyond which the input is stale
    """

    def __init__(self, timeout: float):
        self.timeout = timeout
        self.forget()

    @property
    def timeout(self) -> float:
        """Return the age (s) beyond which the input is stale."""
        return self._timeout

    @timeout.setter
    def timeout(self, seconds: float) -> None:
        self._timeout = seconds
        self._timeout_ns = whole_ns(seconds)

    def forget(self) -> None:
        """Count the input as never received (after a clock jump, or a stop)."""
        self._monotonic_ns: Optional[int] = None
        self._node_ns: Optional[int] = None

    @property
    def ever(self) -> bool:
        """Say whether the input has arrived since the last :meth:`forget`."""
        return self._monotonic_ns is not None

    def arrived(self, monotonic_ns: int, node_ns: int) -> None:
        """
        Note that the input arrived now.

        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        """
        self._monotonic_ns, self._node_ns = monotonic_ns, node_ns

    def age(self, monotonic_ns: int, node_ns: int) -> float:
        """
        Return the input's age: the larger of its ages on the two clocks.

        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :returns: seconds; infinite when it never arrived or the node's clock went back
        """
        if self._monotonic_ns is None or node_ns < self._node_ns:
            return float('inf')
        return max(monotonic_ns - self._monotonic_ns, node_ns - self._node_ns) * 1e-9

    def remaining(self, monotonic_ns: int, node_ns: int) -> float:
        """
        Return how long the input stays fresh if no other arrives, both clocks running on.

        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :returns: seconds, 0 when stale, infinite when it never arrived
        """
        if self._monotonic_ns is None:
            return float('inf')
        return max(0.0, self._timeout - self.age(monotonic_ns, node_ns))

    def fresh(self, monotonic_ns: int, node_ns: int) -> bool:
        """
        Say whether the input is younger than the timeout on both clocks.

        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :returns: True when fresh
        """
        if self._monotonic_ns is None or node_ns < self._node_ns:
            return False
        # as age() <= timeout, in integers and with no call: this runs on every control step
        return (monotonic_ns - self._monotonic_ns <= self._timeout_ns
                and node_ns - self._node_ns <= self._timeout_ns)


class StampCheck:
    """
    Judge the stamps of a stream of inputs against the node's clock and each other.

    | stamp | done with it |
    |---|---|
    | zero (``ros2 topic pub``, some drivers) | taken, at the time it arrived; warned of |
    | more than ``STAMP_TOLERANCE`` ahead of the node's clock | dropped; warned of |
    | older than ``max_age`` on the node's clock | dropped as stale; warned of |
    | not after the last one taken (repeated, backwards) | dropped; warned of |
    | otherwise | taken, at its stamp |

    :param max_age: the oldest stamp taken (s)
    :param what: the input's name, for the sentences
    """

    def __init__(self, max_age: float, what: str):
        self.max_age = max_age
        self.what = what
        self.last_ns: Optional[int] = None

    @property
    def max_age(self) -> float:
        """Return the oldest stamp taken (s)."""
        return self._max_age

    @max_age.setter
    def max_age(self, seconds: float) -> None:
        self._max_age = seconds
        # judged in integer nanoseconds: no float arithmetic on each input
        self.max_age_ns = whole_ns(seconds)

    def forget(self) -> None:
        """Forget the last stamp (after a clock jump)."""
        self.last_ns = None

    def judge(self, stamp_ns: int, now_ns: int) -> Tuple[Optional[int], Optional[str]]:
        """
        Return what to do with an input stamped ``stamp_ns`` arriving at ``now_ns``.

        A plain pair, not a named one: building a named tuple is one more Python
        call on every control step.

        :param stamp_ns: the input's stamp
        :param now_ns: the node's clock now
        :returns: ``(time_ns, problem)``: the time to step on, or None to drop the
            input, and a sentence to warn with, or None for a good stamp; a taken
            time becomes the last one
        """
        problem = None
        if stamp_ns == 0:
            stamp_ns = now_ns
            problem = f'{self.what} stamped 0: stepping on the times they arrive'
        elif stamp_ns > now_ns + TOLERANCE_NS:
            return None, (f'{self.what} stamped {(stamp_ns - now_ns) * 1e-9:.3g} s ahead of '
                          "this node's clock: dropped")
        elif now_ns - stamp_ns > self.max_age_ns:
            return None, (f'{self.what} stamped {(now_ns - stamp_ns) * 1e-9:.3g} s ago, older '
                          f'than {self.max_age} s: dropped')
        if self.last_ns is not None and stamp_ns <= self.last_ns:
            return None, (f'{self.what} stamped {(self.last_ns - stamp_ns) * 1e-9:.3g} s '
                          'before the last one taken: dropped')
        self.last_ns = stamp_ns
        return stamp_ns, problem


class StateSteps(Freshness):
    """
    The freshness of a stream of stamped states, and the steps taken on them: one call a state.

    Each state's stamp is judged (:attr:`stamps`, :class:`StampCheck`'s table),
    its arrival noted (as :meth:`Freshness.arrived`), a step paced on the
    stamps (:attr:`pacer`), and the step's length measured as
    :func:`step_length` does, from the period to the timeout.  A stamp after
    the last one taken, not ahead of the clock and not too old, is taken here
    as ``judge`` would take it; any other goes to ``judge``.  On a control
    step every Python call counts (a few microseconds each after an idle
    wait), and this is one.

    :param max_age: the oldest stamp taken (s)
    :param timeout: the age (s) beyond which the states are stale; the longest step
    :param rate: the highest rate of steps (Hz)
    :param what: the input's name, for the sentences
    """

    def __init__(self, max_age: float, timeout: float, rate: float, what: str):
        self.stamps = StampCheck(max_age, what)
        self.pacer = Pacer(rate)
        self.last_step_ns: Optional[int] = None
        """The time of the last step, or None when the next one is a first step."""
        self.interval_ns: Optional[int] = None
        """The time from the step before to the last step, None after a first step."""
        super().__init__(timeout)

    def forget(self) -> None:
        """Forget every state (after a clock jump): the next is judged and paced afresh."""
        super().forget()
        self.stamps.forget()
        self.restart()
        self.pacer.restart()

    def restart(self) -> None:
        """Make the next step a first step (after standing still): no time between them."""
        self.last_step_ns = None

    def take(self, stamp_ns: int, monotonic_ns: int,
             node_ns: int) -> Tuple[Optional[int], Optional[float], Optional[str]]:
        """
        Take a state that has just arrived.

        :param stamp_ns: the state's stamp
        :param monotonic_ns: the monotonic clock now
        :param node_ns: the node's clock now
        :returns: ``(time_ns, dt, problem)``: the time the state is stepped on,
            or None to drop it; the length (s) of the step due on it, or None
            when none is due; a sentence to warn with, or None
        """
        stamps = self.stamps
        last = stamps.last_ns
        if (last is not None and 0 < stamp_ns and last < stamp_ns <= node_ns + TOLERANCE_NS
                and node_ns - stamp_ns <= stamps.max_age_ns):
            stamps.last_ns = time_ns = stamp_ns
            problem = None
        else:
            time_ns, problem = stamps.judge(stamp_ns, node_ns)
            if time_ns is None:
                return None, None, problem
        self._monotonic_ns, self._node_ns = monotonic_ns, node_ns
        pacer = self.pacer
        if not pacer.due(time_ns * 1e-9):
            return time_ns, None, problem
        previous, self.last_step_ns = self.last_step_ns, time_ns
        if previous is None:
            self.interval_ns = None
            return time_ns, pacer.period, problem
        self.interval_ns = time_ns - previous
        # step_length's bound, written out: a call fewer
        dt = self.interval_ns * 1e-9
        if dt < pacer.period:
            dt = pacer.period
        if dt > self._timeout:
            dt = self._timeout
        return time_ns, dt, problem


def step_length(stamp_ns: int, previous_ns: Optional[int], shortest: float,
                longest: float) -> float:
    """
    Return a control step's length: the time since the last step, bounded.

    :param stamp_ns: this step's time
    :param previous_ns: the last step's time, or None for the first step
    :param shortest: the shortest step (s); also the first step's length
    :param longest: the longest step (s)
    :returns: seconds in ``[shortest, longest]``
    """
    if previous_ns is None:
        return shortest
    return min(longest, max(shortest, (stamp_ns - previous_ns) * 1e-9))


class RateWatch:
    """
    The measured rate of an input, against the rate the node is configured for.

    :param expected: the configured rate (Hz)
    :param smoothing: weight of each new interval in the running mean, in ``(0, 1]``
    """

    def __init__(self, expected: float, smoothing: float = 0.1):
        self.expected = expected
        self.smoothing = smoothing
        self.mean_interval: Optional[float] = None

    def interval(self, seconds: float) -> Optional[str]:
        """
        Take one interval between inputs into account.

        :param seconds: the time since the last input
        :returns: a sentence when the measured rate is far from the expected one, else None
        """
        if self.mean_interval is None:
            self.mean_interval = seconds
        else:
            self.mean_interval += self.smoothing * (seconds - self.mean_interval)
        if self.mean_interval <= 0.0:
            return None
        measured = 1.0 / self.mean_interval
        ratio = measured / self.expected
        if ratio > RATE_WARNING_RATIO or ratio < 1.0 / RATE_WARNING_RATIO:
            return (f'inputs arrive at {measured:.3g} Hz but the node is configured for '
                    f'{self.expected:.3g} Hz: steps follow the measured times')
        return None


class StepGrid:
    """
    Stamps for steps taken on a timer: whole periods from the first step, always increasing.

    A timer that fires late and then catches up would stamp its steps unevenly,
    and a stamp rounded to the grid may lie up to half a period ahead of the
    clock; a step that follows at once must still be stamped after it, or its
    reader drops it as out of order.  The grid starts again when the clock
    goes back by more than a period (a clock set back).

    :param period: the step period (s)
    """

    def __init__(self, period: float):
        self._origin_ns: Optional[int] = None
        self._last_ns: Optional[int] = None
        self.set_period(period)

    def set_period(self, period: float) -> None:
        """
        Step at another period from now on: the grid starts again at the last stamp.

        :param period: the step period (s)
        """
        self.period_ns = round(period * 1e9)
        self._origin_ns = self._last_ns

    def stamp(self, now_ns: int) -> int:
        """
        Return the stamp of a step taken now.

        :param now_ns: the clock's time
        :returns: a time on the grid, later than the last stamp unless the clock went back
        """
        last = self._last_ns
        if last is None or now_ns < last - self.period_ns:
            self._origin_ns = self._last_ns = now_ns
            return now_ns
        whole = round((now_ns - self._origin_ns) / self.period_ns)
        stamp = max(self._origin_ns + whole * self.period_ns, last + self.period_ns)
        self._last_ns = stamp
        return stamp
