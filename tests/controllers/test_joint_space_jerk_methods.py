"""Tests of controllers.jerk.providers (built by controllers.registry.jerk_method) and .admitted:
every interval against the jerk window and the exact interval of the core."""

import numpy as np
import pytest

import core
from controllers.jerk.admitted import admitted_share, sample_states
from controllers.jerk.providers import IntervalMethod
from controllers.jerk.window import clip_to_window, jerk_window
from controllers.panda import panda_limits
from controllers.registry import jerk_method
from controllers.scenarios.joint_space_jerk import METHODS

LIMITS = panda_limits()
DT = 1e-3


@pytest.fixture(scope="module")
def states():
    return sample_states(LIMITS, DT, 300, seed=11)


def test_clip_to_window_intersects_or_takes_the_nearest_end():
    lb, ub, disjoint = clip_to_window([-1.0, -5.0, 3.0], [1.0, -4.0, 4.0], -2.0, 2.0)
    np.testing.assert_array_equal(lb, [-1.0, -2.0, 2.0])
    np.testing.assert_array_equal(ub, [1.0, -2.0, 2.0])
    np.testing.assert_array_equal(disjoint, [False, True, True])


@pytest.mark.parametrize(
    "name",
    [
        "viability_jerk_clip",
        "viability_x2_jerk_clip",
        "viability_x5_jerk_clip",
        "jerk_viability",
        "jerk_viability_x2",
    ],
)
def test_jerk_aware_intervals_lie_in_the_jerk_window(name, states):
    lb, ub, _ = jerk_method(name, LIMITS, DT).interval(states.q, states.dq, states.ddq_prev)
    low, high = jerk_window(states.ddq_prev, LIMITS, DT)
    assert np.all(lb <= ub)
    assert np.all(lb >= low) and np.all(ub <= high)


def test_klimits_without_its_soft_limits_can_miss_the_jerk_window_and_with_them_cannot():
    # Measured, not assumed: joint 3 near -dq_max, still accelerating toward it. The exact
    # interval is non-empty inside the jerk window; klimits' range with its soft limits off
    # lies outside the window, with them on (its users' configuration) at its upper end.
    q, dq, ddq_prev = np.zeros(7), np.zeros(7), np.zeros(7)
    q[2], dq[2], ddq_prev[2] = LIMITS.q_min[2] + 2.2472, -2.1691, -9.2893
    assert core.is_jerk_viable(q, dq, ddq_prev, LIMITS, DT)[2]
    low, high = jerk_window(ddq_prev, LIMITS, DT)
    exact_lb, exact_ub = core.jerk_acc_bounds(q, dq, ddq_prev, LIMITS, DT)
    assert low[2] <= exact_lb[2] <= exact_ub[2] <= high[2]
    hard_lb = jerk_method("klimits_hard_limits", LIMITS, DT).interval(q, dq, ddq_prev)[0]
    assert hard_lb[2] > high[2]
    soft_lb, soft_ub, _ = jerk_method("klimits", LIMITS, DT).interval(q, dq, ddq_prev)
    assert soft_lb[2] == soft_ub[2] == high[2]


def test_klimits_with_its_soft_limits_stays_in_the_jerk_window(states):
    lb, ub, _ = jerk_method("klimits", LIMITS, DT).interval(states.q, states.dq, states.ddq_prev)
    low, high = jerk_window(states.ddq_prev, LIMITS, DT)
    assert np.all(lb <= ub)
    assert np.all(lb >= low - 1e-12) and np.all(ub <= high + 1e-12)


def test_a_method_without_a_position_term_tracks_the_reference_clipped_into_the_limits():
    # The rate limiter's command is limit_rate of the PD (32) toward the clipped reference;
    # an interval method's PD gets the reference as given.
    from controllers.jerk.controller import JerkJointSpaceController
    from controllers.jerk.rate_limiter import limit_rate

    kp, kd = 1000.0, 2.0 * np.sqrt(1000.0)
    q = LIMITS.q_max - 0.01
    dq = np.full(7, 0.1)
    beyond = LIMITS.q_max + 0.5
    method = jerk_method("rate_limiter", LIMITS, DT)
    assert not method.position_term
    controller = JerkJointSpaceController(method, beyond[None], kp, kd, np.zeros(7))
    expected = limit_rate(kp * (LIMITS.q_max - q) - kd * dq, dq, np.zeros(7), LIMITS, DT)
    np.testing.assert_array_equal(controller(q, dq).ddq, expected)
    raw = limit_rate(kp * (beyond - q) - kd * dq, dq, np.zeros(7), LIMITS, DT)
    assert not np.array_equal(raw, expected)
    assert jerk_method("jerk_viability", LIMITS, DT).position_term


def test_algorithm_3_ignoring_jerk_admits_jumps_beyond_the_window(states):
    lb, ub, _ = jerk_method("viability", LIMITS, DT).interval(states.q, states.dq, states.ddq_prev)
    low, high = jerk_window(states.ddq_prev, LIMITS, DT)
    assert np.mean((lb < low) | (ub > high)) > 0.5


