"""Tests of the joint-state bounds providers (controllers.nominal, controllers.robust, built by
controllers.registry.bounds_provider) and the incompatibility rule of controllers.bounds."""

from functools import partial

import numpy as np
import pytest
from scipy.optimize import brentq

from controllers.bounds import resolve_empty_intervals
from controllers.registry import JOINT_STATE, bounds_provider, families, parse_method
from controllers.robust.providers import BISECTION_STEPS, admissible_errors
from core import (
    EmptyRobustKernelError,
    ErrorBounds,
    InvalidErrorBoundsError,
    InvalidLimitsError,
    InvalidStateError,
    JointLimits,
    acc_bounds,
    acc_bounds_with_info,
    braking_distance_acc_bounds,
    naive_acc_bounds,
    robust_acc_bounds,
)
from core.robust.viability import check_robust_kernel

#: Every family of the joint-space and task-space controllers.
METHODS = families(JOINT_STATE)
LIMITS = JointLimits([-2.0, -1.0, -0.5], [2.0, 1.5, 0.5], [2.0, 1.0, 3.0], [12.0, 8.0, 20.0])
DT = 0.01


def random_states(n_states, seed=0):
    """States in and around the limits (some outside, to reach empty intervals)."""
    rng = np.random.default_rng(seed)
    span = LIMITS.q_max - LIMITS.q_min
    q = rng.uniform(LIMITS.q_min - 0.05 * span, LIMITS.q_max + 0.05 * span, (n_states, 3))
    dq = rng.uniform(-1.1 * LIMITS.dq_max, 1.1 * LIMITS.dq_max, (n_states, 3))
    return q, dq


def test_every_method_has_a_factory_and_a_multiple_scales_dt():
    for method in METHODS:
        provider = bounds_provider(f"{method}_x5", LIMITS, DT)
        assert (provider.name, provider.method, provider.multiple) == (f"{method}_x5", method, 5)
        assert provider.dt == pytest.approx(5 * DT)


@pytest.mark.parametrize("method", sorted(METHODS))
def test_every_method_refuses_a_jerk_limit_when_built(method):
    """No method knows a jerk limit: each is refused at build (not at its first call),
    naming the field and the joints, and takes the same limits without it."""
    jerk_limited = LIMITS.with_jerk_limits([np.inf, 5000.0, np.inf])
    with pytest.raises(InvalidLimitsError, match=r"finite at joints \[1\]") as caught:
        bounds_provider(f"{method}_x2", jerk_limited, DT)
    assert caught.value.field == "dddq_max" and caught.value.joint == 1
    assert "core.jerk_acc_bounds" in str(caught.value)
    bounds_provider(f"{method}_x2", jerk_limited.without_jerk_limits(), DT)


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
    np.testing.assert_array_equal(bounds.repaired, lb > ub)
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
    repaired = provider.with_info(q, dq).repaired
    np.testing.assert_array_equal(repaired, info.repaired)
    assert repaired.any(), "states outside V must reach the rule"


@pytest.mark.parametrize("multiple", [1, 2])
def test_the_settling_provider_is_the_core_settling_bounds(multiple):
    q, dq = random_states(2000, seed=10 + multiple)
    provider = bounds_provider(f"viability_settle_x{multiple}", LIMITS, DT)
    assert (provider.method, provider.multiple) == ("viability_settle", multiple)
    info = acc_bounds_with_info(q, dq, LIMITS, multiple * DT, settle=True)
    bounds = provider.with_info(q, dq)
    np.testing.assert_array_equal(bounds.lb, info.lb)
    np.testing.assert_array_equal(bounds.ub, info.ub)
    np.testing.assert_array_equal(bounds.repaired, info.repaired)
    exact_lb, exact_ub = acc_bounds(q, dq, LIMITS, multiple * DT)
    inside = ~info.repaired
    assert np.all(bounds.lb[inside] >= exact_lb[inside]) and np.all(
        bounds.ub[inside] <= exact_ub[inside]
    )
    assert np.any(bounds.ub[inside] < exact_ub[inside]), "the settling layer must show"


