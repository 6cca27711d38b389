"""Tests of controllers.jerk.linear_plant, klimits' plant (the acceleration linear within a
step), against exact polynomial integration, klimits' own functions and dense sampling."""

from fractions import Fraction

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from controllers.jerk.linear_plant import (
    integrate_linear,
    linear_plant_metrics,
    position_extrema,
    simulate_linear,
    velocity_extrema,
)
from controllers.panda import panda_limits
from controllers.simulation import ControlStep

LIMITS = panda_limits()
DT = 1e-3


def exact_end(q, dq, a_0, a_1, dt):
    """The end of the step by integrating ``a(t) = a_0 + (a_1 - a_0) t / dt`` twice in
    rational arithmetic."""
    q, dq, a_0, a_1, dt = (Fraction(x) for x in (q, dq, a_0, a_1, dt))
    jerk = (a_1 - a_0) / dt
    v = dq + a_0 * dt + jerk * dt * dt / 2
    p = q + dq * dt + a_0 * dt * dt / 2 + jerk * dt**3 / 6
    return float(p), float(v)


def random_steps(seed, count=200):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, count)
    dq = rng.uniform(-2.0, 2.0, count)
    a_0 = rng.uniform(-15.0, 15.0, count)
    a_1 = a_0 + rng.uniform(-7.5, 7.5, count)
    return q, dq, a_0, a_1


def test_a_step_ends_where_the_linear_acceleration_integrates_to():
    q, dq, a_0, a_1 = random_steps(0)
    end_q, end_dq = integrate_linear(q, dq, a_0, a_1, DT)
    for k in range(q.size):
        p, v = exact_end(q[k], dq[k], a_0[k], a_1[k], DT)
        assert end_q[k] == pytest.approx(p, rel=1e-15, abs=1e-15)
        assert end_dq[k] == pytest.approx(v, rel=1e-15, abs=1e-15)


def test_a_step_ends_where_klimits_says_it_does():
    klimits = pytest.importorskip("klimits")
    q, dq, a_0, a_1 = random_steps(1, 20)
    end_q, end_dq = integrate_linear(q, dq, a_0, a_1, DT)
    np.testing.assert_allclose(
        klimits.calculate_end_position(a_0, a_1, dq, q, DT), end_q, rtol=1e-14, atol=1e-15
    )
    np.testing.assert_allclose(
        klimits.calculate_end_velocity(a_0, a_1, dq, DT), end_dq, rtol=1e-14, atol=1e-15
    )


def test_the_extrema_of_a_step_are_those_of_its_polynomials_densely_sampled():
    q, dq, a_0, a_1 = random_steps(2)
    dq = dq * 5e-3  # slow enough that many steps turn around inside
    low, high = position_extrema(q, dq, a_0, a_1, DT)
    v_low, v_high = velocity_extrema(dq, a_0, a_1, DT)
    t = np.linspace(0.0, DT, 4001)
    turned = 0
    for k in range(q.size):
        a = Polynomial([a_0[k], (a_1[k] - a_0[k]) / DT])
        v = a.integ(k=dq[k])
        p = v.integ(k=q[k])
        sampled = p(t)
        assert sampled.min() >= low[k] - 1e-15 and sampled.max() <= high[k] + 1e-15
        assert low[k] >= sampled.min() - 1e-12 and high[k] <= sampled.max() + 1e-12
        speeds = v(t)
        assert speeds.min() >= v_low[k] - 1e-15 and speeds.max() <= v_high[k] + 1e-15
        assert v_low[k] >= speeds.min() - 1e-9 and v_high[k] <= speeds.max() + 1e-9
        turned += bool(np.any(np.diff(np.sign(speeds)) != 0))
    assert turned > 10  # the interior extrema were exercised


def test_a_limit_crossed_and_left_within_one_step_is_a_violation():
    # Joint 0 rises past q_max and falls back inside the step: both samples are inside.
    q_max = LIMITS.q_max[0]
    q0, dq0, a0, a1 = q_max - 1e-7, 1e-3, -4.0, -6.0
    end, _ = integrate_linear(q0, dq0, a0, a1, DT)
    assert end < q_max
    _, high = position_extrema(q0, dq0, a0, a1, DT)
    assert high > q_max
    q, dq = 0.5 * (LIMITS.q_min + LIMITS.q_max), np.zeros(7)
    q[0], dq[0] = q0, dq0
    ddq0 = np.zeros(7)
    ddq0[0] = a0
    run = simulate_linear(Hold(np.eye(7)[0] * a1), q, dq, ddq0, np.zeros((1, 7)), DT)
    metrics = linear_plant_metrics([run], LIMITS)
    assert metrics.max_position_violation == pytest.approx(high - q_max, rel=1e-9)


class Hold:
    """A controller that commands ``a`` every step."""

    def __init__(self, a):
        self.a = np.asarray(a, dtype=float)

    def __call__(self, q, dq):
        zeros = np.zeros(self.a.size)
        return ControlStep(self.a.copy(), zeros, zeros, zeros.astype(bool), "ok", False, 0.0)


class ConstantJerk(Hold):
    """A controller whose command rises by ``jerk dt`` every step."""

    def __init__(self, jerk):
        super().__init__(np.zeros_like(jerk))
        self.jerk = jerk

    def __call__(self, q, dq):
        self.a = self.a + self.jerk * DT
        return super().__call__(q, dq)


def test_a_constant_jerk_run_follows_the_cubic_exactly_and_keeps_the_jerk():
    n_steps, jerk = 50, np.full(7, 100.0)
    zeros, middle = np.zeros(7), 0.5 * (LIMITS.q_min + LIMITS.q_max)
    references = np.tile(middle, (n_steps, 1))
    run = simulate_linear(ConstantJerk(jerk), middle, zeros, zeros, references, DT)
    t = n_steps * DT
    np.testing.assert_allclose(run.q[-1] - middle, jerk * t**3 / 6, rtol=1e-9)
    np.testing.assert_allclose(run.dq[-1], jerk * t**2 / 2, rtol=1e-12)
    metrics = linear_plant_metrics([run], LIMITS)
    assert metrics.max_jerk_violation == 0.0 and metrics.steps_over_jerk_limit == 0
    assert metrics.max_position_violation == 0.0 and metrics.max_velocity_violation == 0.0
