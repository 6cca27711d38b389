"""The jerk-limited settling bounds (``settle=True`` of core.jerk.bounds) against references.

The references are in jerk_reference.py (a cone program of the upper side that ends at rest
without reversing, and the closed-loop checker); the stop family's sums are checked against
the stop built step by step.
"""

from __future__ import annotations

import math

import jerk_reference as ref
import numpy as np
import pytest
from core_support import limits_of

import core

#: ``(joint, dt)``: FR3-like joints at 1 kHz with ramps of 4, 10 and 20 steps, and a small
#: asymmetric joint (ramp of about 5 steps at 100 Hz).
SETS = {
    "fr3": (ref.JerkJoint(-1.0, 1.0, 2.0, 10.0, -10.0, 5000.0), 1e-3),
    "fr3_ramp10": (ref.JerkJoint(-1.0, 1.0, 1.0, 10.0, -10.0, 2000.0), 1e-3),
    "fr3_ramp20": (ref.JerkJoint(-1.0, 1.0, 1.0, 10.0, -10.0, 1000.0), 1e-3),
    "small": (ref.JerkJoint(0.0, 0.05, 0.3, 6.0, -10.0, 300.0), 0.01),
}


#: The least mean width ratio to the exact interval near the limits. The small joint's 30 %
#: of range (0.015 rad) is about 50 of its ramp units (``s dt^2 = 3e-4`` rad) and its stops
#: from ``dq_max`` about 15: the settling layer at the boundary, a few ramp units wide, is a
#: larger part of those states (measured 0.978; 0.984 where both intervals are non-empty).
MEAN_WIDTH_RATIO = {"fr3": 0.99, "fr3_ramp10": 0.99, "fr3_ramp20": 0.99, "small": 0.97}


def scale(joint: ref.JerkJoint) -> float:
    return joint.ddq_max - joint.ddq_min


def near_limit_states(rng: np.random.Generator, joint: ref.JerkJoint, size: int) -> np.ndarray:
    """``(size, 3)`` states within 30 % of the range of a limit, moving either way."""
    span = joint.q_max - joint.q_min
    offset = 0.3 * span * rng.uniform(size=size)
    q = np.where(rng.uniform(size=size) < 0.5, joint.q_max - offset, joint.q_min + offset)
    dq = joint.dq_max * rng.uniform(-1.0, 1.0, size=size)
    ddq = rng.uniform(joint.ddq_min, joint.ddq_max, size=size)
    return np.stack([q, dq, ddq], axis=1)


def test_stop_sums_match_the_stop_built_step_by_step():
    """The closed forms of the family ``a_k = max(a - k, -b, k - c)`` (ramp units)."""
    from core.jerk.kernel.settle import stop_sums

    rng = np.random.default_rng(3)
    for _ in range(2000):
        b = rng.uniform(0.3, 12.0)
        a = rng.uniform(-b, 12.0)
        c = abs(a) + rng.uniform(0.0, 30.0)
        stop = [a] + [max(a - k, -b, k - c) for k in range(1, math.floor(c) + 1)]
        n, v = len(stop), -sum(stop)
        x = n * v + sum((n - k - 0.5) * ak for k, ak in enumerate(stop))
        total, displacement = stop_sums(a, c, b)
        size = sum((k + 1.0) * abs(ak) for k, ak in enumerate(stop))  # of the moment's terms
        assert total == pytest.approx(sum(stop), rel=0, abs=1e-12 * size)
        assert displacement == pytest.approx(x, rel=0, abs=1e-12 * size)


def test_the_stop_displacement_is_non_decreasing_in_the_command():
    """Monotonicity of ``X(a)``, which makes the settling commands an interval."""
    from core.jerk.kernel.settle import stop_displacement_of

    rng = np.random.default_rng(4)
    for _ in range(200):
        b, v = rng.uniform(0.3, 10.0), rng.uniform(-5.0, 40.0)
        grid = np.linspace(-b, 10.0, 301)
        x = np.array([stop_displacement_of(a, v, b) for a in grid])
        finite = x[np.isfinite(x)]
        assert np.all(np.diff(finite) >= -1e-9 * (1.0 + np.abs(finite[1:])))
        # no stop (-inf) only below the commands that have one
        assert np.all(np.isfinite(x[np.argmax(np.isfinite(x)) :]))


