"""
The paper's set-up, written once: its wrist, test path, rates and sampling period.

Jeon, Park, Oh and Yeom, section 4 (``docs/paper.md``).  Units: rad, rad/s
and s; lengths in the probe's unit, which the paper does not name.  The
joints are ``(psi, theta, phi, alpha)`` as in ``docs/conventions.md``.
"""

import math

MAX_JOINT_RATE = math.radians(60.0)
"""The largest joint rate the actuators allow, for time scaling: 60 deg/s."""

HAND_RATE = math.radians(30.0)
"""The commanded hand rate along the path: 30 deg/s."""

PERIOD = 1.0 / 30.0
"""The sampling period h (s)."""

PROBE_LENGTH = 6.0
"""Distance of the probe tip from the wrist centre, along the hand's x axis."""

WAYPOINTS = ((0.0, 6.0, 0.0), (0.0, 0.0, -6.0), (6.0, 0.0, 0.0))
"""The tip path in the forearm frame; theta reaches 90 deg at the second waypoint."""

MIRRORED_WAYPOINTS = ((0.0, 6.0, 0.0), (0.0, 0.0, 6.0), (6.0, 0.0, 0.0))
"""The same path mirrored towards theta = -90 deg (not in the paper; a check of symmetry)."""

START = (math.radians(90.0), 0.0, 0.0, 0.0)
"""The start: psi = 90 deg, theta = phi = alpha = 0, tip at (0, 6, 0)."""