@pytest.mark.parametrize(
    ("name", "errors"),
    [
        ("viability", None),
        ("viability_settle", None),
        ("viability_x5", None),
        ("robust_viability", ErrorBounds(ddq=[0.5, 1.0, 2.0], q=1e-3, dq=0.01)),
        ("robust_viability_x2", ErrorBounds(ddq=1.0)),
    ],
)
def test_a_kernel_that_applies_the_rule_itself_gives_the_rule_applied_to_its_raw_bounds(
    name, errors
):
    # Algorithm 3 and the robust bounds hand over the kernel's own repaired interval; it
    # must be, bit for bit, the one rule applied to the tightest constraints (raw bounds).
    q, dq = random_states(4000, seed=len(name))
    provider = bounds_provider(name, LIMITS, DT, errors)
    bounds = provider.with_info(q, dq)
    reference = resolve_empty_intervals(*provider.raw(q, dq), LIMITS)
    for field in ("lb", "ub", "repaired"):
        np.testing.assert_array_equal(getattr(bounds, field), getattr(reference, field))
    assert bounds.repaired.any() and not bounds.repaired.all()


def test_rule_fires_on_naive_bounds_that_cannot_stop_before_the_limit():
    # 1 cm below q_max at 2 rad/s: eq. (2) asks for -200 rad/s^2, beyond ddq_max = 12.
    q = np.array([1.99, 0.0, 0.0])
    dq = np.array([2.0, 0.0, 0.0])
    provider = bounds_provider("naive", LIMITS, DT)
    raw_lb, raw_ub = provider.raw(q, dq)
    assert raw_ub[0] == pytest.approx(-200.0) and raw_lb[0] == -12.0
    bounds = provider.with_info(q, dq)
    np.testing.assert_array_equal(bounds.repaired, [True, False, False])
    assert bounds.lb[0] == bounds.ub[0] == -12.0  # full braking, acceleration limit held
    np.testing.assert_array_equal(bounds.lb[1:], raw_lb[1:])


def test_rule_is_the_midpoint_of_the_clipped_bounds():
    limits = JointLimits(-1.0, 1.0, 1.0, [10.0, 10.0, 10.0, 10.0])
    lb = np.array([3.0, 30.0, np.inf, -1.0])
    ub = np.array([-5.0, -30.0, -np.inf, 2.0])
    bounds = resolve_empty_intervals(lb, ub, limits)
    np.testing.assert_array_equal(bounds.lb, [-1.0, 0.0, 0.0, -1.0])
    np.testing.assert_array_equal(bounds.ub, [-1.0, 0.0, 0.0, 2.0])
    np.testing.assert_array_equal(bounds.repaired, [True, True, True, False])


def test_providers_broadcast_over_batches_of_any_joint_count():
    limits = JointLimits(-1.0, 1.0, 2.0, [5.0] * 2)
    q = np.zeros((4, 3, 2))
    for method in METHODS:
        lb, ub = bounds_provider(method, limits, 0.05)(q, q)
        assert lb.shape == ub.shape == (4, 3, 2)


@pytest.mark.parametrize("multiple", [1, 2])
def test_robust_provider_without_errors_is_the_viability_provider(multiple):
    q, dq = random_states(2000, seed=10 + multiple)
    robust = bounds_provider(f"robust_viability_x{multiple}", LIMITS, DT)
    nominal = bounds_provider(f"viability_x{multiple}", LIMITS, DT)
    for got, expected in zip(robust.raw(q, dq), nominal.raw(q, dq), strict=True):
        np.testing.assert_array_equal(got, expected)
    bounds, reference = robust.with_info(q, dq), nominal.with_info(q, dq)
    for name in ("lb", "ub", "repaired"):
        np.testing.assert_array_equal(getattr(bounds, name), getattr(reference, name))
    assert not bounds.lowered.any() and not bounds.acc_error.any()
    assert reference.acc_error is None and reference.lowered is None