@pytest.mark.parametrize("name", SETS)
def test_the_upper_end_is_the_largest_command_that_settles(name):
    """Against the cone program of the upper side (rest at a sample, no reversal), on states
    moving toward ``q_max`` within about a stop of it, in a 2-joint call with a small joint."""
    joint, dt = SETS[name]
    other = SETS["small"][0] if name != "small" else SETS["fr3"][0]
    limits = limits_of(joint, other)
    step = joint.dddq_max * dt
    ramp = math.ceil(scale(joint) / step)
    horizon = math.ceil(joint.dq_max / (-joint.ddq_min * dt)) + 2 * ramp + 20
    rng = np.random.default_rng(5)
    tol = 1e-6 * scale(joint)
    compared = 0
    for _ in range(24):
        dq = joint.dq_max * rng.uniform(0.0, 1.0)
        reach = (
            dq * dq / (-2.0 * joint.ddq_min)
            + 2.0 * ramp * dt * dq
            + 1e-4 * (joint.q_max - joint.q_min)
        )
        q = joint.q_max - reach * rng.uniform(0.0, 1.3)
        ddq = rng.uniform(joint.ddq_min, joint.ddq_max)
        expected = ref.settling_upper_bound(joint, q, dq, ddq, dt, horizon)
        state = ([q, 0.5 * (other.q_min + other.q_max)], [dq, 0.0], [ddq, 0.0])
        info = core.jerk_acc_bounds_with_info(*state, limits, dt, settle=True)
        upper = float(np.min(info.upper[:, 0]))
        if expected is None:
            # no stop without reversal: the commands without a stop of the family are left
            # to the exact constraints
            exact = core.jerk_acc_bounds_with_info(*state, limits, dt)
            assert upper <= float(np.min(exact.upper[:, 0])) + tol
            continue
        assert upper == pytest.approx(expected, abs=tol), (q, dq, ddq)
        compared += 1
    print(f"{name}: {compared} states compared")
    assert compared >= 6


def simulate(calculator, joint, dt, target, steps, start):
    """A PD toward ``target`` saturated by the settling bounds: states and commands."""
    x, v, prev = start
    commands, states = [], []
    for _ in range(steps):
        lb, ub, repaired = np.empty(1), np.empty(1), np.zeros(1, dtype=bool)
        calculator(np.array([x]), np.array([v]), np.array([prev]), out=(lb, ub), repaired=repaired)
        assert not repaired[0], (x, v, prev)
        a = float(np.clip(400.0 * (target - x) - 40.0 * v, lb[0], ub[0]))
        commands.append(a)
        x, v, prev = x + v * dt + 0.5 * a * dt * dt, v + a * dt, a
        states.append((x, v, prev))
    return commands, states


@pytest.mark.parametrize("name", SETS)
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_saturating_the_bound_comes_to_rest_at_the_limit(name, side):
    joint, dt = SETS[name]
    limits = limits_of(joint)
    calculator = core.JerkAccBoundsCalculator(limits, dt, settle=True)
    span = joint.q_max - joint.q_min
    limit = joint.q_max if side > 0 else joint.q_min
    target = limit + side * 0.5 * span
    start = (0.5 * (joint.q_min + joint.q_max), -side * 0.3 * joint.dq_max, 0.0)
    commands, states = simulate(calculator, joint, dt, target, 3000, start)
    worst = ref.closed_loop_violations(joint, *start, commands, dt)
    assert max(worst.values()) <= 1e-9, worst
    x, v, a = states[-1]
    assert abs(a) <= 1e-9 * joint.ddq_max
    assert abs(v) <= 1e-9 * joint.dq_max
    assert abs(x - limit) <= 1e-6 * span
    # it stays there
    assert all(
        abs(s[0] - limit) <= 1e-6 * span and abs(s[2]) <= 1e-9 * joint.ddq_max
        for s in states[-200:]
    )


@pytest.mark.parametrize("name", SETS)
def test_inside_the_exact_interval_and_nearly_as_wide(name):
    """Inclusion in the exact jerk interval, and the mean width ratio near the limits."""
    joint, dt = SETS[name]
    limits = limits_of(joint)
    states = near_limit_states(np.random.default_rng(6), joint, 20000)
    q, dq, ddq = (states[:, i : i + 1] for i in range(3))
    exact = core.jerk_acc_bounds_with_info(q, dq, ddq, limits, dt)
    settle = core.jerk_acc_bounds_with_info(q, dq, ddq, limits, dt, settle=True)
    viable = ~exact.repaired
    tol = 1e-9 * scale(joint)
    assert np.all(settle.lb[viable] >= exact.lb[viable] - tol)
    assert np.all(settle.ub[viable] <= exact.ub[viable] + tol)
    width = exact.ub - exact.lb
    wide = viable & (width > 0.0)
    ratio = np.where(settle.repaired, 0.0, (settle.ub - settle.lb) / np.where(wide, width, 1.0))
    mean = float(np.mean(ratio[wide]))
    print(f"{name}: mean width ratio {mean:.6f} over {int(wide.sum())} states")
    assert mean >= MEAN_WIDTH_RATIO[name]


