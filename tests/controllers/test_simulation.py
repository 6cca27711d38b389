"""Tests of controllers.simulation: eq. (1) and the continuous-time violation metrics."""

import numpy as np
import pytest

from controllers.simulation import (
    AccelerationErrors,
    ControlStep,
    acceleration_violation,
    impact_velocity,
    integrate,
    position_extrema,
    position_violation,
    simulate,
    trajectory_metrics,
    velocity_violation,
)
from core import JointLimits


def limits_1d(q_max=1.0, dq_max=2.0, ddq_max=12.0):
    return JointLimits(-q_max, q_max, dq_max, ddq_max)


def test_integration_is_exact_for_constant_acceleration():
    q, dq = np.array([0.3]), np.array([-1.0])
    for _ in range(100):
        q, dq = integrate(q, dq, np.array([2.5]), 0.01)
    np.testing.assert_allclose(q, 0.3 - 1.0 + 0.5 * 2.5, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dq, -1.0 + 2.5, rtol=0, atol=1e-12)


def test_parabola_crossing_the_limit_inside_a_step_is_detected():
    # q(t) = 0.9 + t - 5 t^2: both samples (t = 0, 0.2) at 0.9, apex 0.95 at t = 0.1.
    q, dq, ddq, dt = np.array([0.9]), np.array([1.0]), np.array([-10.0]), 0.2
    q_end, _ = integrate(q, dq, ddq, dt)
    limits = limits_1d(q_max=0.94)
    assert q[0] < 0.94 and q_end[0] < 0.94
    assert position_violation(q, dq, ddq, dt, limits)[0] == pytest.approx(0.01, abs=1e-15)
    # the mirror image against q_min
    mirrored = position_violation(-q, -dq, -ddq, dt, limits)
    assert mirrored[0] == pytest.approx(0.01, abs=1e-15)


def test_apex_outside_the_step_uses_the_endpoints():
    # q(t) = 0.9 + t - t^2 / 2 on [0, 0.1]: apex at t = 1, maximum at t = 0.1: 0.995.
    q, dq, ddq = np.array([0.9]), np.array([1.0]), np.array([-1.0])
    low, high = position_extrema(q, dq, ddq, 0.1)
    assert low[0] == 0.9 and high[0] == pytest.approx(0.995, abs=1e-15)
    violation = position_violation(q, dq, ddq, 0.1, limits_1d(q_max=0.99))
    assert violation[0] == pytest.approx(0.005, abs=1e-15)


def test_nothing_violated_is_exactly_zero():
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.5, 0.5, (50, 3))
    dq = rng.uniform(-1.0, 1.0, (50, 3))
    ddq = rng.uniform(-5.0, 5.0, (50, 3))
    limits = JointLimits(-1.0, 1.0, 2.0, [12.0] * 3)
    for violation in (
        position_violation(q, dq, ddq, 0.01, limits),
        velocity_violation(dq, ddq, 0.01, limits),
        acceleration_violation(ddq, limits),
    ):
        assert violation.shape == (50, 3) and (violation == 0.0).all()


def test_apex_near_the_limit_is_rounded_once():
    # Two steps of the Fig. 4 viability run that brake to rest at q_max = 2.
    limits = limits_1d(q_max=2.0)
    # Floating-point evaluation puts the apex above 2; exactly, it is 1e-20 below.
    q, dq, ddq = (
        np.array([1.9997345574275756]),
        np.array([0.07981617466488236]),
        -11.999999999902634,
    )
    ddq = np.array([ddq])
    assert position_extrema(q, dq, ddq, 0.01)[1][0] > 2.0
    assert position_violation(q, dq, ddq, 0.01, limits)[0] == 0.0
    # Here the exact apex is 3.6e-16 above 2: the nearest float is one ulp above.
    q, dq, ddq = np.array([1.9997278078901588]), np.array([0.08082456703377527]), np.array([-12.0])
    assert position_violation(q, dq, ddq, 0.01, limits)[0] == np.spacing(2.0)


