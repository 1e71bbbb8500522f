"""The line of exact solutions: its band within bounds, and its point of least peak."""

import numpy as np
import pytest

from wrist_singularity.core.policies.limits import peak_ratio
from wrist_singularity.core.policies.solution_line import (band, least_peak, on_line,
                                                           SolutionLine)

CAPS = (1.48, 1.48, 1.74, 1.31, 2.27, 2.36, 2.36)
"""An iiwa's rate limits (rad/s)."""


def random_lines(count, seed=3):
    """Yield lines of 7 joints, some with joints that do not move along the null direction."""
    rng = np.random.default_rng(seed)
    for index in range(count):
        particular, null = rng.normal(size=7), rng.normal(size=7)
        if index % 3 == 0:
            null[rng.integers(7)] = 0.0  # a joint the null motion leaves still: a flat bottom
        if index % 5 == 0:
            particular[rng.integers(7)] = 0.0
        yield SolutionLine(particular, null / np.linalg.norm(null), 0.1)


def peak_on_a_grid(line, caps):
    """Return the least largest ratio to the limits, searched on a fine grid of c and refined."""
    starts = np.asarray(line.particular) / np.asarray(caps)
    alongs = np.asarray(line.null) / np.asarray(caps)
    grid = np.linspace(-20.0, 20.0, 40001)
    peaks = np.max(np.abs(starts[None, :] + grid[:, None] * alongs[None, :]), axis=1)
    best = grid[int(np.argmin(peaks))]
    fine = np.linspace(best - 1e-3, best + 1e-3, 2001)
    return float(np.min(np.max(np.abs(starts[None, :] + fine[:, None] * alongs[None, :]),
                               axis=1)))


@pytest.mark.parametrize('line', list(random_lines(40)), ids=lambda line: '')
def test_the_least_peak_is_the_lowest_largest_ratio_on_the_line(line):
    c = least_peak(line, CAPS)
    peak = peak_ratio(on_line(line, c), CAPS)
    # no point of the line has a lower largest ratio, to the grid's resolution
    assert peak == pytest.approx(peak_on_a_grid(line, CAPS), rel=1e-6, abs=1e-9)
    assert peak <= peak_ratio(line.particular, CAPS) + 1e-12


def test_where_the_bottom_is_flat_the_least_peak_is_its_first_candidate_zero():
    # a joint that does not move along the line holds the peak: every c near 0 is as good, and
    # the least peak keeps the particular solution (c = 0) rather than a point along the line
    line = SolutionLine(np.array([0.1, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]),
                        np.array([0.6, 0.0, 0.8, 0.0, 0.0, 0.0, 0.0]), 0.0)
    assert least_peak(line, CAPS) == 0.0


def test_the_band_is_where_every_rate_is_within_its_bounds():
    line = SolutionLine(np.array([0.5, -0.2]), np.array([0.6, 0.8]), 0.1)
    low, high = band(line, [-1.0, -1.0], [1.0, 1.0])
    # joint 1: (-1 - 0.5) / 0.6 = -2.5 to (1 - 0.5) / 0.6 = 0.8333; joint 2: -1 to 1.5
    assert (low, high) == pytest.approx((-1.0, 0.5 / 0.6))
    for c in (low, high):
        assert np.all(np.abs(on_line(line, c)) <= 1.0 + 1e-12)
    # a joint outside its bounds that the line does not move: no point within them
    assert band(SolutionLine(np.array([2.0, 0.0]), np.array([0.0, 1.0]), 0.1),
                [-1.0, -1.0], [1.0, 1.0]) is None