@pytest.mark.parametrize("name", SETS)
def test_every_command_of_the_interval_leaves_a_non_empty_interval(name):
    """Invariance: commands anywhere in the settling interval (ends included)."""
    joint, dt = SETS[name]
    limits = limits_of(joint)
    calculator = core.JerkAccBoundsCalculator(limits, dt, settle=True)
    rng = np.random.default_rng(8)
    starts = near_limit_states(rng, joint, 400)
    info = calculator.with_info(starts[:, :1], starts[:, 1:2], starts[:, 2:])
    starts = starts[~info.repaired[:, 0]][:6]
    for q, dq, ddq in starts:
        x, v, prev = q, dq, ddq
        commands = []
        for _ in range(400):
            bounds = calculator.with_info(np.array([x]), np.array([v]), np.array([prev]))
            assert not bounds.repaired[0], (x, v, prev)
            lb, ub = bounds.lb[0], bounds.ub[0]
            a = float(rng.choice([lb, ub, rng.uniform(lb, ub)]))
            commands.append(a)
            x, v, prev = x + v * dt + 0.5 * a * dt * dt, v + a * dt, a
        worst = ref.closed_loop_violations(joint, q, dq, ddq, commands, dt)
        assert max(worst.values()) <= 1e-9, worst


def test_settle_false_is_the_exact_bounds_bit_for_bit():
    joints = [SETS[name][0] for name in ("fr3", "fr3_ramp20")]
    limits, dt = limits_of(*joints), 1e-3
    states = np.concatenate(
        [ref.random_jerk_states(np.random.default_rng(9), j, 3000) for j in joints], axis=1
    )
    q, dq, ddq = states[:, 0::3], states[:, 1::3], states[:, 2::3]
    default = core.jerk_acc_bounds_with_info(q, dq, ddq, limits, dt)
    explicit = core.jerk_acc_bounds_with_info(q, dq, ddq, limits, dt, settle=False)
    for field in ("lb", "ub", "lower", "upper", "repaired"):
        np.testing.assert_array_equal(getattr(default, field), getattr(explicit, field))
    calculator = core.JerkAccBoundsCalculator(limits, dt, settle=False)
    for got, want in zip(
        calculator(q, dq, ddq), core.jerk_acc_bounds(q, dq, ddq, limits, dt), strict=True
    ):
        np.testing.assert_array_equal(got, want)
    settle = core.jerk_acc_bounds(q, dq, ddq, limits, dt, settle=True)
    differs = not (np.array_equal(settle[0], default.lb) and np.array_equal(settle[1], default.ub))
    assert differs  # the cache is keyed by settle


@pytest.mark.parametrize("dddq_max", [np.inf, 1e9])
def test_a_one_step_ramp_is_the_nominal_settling_bound(dddq_max):
    """``s >= ddq_max - ddq_min``: ``acc_bounds(..., settle=True)`` (bit for bit at ``inf``)."""
    joint = SETS["fr3"][0]
    limits = limits_of(joint).with_jerk_limits(dddq_max)
    dt = 1e-3
    states = ref.random_jerk_states(np.random.default_rng(10), joint, 5000)
    q, dq, ddq = states[:, :1], states[:, 1:2], states[:, 2:]
    lb, ub = core.jerk_acc_bounds(q, dq, ddq, limits, dt, settle=True)
    nominal = core.acc_bounds(q, dq, limits.without_jerk_limits(), dt, settle=True)
    if np.isinf(dddq_max):
        np.testing.assert_array_equal(lb, nominal[0])
        np.testing.assert_array_equal(ub, nominal[1])
    else:  # the window (a 1e6 wide one here) leaves the nominal interval as it is
        np.testing.assert_allclose(lb, nominal[0], rtol=0, atol=1e-12 * scale(joint))
        np.testing.assert_allclose(ub, nominal[1], rtol=0, atol=1e-12 * scale(joint))


@pytest.mark.parametrize("name", SETS)
def test_extreme_states_give_finite_bounds(name):
    joint, dt = SETS[name]
    limits = limits_of(joint)
    values = np.array([-1e300, -1e10, -1.0, 0.0, 1e-300, 1.0, 1e10, 1e300])
    q, dq, ddq = (g.reshape(-1, 1) for g in np.meshgrid(values, values, values))
    info = core.jerk_acc_bounds_with_info(q, dq, ddq, limits, dt, settle=True)
    assert np.all(np.isfinite(info.lb)) and np.all(np.isfinite(info.ub))
    assert np.all(info.lb <= info.ub)


def test_settle_must_be_a_boolean():
    limits, dt = limits_of(SETS["fr3"][0]), 1e-3
    with pytest.raises(TypeError, match="settle"):
        core.jerk_acc_bounds(0.0, 0.0, 0.0, limits, dt, settle="false")
    with pytest.raises(TypeError, match="settle"):
        core.jerk_acc_bounds_with_info(0.0, 0.0, 0.0, limits, dt, settle=1)
    with pytest.raises(TypeError, match="settle"):
        core.JerkAccBoundsCalculator(limits, dt, settle=None)
