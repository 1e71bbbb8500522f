"""
Pacing of event-driven steps by message time stamps.

The controller steps once per joint state and the command node once per tip
pose, but never faster than their own rate parameter.  A :class:`Pacer`
decides, from the stamps of the incoming messages (so simulated time and bag
replay behave as live runs do), which events to act on.  Times in seconds.
"""


class Pacer:
    """
    Act on events at most ``rate`` times per second, on average exactly so.

    An event up to half a period early still counts as on time, so a source
    at the same nominal rate with jitter (a wall-clock timer at 1 kHz jitters
    by a good part of its period) is never thinned out.  The due time still
    advances by one period per event taken, so over any stretch no more than
    ``rate`` events per second are taken, however fast the source.  Time
    going backwards (a restarted clock or a replayed bag) starts the pacing
    again.

    :param rate: the highest rate of steps (Hz), positive
    """

    EARLY_FRACTION = 0.5
    """Share of a period an event may come early and still be taken."""

    def __init__(self, rate: float):
        self.period = 1.0 / rate
        self._next_due = None
        self._last_time = None

    @property
    def rate(self) -> float:
        """Return the highest rate of steps (Hz)."""
        return 1.0 / self.period

    def set_rate(self, rate: float) -> None:
        """
        Change the rate from the next step on.

        :param rate: the highest rate of steps (Hz), positive
        """
        self.period = 1.0 / rate
        self.restart()

    def restart(self) -> None:
        """Pace afresh: the next event is taken, and the period counts from it."""
        self._next_due = None

    def due(self, time: float) -> bool:
        """
        Say whether the event at ``time`` should be acted on, and book it.

        :param time: the event's time stamp (s)
        :returns: True to act on it
        """
        restarted = self._last_time is not None and time < self._last_time
        self._last_time = time
        if self._next_due is None or restarted:
            self._next_due = time + self.period
            return True
        if time < self._next_due - self.EARLY_FRACTION * self.period:
            return False
        if time - self._next_due > self.period:
            self._next_due = time + self.period
        else:
            self._next_due += self.period
        return True
