"""Tests of controllers.bounds: method names, providers, the incompatibility rule."""

import re

import numpy as np
import pytest

from controllers.bounds import (
    METHODS,
    bounds_provider,
    parse_method,
    resolve_incompatible,
)
from core import (
    JointLimits,
    acc_bounds,
    acc_bounds_with_info,
    braking_distance_acc_bounds,
    naive_acc_bounds,
)

LIMITS = JointLimits([-2.0, -1.0, -0.5], [2.0, 1.5, 0.5], [2.0, 1.0, 3.0], [12.0, 8.0, 20.0])
DT = 0.01


def random_states(n_states, seed=0):
    """States in and around the limits (some outside, to reach empty intervals)."""
    rng = np.random.default_rng(seed)
    span = LIMITS.q_max - LIMITS.q_min
    q = rng.uniform(LIMITS.q_min - 0.05 * span, LIMITS.q_max + 0.05 * span, (n_states, 3))
    dq = rng.uniform(-1.1 * LIMITS.dq_max, 1.1 * LIMITS.dq_max, (n_states, 3))
    return q, dq


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("naive", ("naive", 1)),
        ("naive_x20", ("naive", 20)),
        ("viability_x5", ("viability", 5)),
        ("braking", ("braking", 1)),
        ("braking_x3", ("braking", 3)),
    ],
)
def test_parse_method_splits_method_and_multiple(name, expected):
    assert parse_method(name) == expected


@pytest.mark.parametrize(
    "name", ["", "foo", "naive_x0", "naive_x", "naive_2", "Naive", "viability_x-2", "x20", None]
)
def test_parse_method_rejects_bad_names(name):
    with pytest.raises(ValueError, match=re.escape(repr(name))):
        parse_method(name)


def test_every_method_has_a_factory_and_a_multiple_scales_dt():
    for method in METHODS:
        provider = bounds_provider(f"{method}_x5", LIMITS, DT)
        assert (provider.name, provider.method, provider.multiple) == (f"{method}_x5", method, 5)
        assert provider.dt == pytest.approx(5 * DT)


@pytest.mark.parametrize("dt", [0.0, -0.01, np.inf, np.nan])
def test_non_positive_dt_is_refused(dt):
    with pytest.raises(ValueError, match="dt"):
        bounds_provider("naive", LIMITS, dt)


@pytest.mark.parametrize(
    ("name", "function", "multiple"),
    [
        ("naive", naive_acc_bounds, 1),
        ("naive_x20", naive_acc_bounds, 20),
        ("braking", braking_distance_acc_bounds, 1),
        ("braking_x2", braking_distance_acc_bounds, 2),
    ],
)
def test_baselines_pass_compatible_bounds_through_unchanged(name, function, multiple):
    q, dq = random_states(2000)
    provider = bounds_provider(name, LIMITS, DT)
    lb, ub = function(q, dq, LIMITS, multiple * DT)
    raw_lb, raw_ub = provider.raw(q, dq)
    np.testing.assert_array_equal(raw_lb, lb)
    np.testing.assert_array_equal(raw_ub, ub)
    bounds = provider.with_info(q, dq)
    np.testing.assert_array_equal(bounds.incompatible, lb > ub)
    ok = lb <= ub
    np.testing.assert_array_equal(bounds.lb[ok], lb[ok])
    np.testing.assert_array_equal(bounds.ub[ok], ub[ok])
    assert (bounds.lb <= bounds.ub).all()


@pytest.mark.parametrize("multiple", [1, 2, 20])
def test_viability_provider_is_algorithm_3_and_its_rule_is_the_core_policy(multiple):
    q, dq = random_states(2000, seed=multiple)
    provider = bounds_provider(f"viability_x{multiple}", LIMITS, DT)
    lb, ub = provider(q, dq)
    core_lb, core_ub = acc_bounds(q, dq, LIMITS, multiple * DT)
    np.testing.assert_array_equal(lb, core_lb)
    np.testing.assert_array_equal(ub, core_ub)
    info = acc_bounds_with_info(q, dq, LIMITS, multiple * DT)
    incompatible = provider.with_info(q, dq).incompatible
    np.testing.assert_array_equal(incompatible, info.repaired)
    assert incompatible.any(), "states outside V must reach the rule"


def test_rule_fires_on_naive_bounds_that_cannot_stop_before_the_limit():
    # 1 cm below q_max at 2 rad/s: eq. (2) asks for -200 rad/s^2, beyond ddq_max = 12.
    q = np.array([1.99, 0.0, 0.0])
    dq = np.array([2.0, 0.0, 0.0])
    provider = bounds_provider("naive", LIMITS, DT)
    raw_lb, raw_ub = provider.raw(q, dq)
    assert raw_ub[0] == pytest.approx(-200.0) and raw_lb[0] == -12.0
    bounds = provider.with_info(q, dq)
    np.testing.assert_array_equal(bounds.incompatible, [True, False, False])
    assert bounds.lb[0] == bounds.ub[0] == -12.0  # full braking, acceleration limit held
    np.testing.assert_array_equal(bounds.lb[1:], raw_lb[1:])


def test_rule_is_the_midpoint_of_the_clipped_bounds():
    limits = JointLimits(-1.0, 1.0, 1.0, [10.0, 10.0, 10.0, 10.0])
    lb = np.array([3.0, 30.0, np.inf, -1.0])
    ub = np.array([-5.0, -30.0, -np.inf, 2.0])
    bounds = resolve_incompatible(lb, ub, limits)
    np.testing.assert_array_equal(bounds.lb, [-1.0, 0.0, 0.0, -1.0])
    np.testing.assert_array_equal(bounds.ub, [-1.0, 0.0, 0.0, 2.0])
    np.testing.assert_array_equal(bounds.incompatible, [True, True, True, False])


def test_providers_broadcast_over_batches_of_any_joint_count():
    limits = JointLimits(-1.0, 1.0, 2.0, [5.0] * 2)
    q = np.zeros((4, 3, 2))
    for method in METHODS:
        lb, ub = bounds_provider(method, limits, 0.05)(q, q)
        assert lb.shape == ub.shape == (4, 3, 2)
