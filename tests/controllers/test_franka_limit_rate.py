"""Tests of the re-implementation of libfranka's ``limitRate`` for joint velocities, against
its documented properties on hand-built cases, and of the velocity-envelope metric."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from controllers.franka_limits import FR3_ENVELOPE, fr3_limits
from controllers.jerk.metrics import envelope_violation
from controllers.jerk.rate_limiter import limit_rate_velocity, passed_unchanged_velocity
from controllers.registry import jerk_method

LIMITS = fr3_limits()  # ddq_max 10, dddq_max 5000: J / A = 500 [1/s], J dt = 5 rad/s^2
DT = 1e-3
WIDE = (np.full(7, -2.0), np.full(7, 2.0))  # velocity limits far from the velocities used


def limited(commanded, v_last, a_last, lower=WIDE[0], upper=WIDE[1]):
    full = [np.broadcast_to(np.asarray(x, dtype=float), (7,)) for x in (commanded, v_last, a_last)]
    return limit_rate_velocity(*full, lower, upper, LIMITS, DT)


def test_the_jerk_is_limited_relative_to_the_last_commanded_acceleration():
    # From rest, a velocity step of 1 rad/s asks for 1000 rad/s^2: the acceleration may move
    # by J dt = 5 rad/s^2 only, so the velocity moves by 5 rad/s^2 * 1 ms.
    np.testing.assert_allclose(limited(1.0, 0.0, 0.0), 0.005, rtol=1e-12)
    np.testing.assert_allclose(limited(-1.0, 0.0, 0.0), -0.005, rtol=1e-12)
    # after 3 rad/s^2, the acceleration may reach 8
    np.testing.assert_allclose(limited(1.0, 0.0, 3.0), 0.008, rtol=1e-12)


def test_the_acceleration_is_capped_at_its_limit():
    # after 9 rad/s^2 the jerk allows 14; the acceleration limit 10 wins
    np.testing.assert_allclose(limited(1.0, 0.0, 9.0), 0.010, rtol=1e-12)


def test_the_acceleration_shrinks_with_the_margin_to_the_velocity_limit():
    # 4 mrad/s below the upper limit: the safe acceleration is (J / A) 0.004 = 2 rad/s^2
    upper = np.full(7, 0.5)
    np.testing.assert_allclose(limited(1.0, 0.496, 0.0, upper=upper), 0.496 + 0.002, rtol=1e-12)
    # the same below the lower limit's margin, mirrored
    lower = np.full(7, -0.5)
    np.testing.assert_allclose(limited(-1.0, -0.496, 0.0, lower=lower), -0.498, rtol=1e-12)


def test_above_the_upper_limit_it_brakes_and_the_lower_safe_limit_wins():
    upper = np.full(7, 0.5)
    # 10 mrad/s above: safe max (J / A)(-0.01) = -5 rad/s^2, within the jerk window of 0
    np.testing.assert_allclose(limited(0.51, 0.51, 0.0, upper=upper), 0.505, rtol=1e-12)
    # 50 mrad/s above: safe max -25 lies below safe min -10 (the acceleration limit), and
    # the lower one wins: -10 rad/s^2 after 0, a jump of 10 rad/s^2 beyond the jerk window
    v = limited(0.55, 0.55, 0.0, upper=upper)
    np.testing.assert_allclose(v, 0.55 - 0.010, rtol=1e-12)
    assert np.all(np.abs((v - 0.55) / DT - 0.0) > LIMITS.dddq_max * DT)


def test_a_command_inside_the_pass_through_interval_is_unchanged():
    rng = np.random.default_rng(11)
    v_last = rng.uniform(-0.4, 0.4, 7)
    a_last = rng.uniform(-4.0, 4.0, 7)
    lb, ub = passed_unchanged_velocity(v_last, a_last, *WIDE, LIMITS, DT)
    assert np.all(lb < ub)
    a = lb + rng.uniform(0.0, 1.0, 7) * (ub - lb)
    np.testing.assert_allclose(limited(v_last + a * DT, v_last, a_last), v_last + a * DT)


def test_the_velocity_limits_are_the_envelope_at_the_last_commanded_position():
    method = jerk_method("franka_limit_rate", LIMITS, DT)
    q = np.array(FR3_ENVELOPE.q_upper) - 0.2
    lower, upper = method.velocity_limits(q)
    # joint 2: min(V, -offset + sqrt(2 decel 0.2)) - margin, by hand
    expected = min(2.62, -0.20 + math.sqrt(2 * 2.585 * 0.2)) - 1e-3
    assert upper[1] == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(0.81586, abs=1e-5)
    # 0.2 rad from the upper limit the lower limit is -V + margin
    np.testing.assert_allclose(lower, -np.array(FR3_ENVELOPE.v_max) + 1e-3)


def test_pushed_toward_a_limit_it_keeps_the_limit_of_the_last_position_not_the_next():
    # J dt / A = 0.5 <= 1: from v <= upper(q), v_next <= v + (J dt / A)(upper(q) - v) <=
    # upper(q), whatever is commanded; above upper(q) it brakes. upper falls as q advances,
    # so the velocity can exceed the limit at the next position.
    method = jerk_method("franka_limit_rate", LIMITS, DT)
    q = np.array(FR3_ENVELOPE.q_upper) - 0.6
    dq, a_prev = np.zeros(7), np.zeros(7)
    envelope = LIMITS.velocity_envelope
    beyond_next = np.zeros(7, dtype=bool)
    for _ in range(1500):
        a = method.command(q, dq, a_prev, q, np.full(7, 1e3))
        _, upper = method.velocity_limits(q)
        within = dq <= upper
        assert np.all((dq + a * DT <= upper + 1e-12)[within])
        assert np.all(a[~within] < 0.0)
        q, dq, a_prev = q + dq * DT + 0.5 * a * DT * DT, dq + a * DT, a
        beyond_next |= dq > envelope.upper(q) + 1e-9
    assert beyond_next.all()


def test_the_envelope_violation_of_a_hand_built_trajectory():
    envelope = LIMITS.velocity_envelope
    middle = (np.array(FR3_ENVELOPE.q_upper) + np.array(FR3_ENVELOPE.q_lower)) / 2
    q, dq = np.tile(middle, (3, 1)), np.zeros((3, 7))
    q[:, 1] = [0.0, FR3_ENVELOPE.q_upper[1] - 0.2, FR3_ENVELOPE.q_upper[1] + 0.01]
    dq[:, 1] = [0.0, 1.0, 0.0]
    dq[:, 3] = [0.0, -2.0, -2.7]  # joint 4 in the middle: |dq| beyond V = 2.62 once
    excess = envelope_violation(SimpleNamespace(q=q, dq=dq), envelope)
    assert excess.shape == (2, 7)  # the samples after each command
    # 0.2 rad from the limit upper is 0.81586; beyond the limit it is -margin, rest violates it
    assert excess[0, 1] == pytest.approx(1.0 - 0.81586, abs=1e-5)
    assert excess[1, 1] == pytest.approx(1e-3, rel=1e-12)
    assert excess[1, 3] == pytest.approx(2.7 - (2.62 - 1e-3), rel=1e-12)
    assert np.count_nonzero(excess) == 3