def test_robust_provider_gives_the_core_robust_bounds():
    q, dq = random_states(500, seed=3)
    errors = ErrorBounds(ddq=[0.5, 1.0, 2.0], q=1e-3, dq=0.01)
    provider = bounds_provider("robust_viability_x2", LIMITS, DT, errors)
    lb, ub = provider(q, dq)
    core_lb, core_ub = robust_acc_bounds(q, dq, LIMITS, 2 * DT, errors)
    np.testing.assert_array_equal(lb, core_lb)
    np.testing.assert_array_equal(ub, core_ub)
    np.testing.assert_array_equal(provider.with_info(q[0], dq[0]).acc_error, [0.5, 1.0, 2.0])


def test_state_dependent_errors_are_evaluated_at_the_state():
    q, dq = random_states(1, seed=4)
    q, dq = q[0], dq[0]
    seen = []

    def model(q_hat, dq_hat):
        seen.append((q_hat, dq_hat))
        return ErrorBounds(ddq=0.1 + np.abs(dq_hat))

    lb, ub = bounds_provider("robust_viability", LIMITS, DT, model)(q, dq)
    core_lb, core_ub = robust_acc_bounds(q, dq, LIMITS, DT, ErrorBounds(ddq=0.1 + np.abs(dq)))
    np.testing.assert_array_equal(lb, core_lb)
    np.testing.assert_array_equal(ub, core_ub)
    assert len(seen) == 1 and seen[0][0] is q


def joint_limits(j):
    return JointLimits(
        LIMITS.q_min[j], LIMITS.q_max[j], LIMITS.dq_max[j], LIMITS.ddq_max[j], LIMITS.ddq_min[j]
    )


def accepted(j, **errors):
    try:
        robust_acc_bounds(0.0, 0.0, joint_limits(j), DT, ErrorBounds(**errors))
    except EmptyRobustKernelError:
        return False
    return True


def test_a_joint_without_robust_kernel_keeps_the_largest_error_the_core_accepts():
    # joint 1: E = 9 is beyond its braking capability 8; joints 0 and 2 keep their errors.
    errors = ErrorBounds(ddq=[1.0, 9.0, 2.0])
    with pytest.raises(ValueError):
        robust_acc_bounds(0.0, 0.0, LIMITS, DT, errors)
    q, dq = random_states(300, seed=5)
    provider = bounds_provider("robust_viability", LIMITS, DT, errors)
    info = provider.with_info(q[0], dq[0])
    np.testing.assert_array_equal(info.lowered, [False, True, False])
    lowered = info.acc_error[1]
    assert accepted(1, ddq=lowered) and not accepted(1, ddq=lowered * (1 + 2e-9))
    # Just below the braking capability: the next states' box, 2 E dt wide in velocity,
    # must fit in the robust kernel, 2 sqrt((8 - E) (2.5 - E dt^2)) wide at the middle.
    largest = brentq(lambda e: (8.0 - e) * (2.5 - e * DT**2) - (e * DT) ** 2, 7.0, 8.0)
    assert lowered == pytest.approx(largest, rel=1e-8)
    np.testing.assert_array_equal(info.acc_error[[0, 2]], [1.0, 2.0])
    lb, ub = provider(q, dq)
    used = ErrorBounds(ddq=[1.0, lowered, 2.0])
    core_lb, core_ub = robust_acc_bounds(q, dq, LIMITS, DT, used)
    np.testing.assert_array_equal(lb, core_lb)
    np.testing.assert_array_equal(ub, core_ub)


def test_a_joint_refusing_even_zero_acceleration_error_gets_its_nominal_bounds():
    # joint 2 spans 1 rad: a position error of 0.6 rad leaves no robust kernel at all.
    errors = ErrorBounds(ddq=0.5, q=[0.0, 0.0, 0.6])
    assert not accepted(2, ddq=0.0, q=0.6)
    q, dq = random_states(300, seed=6)
    provider = bounds_provider("robust_viability", LIMITS, DT, errors)
    lb, ub = provider(q, dq)
    nominal_lb, nominal_ub = acc_bounds(q, dq, LIMITS, DT)
    np.testing.assert_array_equal(lb[:, 2], nominal_lb[:, 2])
    np.testing.assert_array_equal(ub[:, 2], nominal_ub[:, 2])
    robust_lb, robust_ub = robust_acc_bounds(q, dq, LIMITS, DT, ErrorBounds(ddq=[0.5, 0.5, 0.0]))
    np.testing.assert_array_equal(lb, robust_lb)
    np.testing.assert_array_equal(ub, robust_ub)
    info = provider.with_info(q[0], dq[0])
    np.testing.assert_array_equal(info.lowered, [False, False, True])
    np.testing.assert_array_equal(info.acc_error, [0.5, 0.5, 0.0])


