"""
The controller's singularity status, with hysteresis so it does not chatter.

Conventions: the margin is ``|cos(theta)|`` (1 far from the singularity,
0 at theta = +-90 deg); times in s.  Three levels, each entered below one
threshold and left above a higher one:

* ``ok``: clear of the singularity;
* ``approaching``: margin under 0.25 (theta beyond 75.5 deg), left above 0.30;
* ``at singularity``: margin under 0.05 (theta beyond 87.1 deg), left above 0.08.

It also keeps the time lost to time scaling (the integral of ``1 - scale``,
the delay against the nominal path) and the joint that last set the scale.
"""

from dataclasses import dataclass, field
from typing import Optional

OK, APPROACHING, AT_SINGULARITY = 'ok', 'approaching', 'at singularity'
"""The three levels, in order."""

THRESHOLDS = {APPROACHING: (0.25, 0.30), AT_SINGULARITY: (0.05, 0.08)}
"""Level to ``(enter below, leave above)`` margins."""


@dataclass
class SingularityStatus:
    """
    Level with hysteresis, accumulated delay and the limiting joint.

    :param level: the current level
    :param delay: time lost to scaling so far (s)
    :param limiting_joint: the joint whose rate set the last scale < 1, or ''
    :param thresholds: the margins each level is entered below and left above
    """

    level: str = OK
    delay: float = 0.0
    limiting_joint: str = ''
    thresholds: dict = field(default_factory=lambda: dict(THRESHOLDS))
    """Level to ``(enter below, leave above)`` margins: :data:`THRESHOLDS` on a wrist, the
    chain's own on an arm (whose margin is a singular value)."""

    def update(self, margin: float, scale: float, dt: float,
               peak_joint: str) -> Optional[str]:
        """
        Take one control step into account.

        :param margin: ``|cos(theta)|`` now
        :param scale: the policy's hand-rate scale this step
        :param dt: the step's length (s)
        :param peak_joint: name of the joint with the largest rate this step
        :returns: the new level if it changed, else None
        """
        self.delay += (1.0 - scale) * dt
        if scale < 1.0:
            self.limiting_joint = peak_joint
        previous = self.level
        if self.level == AT_SINGULARITY:
            if margin > self.thresholds[AT_SINGULARITY][1]:
                self.level = APPROACHING
        if self.level == APPROACHING:
            if margin < self.thresholds[AT_SINGULARITY][0]:
                self.level = AT_SINGULARITY
            elif margin > self.thresholds[APPROACHING][1]:
                self.level = OK
        if self.level == OK and margin < self.thresholds[APPROACHING][0]:
            self.level = AT_SINGULARITY if margin < self.thresholds[AT_SINGULARITY][0] \
                else APPROACHING
        return self.level if self.level != previous else None
