"""The singularity status: hysteresis, delay and the limiting joint."""

import math

import numpy as np
import pytest

from wrist_singularity.core.status import APPROACHING, AT_SINGULARITY, OK, SingularityStatus


def test_noise_around_a_threshold_does_not_chatter():
    status = SingularityStatus()
    rng = np.random.default_rng(3)
    changes = [status.update(0.25 + rng.uniform(-0.02, 0.02), 1.0, 0.01, 'psi')
               for _ in range(1000)]
    assert [c for c in changes if c] == [APPROACHING]


def test_levels_in_and_out():
    status = SingularityStatus()
    margins = [math.cos(math.radians(a)) for a in list(range(0, 91)) + list(range(90, -1, -1))]
    changes = [c for c in (status.update(m, 1.0, 0.01, 'psi') for m in margins) if c]
    assert changes == [APPROACHING, AT_SINGULARITY, APPROACHING, OK]


def test_jump_straight_to_the_singularity():
    status = SingularityStatus()
    assert status.update(0.0, 1.0, 0.01, 'psi') == AT_SINGULARITY


def test_delay_and_limiting_joint():
    status = SingularityStatus()
    status.update(0.5, 1.0, 0.1, 'theta')
    status.update(0.01, 0.25, 0.1, 'psi')
    status.update(0.01, 0.5, 0.1, 'phi')
    assert status.delay == pytest.approx(0.075 + 0.05)
    assert status.limiting_joint == 'phi'
    assert status.level == AT_SINGULARITY
    assert OK != status.level