@pytest.mark.parametrize(
    ("name", "multiple", "clip"),
    [
        ("viability", 1, False),
        ("viability_jerk_clip", 1, True),
        ("viability_x2_jerk_clip", 2, True),
        ("viability_x5_jerk_clip", 5, True),
    ],
)
def test_the_algorithm_3_methods_are_algorithm_3_on_the_limits_without_jerk(
    name, multiple, clip, states
):
    """The methods ignoring the jerk limit drop it on purpose (Algorithm 3 refuses it): their
    intervals are those of Algorithm 3 on the same limits built without ``dddq_max``, bit for
    bit, clipped to the jerk window of ``dt`` for ``_jerk_clip``."""
    with pytest.raises(core.InvalidLimitsError, match="dddq_max"):
        core.acc_bounds(states.q, states.dq, LIMITS, DT)
    no_jerk = core.JointLimits(LIMITS.q_min, LIMITS.q_max, LIMITS.dq_max, LIMITS.ddq_max)
    info = core.acc_bounds_with_info(states.q, states.dq, no_jerk, multiple * DT)
    lb, ub, repaired = jerk_method(name, LIMITS, DT).interval(states.q, states.dq, states.ddq_prev)
    expected_lb, expected_ub, expected_repaired = info.lb, info.ub, info.repaired
    if clip:
        low, high = jerk_window(states.ddq_prev, LIMITS, DT)
        expected_lb, expected_ub = np.clip(info.lb, low, high), np.clip(info.ub, low, high)
        expected_repaired = info.repaired | (info.ub < low) | (info.lb > high)
    np.testing.assert_array_equal(lb, expected_lb)
    np.testing.assert_array_equal(ub, expected_ub)
    np.testing.assert_array_equal(repaired, expected_repaired)


def test_the_exact_method_is_the_core_interval(states):
    method = jerk_method("jerk_viability", LIMITS, DT)
    lb, ub, repaired = method.interval(states.q, states.dq, states.ddq_prev)
    ref_lb, ref_ub = core.jerk_acc_bounds(states.q, states.dq, states.ddq_prev, LIMITS, DT)
    np.testing.assert_array_equal(lb, ref_lb)
    np.testing.assert_array_equal(ub, ref_ub)
    viable = core.is_jerk_viable(states.q, states.dq, states.ddq_prev, LIMITS, DT)
    assert not np.any(repaired & viable)


def test_the_settling_method_is_the_core_settling_interval_inside_the_exact_one(states):
    method = jerk_method("jerk_viability_settle", LIMITS, DT)
    assert method.bounds_dt == DT
    lb, ub, repaired = method.interval(states.q, states.dq, states.ddq_prev)
    ref = core.jerk_acc_bounds_with_info(
        states.q, states.dq, states.ddq_prev, LIMITS, DT, settle=True
    )
    np.testing.assert_array_equal(lb, ref.lb)
    np.testing.assert_array_equal(ub, ref.ub)
    np.testing.assert_array_equal(repaired, ref.repaired)
    exact_lb, exact_ub = core.jerk_acc_bounds(states.q, states.dq, states.ddq_prev, LIMITS, DT)
    inside = ~repaired
    assert np.all(lb[inside] >= exact_lb[inside]) and np.all(ub[inside] <= exact_ub[inside])


def test_shares_the_exact_method_admits_all_and_algorithm_3_risks(states):
    exact = admitted_share(jerk_method("jerk_viability", LIMITS, DT), states)
    assert exact.states == int(states.kept.sum()) > 100
    assert exact.admitted_share == pytest.approx(1.0) and exact.unsafe_share == 0.0
    ignoring = admitted_share(jerk_method("viability", LIMITS, DT), states)
    assert ignoring.unsafe_share > 0.5  # its jumps leave the jerk window
    clipped = admitted_share(jerk_method("viability_jerk_clip", LIMITS, DT), states)
    assert 0.0 < clipped.admitted_share <= 1.0 + 1e-12
    assert admitted_share(jerk_method("ruckig", LIMITS, DT), states) is None


def test_every_method_of_the_comparison_is_built_with_its_time_step():
    for name in METHODS:
        method = jerk_method(name, LIMITS, DT)
        assert method.name == name
        expected = 5 * DT if "_x5" in name else 2 * DT if "_x2" in name else DT
        assert method.bounds_dt == pytest.approx(expected)
        assert isinstance(method, IntervalMethod) == (name not in ("rate_limiter", "ruckig"))


@pytest.mark.parametrize("name", ["nope", "ruckig_x2", "viability_x0_jerk_clip", 3])
def test_unknown_names_are_refused(name):
    with pytest.raises(ValueError):
        jerk_method(name, LIMITS, DT)


def test_limits_without_a_jerk_limit_are_refused():
    no_jerk = core.JointLimits(LIMITS.q_min, LIMITS.q_max, LIMITS.dq_max, LIMITS.ddq_max)
    with pytest.raises(ValueError, match="no finite jerk limit"):
        jerk_method("jerk_viability", no_jerk, DT)