def test_velocity_and_acceleration_violations_in_the_units_of_the_limit():
    limits = limits_1d(dq_max=2.0, ddq_max=12.0)
    # dq goes linearly from 1.9 to 2.1 over the step.
    assert velocity_violation([1.9], [20.0], 0.01, limits)[0] == pytest.approx(0.1, abs=1e-15)
    assert velocity_violation([-2.5], [100.0], 0.01, limits)[0] == pytest.approx(0.5)
    np.testing.assert_allclose(acceleration_violation([13.0, -12.5, 3.0], limits), [1, 0.5, 0])


def test_impact_velocity():
    # constant velocity 1 from 0 toward q_max = 1: crosses at speed 1
    q = np.arange(0.0, 1.5, 0.1)
    speed = impact_velocity(q, np.ones_like(q), np.zeros_like(q), 0.1, 1.0)
    assert speed == pytest.approx(1.0)
    # braking from (0.5, 1) at -1: apex exactly at 1 at t = 1, inside a step of 2 s
    assert impact_velocity([0.5], [1.0], [-1.0], 2.0, 1.0) == 0.0
    # crossing inside a step: from (0.9, 2) at a = -2 the joint reaches 1 at speed sqrt(3.6)
    assert impact_velocity([0.9], [2.0], [-2.0], 0.1, 1.0) == pytest.approx(np.sqrt(3.6))
    assert impact_velocity([0.0], [0.0], [0.0], 0.1, 1.0) is None


class ConstantAcceleration:
    """A controller stub: fixed acceleration, unit bounds, one forced solver failure."""

    def __init__(self, ddq):
        self.ddq = np.asarray(ddq, dtype=float)
        self.calls = 0

    def __call__(self, q, dq):
        self.calls += 1
        n = self.ddq.size
        return ControlStep(
            self.ddq, -np.ones(n), np.ones(n), np.arange(n) == 0, "optimal", self.calls == 1, 1e-3
        )


def test_simulate_records_the_trajectory_and_metrics_count_events():
    limits = JointLimits([-1.0, -1.0], [1.0, 1.0], [0.5, 5.0], [12.0, 12.0])
    trajectory = simulate(ConstantAcceleration([1.0, 0.0]), [0.0, 0.0], [0.0, 0.0], 0.1, 10)
    assert trajectory.t.shape == (11,) and trajectory.q.shape == (11, 2)
    assert trajectory.ddq.shape == trajectory.lb.shape == (10, 2)
    np.testing.assert_allclose(trajectory.q[-1], [0.5, 0.0])
    metrics = trajectory_metrics(trajectory, limits)
    # dq reaches 0.5 at t = 0.5 and 1.0 at t = 1.0: 5 steps end above dq_max
    assert metrics["max_velocity_violation"] == pytest.approx(0.5)
    assert metrics["steps_with_violation"] == 5
    assert metrics["max_position_violation"] == 0.0
    assert metrics["repaired_bounds"] == 10 and metrics["solver_failures"] == 1
    assert metrics["solver_statuses"] == {"optimal": 10}
    assert metrics["step_time_median_ms"] == pytest.approx(1.0)
    assert metrics["impact_velocity"] is None
    assert set(trajectory.arrays()) >= {"t", "q", "dq", "ddq", "lb", "ub"}


def test_simulate_refuses_bad_arguments():
    with pytest.raises(ValueError, match="n_steps"):
        simulate(ConstantAcceleration([0.0]), [0.0], [0.0], 0.1, 0)
    with pytest.raises(ValueError, match="dt"):
        simulate(ConstantAcceleration([0.0]), [0.0], [0.0], -0.1, 5)


