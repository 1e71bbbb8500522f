"""Property tests of the arm policies out of singular starts (hypothesis): hostile jogs."""

from hypothesis import given, settings, strategies as st
import numpy as np

from wrist_singularity.core.policies import make_policy
from wrist_singularity.core.policies.settings import arm_settings

STARTS = {
    # straight up: three singular values 0 at once, the elbow straight and four axes in line
    'iiwa14': (0.0,) * 7,
    # the wrist singularity
    'ur5e': (0.3, -1.3, 1.6, -1.9, 0.0, 0.4),
}
RULES = [('iiwa14', 'scaled', 0.0), ('iiwa14', 'nullspace', 0.0), ('iiwa14', 'nullspace', 0.05),
         ('ur5e', 'scaled', 0.0), ('ur5e', 'tolerance', 0.05)]
COMPONENT = st.floats(-0.2, 0.2, allow_nan=False)
JOG = st.tuples(st.tuples(*[COMPONENT] * 6), st.integers(1, 40), st.booleans())
DT = 0.005


@settings(deadline=None, max_examples=40)
@given(rule=st.sampled_from(RULES), jogs=st.lists(JOG, min_size=1, max_size=5))
def test_jogs_from_a_singular_start_stay_finite_within_the_limits_and_stop_when_told(
        arms, rule, jogs):
    robot, policy, tolerance = rule
    arm = arms[robot]
    stepping = make_policy(policy, arm_settings(arm, orientation_tolerance=tolerance))
    caps = np.asarray(stepping.limits.caps)
    joints = np.array(STARTS[robot], dtype=float)
    band = stepping.settings.singular_band
    for twist, steps, still in jogs:
        command = np.zeros(6) if still else np.array(twist)
        for _ in range(steps):
            step = stepping.step(joints, arm.task_rates(joints, command), DT)
            rates = np.asarray(step.joint_rates, dtype=float)
            assert np.all(np.isfinite(rates))
            assert np.all(np.abs(rates) <= caps * (1.0 + 1e-9))
            if not command.any():
                assert not rates.any()
            # the escape's leaving the set ends with the band, or earlier
            if arm.margin(joints) >= band:
                assert not stepping.solver.escape.leaving
            joints = joints + DT * rates