@pytest.mark.parametrize("refused", [False, True], ids=["kernel", "no kernel"])
@pytest.mark.parametrize("field", ["q", "dq"])
def test_a_non_finite_state_is_an_error_not_a_missing_kernel(refused, field):
    # With or without a robust kernel for E, a NaN state raises the core's state error
    # naming it; it never lowers the errors of the joint.
    errors = ErrorBounds(ddq=[1.0, 9.0 if refused else 2.0, 2.0])
    state = {"q": np.zeros(3), "dq": np.zeros(3)}
    state[field][2] = np.nan
    provider = bounds_provider("robust_viability", LIMITS, DT, errors)
    for call in (provider.with_info, partial(admissible_errors, LIMITS, DT, errors)):
        with pytest.raises(InvalidStateError) as caught:
            call(state["q"], state["dq"])
        assert (caught.value.field, caught.value.joint) == (field, 2)


def test_only_the_refusal_of_a_robust_kernel_lowers_the_errors():
    # Errors of the wrong length are the caller's error, not a reason to bisect.
    provider = bounds_provider("robust_viability", LIMITS, DT, ErrorBounds(ddq=[9.0, 1.0]))
    with pytest.raises(InvalidErrorBoundsError) as caught:
        provider(np.zeros(3), np.zeros(3))
    assert caught.value.field == "ddq"


def test_errors_are_refused_by_the_methods_without_them():
    with pytest.raises(ValueError, match="error model"):
        bounds_provider("viability", LIMITS, DT, ErrorBounds(ddq=1.0))
    assert parse_method("robust_viability_x2") == ("robust_viability", 2)
    with pytest.raises(ValueError):
        parse_method("robust_x2")


def test_later_steps_reuse_the_admitted_error_without_bisection(monkeypatch):
    calls = []
    original = check_robust_kernel

    def counting(*args):
        calls.append(args)
        return original(*args)

    monkeypatch.setattr("controllers.robust.providers.check_robust_kernel", counting)
    provider = bounds_provider("robust_viability", LIMITS, DT, lambda q, dq: ErrorBounds(ddq=9.0))
    q, dq = random_states(2, seed=7)
    first = provider.with_info(q[0], dq[0])
    bisection = len(calls)
    second = provider.with_info(q[1], dq[1])
    assert bisection > BISECTION_STEPS and len(calls) - bisection < bisection / 3
    np.testing.assert_array_equal(first.acc_error, second.acc_error)
    np.testing.assert_array_equal(second.lowered, [False, True, False])


def test_tightened_viability_is_algorithm_3_moved_inward_by_the_error():
    limits = JointLimits(np.array([-2.0, -1.0]), np.array([2.0, 1.0]), 2.0, 12.0)
    errors = ErrorBounds(ddq=np.array([0.6, 1.2]))
    rng = np.random.default_rng(3)
    q, dq = rng.uniform(-0.9, 0.9, 2), rng.uniform(-1.0, 1.0, 2)
    tightened = bounds_provider("tightened_viability", limits, 0.01, errors)
    lb, ub = tightened.raw(q, dq)
    nominal_lb, nominal_ub = bounds_provider("viability", limits, 0.01).raw(q, dq)
    np.testing.assert_array_equal(lb, nominal_lb + errors.ddq)
    np.testing.assert_array_equal(ub, nominal_ub - errors.ddq)
    assert bounds_provider("tightened_viability_x2", limits, 0.01, errors).dt == 0.02
    with pytest.raises(ValueError, match="takes no error model"):
        bounds_provider("viability", limits, 0.01, errors)