def test_errors_are_seeded_bounded_and_piecewise():
    errors = AccelerationErrors([0.5, 2.0], pieces=3, seed=4)
    sequence = errors.sequence(50, 2)
    assert sequence.shape == (50, 3, 2)
    assert np.all(np.abs(sequence) <= [0.5, 2.0]) and np.abs(sequence).max() > 1.9
    np.testing.assert_array_equal(sequence, AccelerationErrors([0.5, 2.0], 3, 4).sequence(50, 2))
    assert not np.array_equal(sequence, AccelerationErrors([0.5, 2.0], 3, 5).sequence(50, 2))
    with pytest.raises(ValueError, match="bound"):
        AccelerationErrors(-1.0)
    with pytest.raises(ValueError, match="pieces"):
        AccelerationErrors(1.0, pieces=0)


def test_simulation_with_errors_integrates_the_piecewise_constant_acceleration():
    """Against the closed form of a piecewise-constant acceleration over the whole run."""
    errors = AccelerationErrors([0.3, 1.0], pieces=4, seed=1)
    dt, n_steps, command = 0.1, 10, np.array([1.0, -0.5])
    trajectory = simulate(
        ConstantAcceleration(command), [0.2, 0.0], [0.1, -0.3], dt, n_steps, errors
    )
    applied = command + errors.sequence(n_steps, 2).reshape(-1, 2)
    np.testing.assert_array_equal(trajectory.ddq_sub, applied)
    h, total = dt / 4, dt * n_steps
    starts = h * np.arange(applied.shape[0])[:, None]
    velocity = np.array([0.1, -0.3]) + h * applied.sum(axis=0)
    position = (
        np.array([0.2, 0.0])
        + total * np.array([0.1, -0.3])
        + (applied * h * (total - starts - h / 2)).sum(0)
    )
    np.testing.assert_allclose(trajectory.dq[-1], velocity, rtol=0, atol=1e-12)
    np.testing.assert_allclose(trajectory.q[-1], position, rtol=0, atol=1e-12)
    assert trajectory.q_sub.shape == (41, 2) and trajectory.h == pytest.approx(h)
    np.testing.assert_array_equal(trajectory.q, trajectory.q_sub[::4])


def test_without_errors_the_motion_is_one_parabola_per_step():
    trajectory = simulate(ConstantAcceleration([1.0]), [0.0], [0.0], 0.1, 5)
    q, dq = np.zeros(1), np.zeros(1)
    for k in range(5):
        q, dq = integrate(q, dq, np.array([1.0]), 0.1)
        assert trajectory.q[k + 1] == q and trajectory.dq[k + 1] == dq
    np.testing.assert_array_equal(trajectory.q_sub, trajectory.q)
    np.testing.assert_array_equal(trajectory.ddq_sub, trajectory.ddq)


def test_violations_with_errors_are_those_of_the_continuous_piecewise_motion():
    """From rest on the limit with zero command: against dense sampling of every piece."""
    limits = limits_1d(q_max=1.0, dq_max=0.05)
    errors = AccelerationErrors(1.0, pieces=3, seed=0)  # first piece +0.27, then negative
    trajectory = simulate(ConstantAcceleration([0.0]), [1.0], [0.0], 0.1, 4, errors)
    metrics = trajectory_metrics(trajectory, limits)
    t = np.linspace(0.0, trajectory.h, 2001)[:, None]
    q, dq, ddq = trajectory.q_sub[:-1, 0], trajectory.dq_sub[:-1, 0], trajectory.ddq_sub[:, 0]
    dense = q + t * dq + 0.5 * t * t * ddq
    speed = np.abs(dq + t * ddq)
    tolerance = np.abs(ddq).max() * (trajectory.h / 2000) ** 2 / 8
    assert dense.max() - 1.0 <= metrics["max_position_violation"] <= dense.max() - 1.0 + tolerance
    assert metrics["max_position_violation"] > trajectory.q.max() - 1.0  # inside a step
    assert metrics["max_velocity_violation"] == pytest.approx(speed.max() - 0.05, abs=1e-15)
    assert metrics["max_acceleration_violation"] == 0.0  # the command is 0
