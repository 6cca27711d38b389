"""Tests of the libfranka-style rate limiter: the limits it keeps, what it leaves alone, and
the position limit it does not know."""

import numpy as np
import pytest

from controllers.jerk.rate_limiter import limit_rate, passed_unchanged, velocity_margin_limits
from controllers.panda import panda_limits

LIMITS = panda_limits()
DT = 1e-3


def test_any_command_sequence_keeps_jerk_acceleration_and_velocity():
    rng = np.random.default_rng(7)
    dq, a_prev = np.zeros(7), np.zeros(7)
    jerk_step = LIMITS.dddq_max * DT
    for k in range(3000):
        # Wild commands: far beyond every limit, switching sign in bursts.
        desired = rng.choice([-1.0, 1.0]) * rng.uniform(0, 100, 7) * (1 if k % 400 < 200 else -1)
        a = limit_rate(desired, dq, a_prev, LIMITS, DT)
        assert np.all(np.abs(a - a_prev) <= jerk_step * (1 + 1e-12)), k
        assert np.all(a <= LIMITS.ddq_max) and np.all(a >= LIMITS.ddq_min), k
        dq = dq + a * DT
        assert np.all(np.abs(dq) <= LIMITS.dq_max * (1 + 1e-12)), k
        a_prev = a


def test_a_command_inside_the_pass_through_interval_is_unchanged():
    rng = np.random.default_rng(3)
    dq = rng.uniform(-LIMITS.dq_max, LIMITS.dq_max)
    a_prev = rng.uniform(*velocity_margin_limits(dq, LIMITS))
    lb, ub = passed_unchanged(dq, a_prev, LIMITS, DT)
    assert np.all(lb <= ub)
    inside = lb + rng.uniform(0, 1, 7) * (ub - lb)
    np.testing.assert_array_equal(limit_rate(inside, dq, a_prev, LIMITS, DT), inside)
    outside = ub + 1.0
    assert np.all(limit_rate(outside, dq, a_prev, LIMITS, DT) <= ub)


def test_the_acceleration_limit_shrinks_linearly_with_the_velocity_margin():
    dq = LIMITS.dq_max - 1e-3
    a_lo, a_hi = velocity_margin_limits(dq, LIMITS)
    np.testing.assert_allclose(a_hi, LIMITS.dddq_max / LIMITS.ddq_max * 1e-3, rtol=1e-9)
    np.testing.assert_array_equal(a_lo, LIMITS.ddq_min)


def test_no_position_term_it_drives_into_the_limit():
    q, dq, a_prev = LIMITS.q_max[0] - 0.01, 1.0, 0.0
    for _ in range(100):
        a = limit_rate(np.full(7, 15.0), np.full(7, dq), np.full(7, a_prev), LIMITS, DT)[0]
        q, dq, a_prev = q + dq * DT + 0.5 * a * DT * DT, dq + a * DT, a
    assert q > LIMITS.q_max[0] + 0.05


def test_limits_without_a_jerk_limit_are_refused():
    from core import JointLimits

    with pytest.raises(ValueError, match="no finite jerk limit"):
        limit_rate(0.0, 0.0, 0.0, JointLimits(-1.0, 1.0, 1.0, 10.0), DT)
