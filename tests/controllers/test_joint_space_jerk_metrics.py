"""Tests of controllers.jerk.metrics on hand-built trajectories, against dense sampling and
the definitions (not the functions under test)."""

import numpy as np
import pytest

from controllers.jerk.metrics import JERK_COUNT_TOLERANCE, JerkRun, jerk_metrics
from controllers.simulation import Trajectory, integrate
from core import JointLimits

DT = 0.1
LIMITS = JointLimits(
    q_min=[-1.0, -1.0], q_max=[1.0, 1.0], dq_max=[1.0, 2.0], ddq_max=[10.0, 10.0], dddq_max=50.0
)


def hand_trajectory(q0, dq0, ddq, step_time=None) -> Trajectory:
    """The trajectory of held accelerations ``ddq`` (N, n) from ``(q0, dq0)``, built by hand."""
    ddq = np.asarray(ddq, dtype=float)
    q, dq = [np.asarray(q0, float)], [np.asarray(dq0, float)]
    for a in ddq:
        qn, dqn = integrate(q[-1], dq[-1], a, DT)
        q.append(qn)
        dq.append(dqn)
    q, dq = np.array(q), np.array(dq)
    n_steps, n = ddq.shape
    times = np.full(n_steps, 1e-3) if step_time is None else np.asarray(step_time)
    return Trajectory(
        DT, DT * np.arange(n_steps + 1), q, dq, ddq, ddq - 1.0, ddq + 1.0,
        np.zeros((n_steps, n), bool), np.zeros(n_steps, bool), ("optimal",) * n_steps, times,
        q, dq, ddq,
    )  # fmt: skip


def dense_position_violation(t: Trajectory) -> np.ndarray:
    """Per joint, the largest excursion of the dense-sampled parabolas beyond the limits."""
    s = np.linspace(0.0, DT, 20001)[:, None, None]
    q = t.q[None, :-1] + s * t.dq[None, :-1] + 0.5 * s * s * t.ddq[None]
    return np.maximum.reduce(
        [np.zeros(2), (q - LIMITS.q_max).max(axis=(0, 1)), (LIMITS.q_min - q).max(axis=(0, 1))]
    )


def test_violations_match_dense_sampling_and_the_definitions():
    # Joint 0 passes q_max inside the second step and comes back; joint 1 speeds past dq_max.
    ddq = [[10.0, 10.0], [-10.0, -10.0], [-10.0, 0.0]]
    t = hand_trajectory([0.9, 0.0], [0.5, 1.5], ddq)
    ddq0 = np.array([0.0, -10.0])
    m = jerk_metrics([JerkRun(t, ddq0, np.zeros((3, 2)))], LIMITS)
    dense = dense_position_violation(t)
    assert dense[0] > 0.01  # the overshoot is real
    np.testing.assert_allclose(m.per_joint.position_violation, dense, atol=1e-8)
    # Velocities at the step ends: joint 0 reaches 1.5 (limit 1), joint 1 2.5 (limit 2).
    np.testing.assert_allclose(m.per_joint.velocity_violation, [0.5, 0.5], atol=1e-12)
    assert m.max_acceleration_violation == 0.0
    # Jerks |a_k - a_{k-1}| / dt: joint 0: 100, 200, 0; joint 1: 200, 200, 100; limit 50.
    np.testing.assert_allclose(m.per_joint.jerk_violation, [150.0, 150.0], rtol=1e-12)
    assert m.per_joint.steps_over_jerk_limit == [2, 3]
    assert m.steps_over_jerk_limit == 5
    assert m.max_jerk_violation == pytest.approx(150.0)


def test_a_command_beyond_the_acceleration_limit_is_measured_in_its_units():
    t = hand_trajectory([0.0, 0.0], [0.0, 0.0], [[12.5, -11.0]])
    m = jerk_metrics([JerkRun(t, np.array([12.5, -11.0]), np.zeros((1, 2)))], LIMITS)
    assert m.per_joint.acceleration_violation == pytest.approx([2.5, 1.0])
    assert m.max_jerk_violation == 0.0 and m.steps_over_jerk_limit == 0


def test_impact_velocity_at_either_limit_and_none_without_contact():
    # Joint 0 coasts into q_min at 1 rad/s; joint 1 never reaches a limit.
    t = hand_trajectory([-0.95, 0.0], [-1.0, 0.0], [[0.0, 0.0], [0.0, 0.0]])
    m = jerk_metrics([JerkRun(t, np.zeros(2), np.zeros((2, 2)))], LIMITS)
    assert m.per_joint.impact_velocity[0] == pytest.approx(1.0)
    assert m.per_joint.impact_velocity[1] is None
    assert m.max_impact_velocity == pytest.approx(1.0)


def test_tracking_error_is_against_the_reference_clipped_into_the_limits():
    t = hand_trajectory([0.5, -0.5], [0.0, 0.0], [[0.0, 0.0], [0.0, 0.0]])
    references = np.array([[3.0, -0.5], [3.0, -0.25]])  # joint 0's target is clipped to 1.0
    m = jerk_metrics([JerkRun(t, np.zeros(2), references)], LIMITS)
    assert m.per_joint.tracking_error_rms == pytest.approx([0.5, np.sqrt((0.0 + 0.0625) / 2)])


def test_runs_pool_worst_values_counts_and_step_times():
    slow = hand_trajectory([0.0, 0.0], [0.0, 0.0], [[6.0, 0.0]], step_time=[4e-3])
    fast = hand_trajectory([0.0, 0.0], [0.0, 0.0], [[0.0, 8.0]] * 3, step_time=[1e-3] * 3)
    runs = [
        JerkRun(slow, np.zeros(2), np.zeros((1, 2))),
        JerkRun(fast, np.zeros(2), np.zeros((3, 2))),
    ]
    m = jerk_metrics(runs, LIMITS)
    np.testing.assert_allclose(m.per_joint.jerk_violation, [10.0, 30.0], rtol=1e-12)
    assert m.steps_over_jerk_limit == 2
    assert m.step_time_median_ms == pytest.approx(1.0)
    assert m.step_time_p90_ms == pytest.approx(np.percentile([4.0, 1.0, 1.0, 1.0], 90))


def test_a_jerk_within_rounding_of_the_limit_is_not_counted():
    step = 50.0 * DT  # exactly at the limit
    t = hand_trajectory([0.0, 0.0], [0.0, 0.0], [[step, -step]])
    m = jerk_metrics([JerkRun(t, np.zeros(2), np.zeros((1, 2)))], LIMITS)
    assert m.max_jerk_violation <= JERK_COUNT_TOLERANCE and m.steps_over_jerk_limit == 0


def test_no_runs_is_an_error():
    with pytest.raises(ValueError, match="at least one run"):
        jerk_metrics([], LIMITS)


def test_a_command_outside_the_jerk_window_from_a_viable_state_is_unsafe():
    # At rest mid-range, holding still is safe forever; 10 rad/s^2 after 0 leaves the jerk
    # window (50 rad/s^3 x 0.1 s = 5 rad/s^2), which contains the exact interval.
    t = hand_trajectory([0.0, 0.0], [0.0, 0.0], [[0.0, 10.0]])
    m = jerk_metrics([JerkRun(t, np.zeros(2), np.zeros((1, 2)))], LIMITS)
    assert m.per_joint.unsafe_commands == [0, 1]
    assert m.unsafe_commands == 1
