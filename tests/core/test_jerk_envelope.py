"""The jerk-limited bounds with a velocity envelope (core.jerk.kernel.envelope) against the
step-by-step greedy simulation of verify.models.jerk_limited.envelope_greedy, and the
envelope's bound on one side against a bisection of its own check."""

from __future__ import annotations

import numpy as np
import pytest

import core
from controllers.franka_limits import FR3, fr3_limits
from core import InvalidLimitsError, JerkConstraint, JointLimits, VelocityEnvelope
from core.jerk.kernel.envelope import admits, envelope_upper
from verify.models.jerk_limited.envelope_greedy import (
    EnvelopeJoint,
    greedy_envelope_interval,
    horizon_steps,
    upper_side_holds,
)

DT = 1e-3


def hidden_sets() -> list[JointLimits]:
    """FR3-like limits with envelopes drawn around the FR3's (asymmetric accelerations)."""
    rng = np.random.default_rng(20261225)
    fr3 = fr3_limits()
    e = fr3.velocity_envelope
    assert e is not None
    sets = []
    for _ in range(3):
        v_max = e.v_max * rng.uniform(0.7, 1.3, 7)
        envelope = VelocityEnvelope(
            v_max,
            rng.uniform(0.05, 0.45, 7),
            rng.uniform(2.0, 20.0, 7),
            e.q_upper,
            e.q_lower,
            rng.uniform(0.0, 2e-3, 7),
        )
        ddq_max = rng.uniform(6.0, 14.0, 7)
        sets.append(
            JointLimits(
                fr3.q_min,
                fr3.q_max,
                v_max * rng.uniform(0.9, 1.1, 7),
                ddq_max,
                -ddq_max * rng.uniform(0.7, 1.4, 7),
                rng.uniform(2500.0, 8000.0, 7),
                velocity_envelope=envelope,
            )
        )
    return sets


def reference_joint(limits: JointLimits, shape: tuple[int, ...]) -> EnvelopeJoint:
    e = limits.velocity_envelope
    assert e is not None
    values = (
        limits.q_min, limits.q_max, limits.dq_max, limits.ddq_max, limits.ddq_min,
        limits.dddq_max, e.v_max, e.offset, e.decel, e.q_upper, e.q_lower, e.margin,
    )  # fmt: skip
    return EnvelopeJoint(*(np.broadcast_to(v, shape) for v in values))


def envelope_states(limits: JointLimits, n: int, seed: int) -> tuple[np.ndarray, ...]:
    """States near a limit with velocities near its envelope (inside and beyond it)."""
    rng = np.random.default_rng(seed)
    e = limits.velocity_envelope
    assert e is not None
    side = rng.choice([-1.0, 1.0], size=(n, 1))
    dist = rng.uniform(0.0, 0.6, size=(n, 7)) ** 2
    q = np.where(side > 0, limits.q_max - dist, limits.q_min + dist)
    edge = np.where(side > 0, e.upper(q), -e.lower(q))
    dq = side * (edge - rng.uniform(-0.02, 0.1, (n, 7)))
    ddq_prev = rng.uniform(limits.ddq_min, limits.ddq_max, (n, 7))
    return q, dq, ddq_prev


@pytest.mark.parametrize("index", range(3))
def test_bounds_equal_the_greedy_simulation_on_hidden_sets(index: int) -> None:
    limits = hidden_sets()[index]
    q, dq, ddq_prev = envelope_states(limits, 60, seed=index)
    info = core.jerk_acc_bounds_with_info(q, dq, ddq_prev, limits, DT)
    lower, upper, saveable = greedy_envelope_interval(
        q, dq, ddq_prev, reference_joint(limits, q.shape), DT
    )
    np.testing.assert_array_equal(info.repaired, ~saveable)
    assert 0.2 < saveable.mean() < 0.95  # both kinds of states are drawn
    scale = limits.ddq_max - limits.ddq_min
    tol = 1e-6 * np.broadcast_to(scale, q.shape)[saveable]
    assert np.all(np.abs(info.lb - lower)[saveable] <= tol)
    assert np.all(np.abs(info.ub - upper)[saveable] <= tol)
    # the envelope's square-root layer sets some of these bounds
    constant = limits.with_velocity_envelope(None)
    _, ub_constant = core.jerk_acc_bounds(q, dq, ddq_prev, constant, DT)
    assert np.any((ub_constant - info.ub > 1e-6) & saveable)


def test_without_a_jerk_limit_the_bounds_equal_the_greedy_simulation() -> None:
    """``dddq_max=None`` with an envelope (Algorithm 3's model: greedy braking is ``a_0``,
    then ``ddq_min``): the same unsaveable states and bounds as the reference."""
    limits = fr3_limits().with_jerk_limits(None)
    q, dq, ddq_prev = envelope_states(fr3_limits(), 60, seed=4)
    info = core.jerk_acc_bounds_with_info(q, dq, ddq_prev, limits, DT)
    lower, upper, saveable = greedy_envelope_interval(
        q, dq, ddq_prev, reference_joint(limits, q.shape), DT
    )
    np.testing.assert_array_equal(info.repaired, ~saveable)
    assert 0.2 < saveable.mean() < 0.95
    assert np.all(np.abs(info.lb - lower)[saveable] <= 1e-6 * 20.0)
    assert np.all(np.abs(info.ub - upper)[saveable] <= 1e-6 * 20.0)


def test_wide_open_envelope_gives_the_jerk_bounds_bit_for_bit() -> None:
    base = JointLimits(FR3.q_min, FR3.q_max, FR3.dq_max, FR3.ddq_max, dddq_max=FR3.dddq_max)
    envelope = VelocityEnvelope(base.dq_max, 0.0, 1e12, base.q_max, base.q_min, 0.0)
    limits = base.with_velocity_envelope(envelope)
    rng = np.random.default_rng(3)
    q = rng.uniform(base.q_min, base.q_max, (400, 7))
    q[:100] = base.q_max - rng.uniform(0.0, 0.05, (100, 7))
    dq = rng.uniform(-1.2, 1.2, (400, 7)) * base.dq_max
    ddq_prev = rng.uniform(-10.0, 10.0, (400, 7))
    expected = core.jerk_acc_bounds_with_info(q, dq, ddq_prev, base, DT)
    got = core.jerk_acc_bounds_with_info(q, dq, ddq_prev, limits, DT)
    np.testing.assert_array_equal(got.lb, expected.lb)
    np.testing.assert_array_equal(got.ub, expected.ub)
    np.testing.assert_array_equal(got.repaired, expected.repaired)


def test_envelope_matches_libfranka_numbers() -> None:
    e = fr3_limits().velocity_envelope
    assert e is not None
    # joint 2, 0.2 rad inside the README's position limit: sqrt(2 * 2.585 * 0.2081) - 0.2 - 1e-3
    q = np.array(FR3.q_max) - 0.2
    assert e.upper(q)[1] == pytest.approx(np.sqrt(2 * 2.585 * (1.7918 - 1.5837)) - 0.201)
    assert e.upper(q)[1] == pytest.approx(0.836, abs=1e-3)
    # far from the limits: V - margin; in the layer and beyond the limit: -margin
    np.testing.assert_allclose(e.upper(np.array([0, 0, 0, -1.6, 0, 2.5, 0.0])), e.v_max - 1e-3)
    np.testing.assert_allclose(e.upper(e.q_upper - 1e-4), -1e-3)
    np.testing.assert_allclose(e.upper(e.q_upper + 0.1), -1e-3)
    np.testing.assert_allclose(e.lower(e.q_lower), 1e-3)
    np.testing.assert_allclose(e.lower(-q), -e.mirrored().upper(q))


def test_models_that_ignore_the_envelope_refuse_it() -> None:
    limits = fr3_limits()
    q = np.array([0, 0, 0, -1.6, 0, 2.5, 0.0])
    with pytest.raises(InvalidLimitsError) as err:
        core.acc_bounds(q, np.zeros(7), limits.without_jerk_limits(), DT)
    assert err.value.field == "velocity_envelope"
    for call in (
        lambda: core.JerkAccBoundsCalculator(limits, DT, settle=True),
        lambda: core.jerk_acc_bounds(q, np.zeros(7), np.zeros(7), limits, DT, settle=True),
    ):
        with pytest.raises(InvalidLimitsError, match="settle") as err:
            call()
        assert err.value.field == "velocity_envelope"
    assert limits.mirrored().mirrored() == limits
    assert limits != limits.with_velocity_envelope(None)


def closed_loop(limits: JointLimits, bounds: JointLimits, target: np.ndarray) -> dict[str, float]:
    """PD (kp 1000, kd 63) toward ``target`` at 1 kHz for 3 s, commands clipped into the
    bounds computed for ``bounds``; the violations of ``limits`` (envelope at the samples,
    position in continuous time, acceleration, jerk)."""
    e = limits.velocity_envelope
    assert e is not None
    q = 0.5 * (limits.q_min + limits.q_max)
    dq, a_prev = np.zeros(7), np.zeros(7)
    worst = dict.fromkeys(("envelope", "position", "acceleration", "jerk"), 0.0)
    for _ in range(3000):
        lb, ub = core.jerk_acc_bounds(q, dq, a_prev, bounds, DT)
        a = np.clip(1000.0 * (target - q) - 63.0 * dq, lb, ub)
        q1, dq1 = q + dq * DT + 0.5 * a * DT**2, dq + a * DT
        turning = (dq > 0) != (dq1 > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            apex = np.where(turning & (a != 0), q - dq * dq / (2 * a), q)
        hi, lo = np.maximum.reduce([q, q1, apex]), np.minimum.reduce([q, q1, apex])
        worst["position"] = max(
            worst["position"], float(np.max(hi - limits.q_max)), float(np.max(limits.q_min - lo))
        )
        envelope = max(np.max(dq1 - e.upper(q1)), np.max(e.lower(q1) - dq1))
        worst["envelope"] = max(worst["envelope"], float(envelope))
        worst["acceleration"] = max(worst["acceleration"], float(np.max(np.abs(a) - 10.0)))
        jerk = np.max(np.abs(a - a_prev) - limits.dddq_max * DT)
        worst["jerk"] = max(worst["jerk"], float(jerk))
        q, dq, a_prev = q1, dq1, a
    return worst


@pytest.mark.parametrize("toward", ["upper", "lower"])
def test_closed_loop_never_leaves_the_envelope(toward: str) -> None:
    limits = fr3_limits()
    target = limits.q_max + 0.5 if toward == "upper" else limits.q_min - 0.5
    worst = closed_loop(limits, limits, target)
    print("envelope bounds", toward, worst)
    assert all(value <= 1e-9 for value in worst.values())
    constant = closed_loop(limits, limits.with_velocity_envelope(None), target)
    print("constant-limit bounds", toward, constant)
    assert constant["envelope"] > 0.1  # the constant limits leave the envelope


def test_one_sided_sets_near_the_layer_are_intervals() -> None:
    """Within ``3 h`` of ``q_upper`` (``h = offset^2 / (2 decel)``, the layer where ``upper`` is
    clamped to ``-margin``) the commands whose simulated greedy braking keeps the upper side
    form a prefix of the window: no admissible command above an inadmissible one."""
    limits = fr3_limits()
    e = limits.velocity_envelope
    assert e is not None
    rng = np.random.default_rng(7)
    n = 40
    q = limits.q_max - rng.uniform(0.0, 3.0, (n, 7)) * e.offset**2 / (2.0 * e.decel)
    dq = e.upper(q) - rng.uniform(-0.01, 0.03, (n, 7))
    a_prev = rng.uniform(-10.0, 10.0, (n, 7))
    joint = reference_joint(limits, q.shape)
    steps = horizon_steps(joint, dq, DT)
    lo, hi = np.maximum(a_prev - 5.0, -10.0), np.minimum(a_prev + 5.0, 10.0)
    holds = np.stack(
        [
            upper_side_holds(q, dq, lo + (hi - lo) * t, joint, DT, steps)
            for t in np.linspace(0, 1, 41)
        ]
    )
    assert holds.any() and not holds.all()
    assert not np.any(np.diff(holds.astype(int), axis=0) > 0)


@pytest.mark.parametrize("end", ["lb", "ub"])
def test_applying_an_end_every_step_keeps_every_limit(end: str) -> None:
    """From saveable FR3 states near the envelope, commanding ``lb`` (or ``ub``) at every
    step for 1 s keeps the envelope and the position limits: the ends have continuations.
    Repairs may occur where the interval has shrunk to one point (rounding ties)."""
    limits = fr3_limits()
    e = limits.velocity_envelope
    assert e is not None
    q, dq, a_prev = envelope_states(limits, 20, seed=11)
    saveable = ~core.jerk_acc_bounds_with_info(q, dq, a_prev, limits, DT).repaired
    worst = 0.0
    for _ in range(1000):
        lb, ub = core.jerk_acc_bounds(q, dq, a_prev, limits, DT)
        a = ub if end == "ub" else lb
        q1, dq1 = q + dq * DT + 0.5 * a * DT**2, dq + a * DT
        violation = np.maximum.reduce(
            [
                dq1 - e.upper(q1),
                e.lower(q1) - dq1,
                np.maximum(q, q1) - limits.q_max,
                limits.q_min - np.minimum(q, q1),
            ]
        )
        worst = max(worst, float(np.max(violation[saveable])))
        q, dq, a_prev = q1, dq1, a
    assert saveable.sum() > 50
    assert worst <= 1e-9


def bisected_upper(args: tuple[float, ...], lo: float, hi: float) -> float:
    """The largest command of ``[lo, hi]`` that ``admits`` accepts, by bisection to adjacent
    floats (``+-inf`` as :func:`envelope_upper`)."""
    if admits(*args[:2], hi, *args[2:]):
        return np.inf
    if not admits(*args[:2], lo, *args[2:]):
        return -np.inf
    while True:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            return lo
        if admits(*args[:2], mid, *args[2:]):
            lo = mid
        else:
            hi = mid


def test_the_root_iteration_equals_a_bisection_of_its_check() -> None:
    """On FR3-like joints near the envelope (one side, physical units), the bound of the root
    iteration is admitted by the check and equals the largest command a bisection of the same
    check admits, to 2e-12 of the acceleration range (the check's own rounding near its
    boundary)."""
    limits = hidden_sets()[0]
    e = limits.velocity_envelope
    assert e is not None
    q, dq, a_prev = envelope_states(limits, 100, seed=5)
    side = np.sign(dq)
    s = limits.dddq_max * DT
    finite = 0
    for index in np.ndindex(q.shape):
        j = index[1]
        up = side[index] > 0
        acc, brake = (limits.ddq_max[j], -limits.ddq_min[j])[:: 1 if up else -1]
        a = a_prev[index] * side[index]
        lo, hi = max(a - s[j], -brake), min(a + s[j], acc)
        d = e.q_upper[j] - q[index] if up else q[index] - e.q_lower[j]
        c = e.offset[j] + e.margin[j]
        args = (d, abs(dq[index]), s[j], brake, DT, c, e.decel[j], e.margin[j])
        got = envelope_upper(*args[:2], lo, hi, *args[2:])
        expected = bisected_upper(args, lo, hi)
        if np.isfinite(expected):
            finite += 1
            assert admits(*args[:2], got, *args[2:])
            assert abs(got - expected) <= 2e-12 * (acc + brake)
        else:
            assert got == expected
    assert finite > 50


def test_the_calculator_with_an_envelope_computes_the_same_bits_on_every_path() -> None:
    """The calculator for limits with an envelope: one state (with and without
    ``repaired=``), a batch, ``with_info`` and the function forms agree bit for bit."""
    limits = fr3_limits()
    q, dq, a_prev = envelope_states(limits, 30, seed=8)
    calculator = core.JerkAccBoundsCalculator(limits, DT)
    info = calculator.with_info(q, dq, a_prev)
    lb, ub = calculator(q, dq, a_prev)
    np.testing.assert_array_equal(lb, info.lb)
    np.testing.assert_array_equal(ub, info.ub)
    function = core.jerk_acc_bounds_with_info(q, dq, a_prev, limits, DT)
    np.testing.assert_array_equal(function.upper, info.upper)
    assert info.repaired.any() and not info.repaired.all()
    for i in range(q.shape[0]):
        out, mask = (np.empty(7), np.empty(7)), np.empty(7, dtype=bool)
        calculator(q[i].copy(), dq[i].copy(), a_prev[i].copy(), out=out, repaired=mask)
        np.testing.assert_array_equal(out[0], info.lb[i])
        np.testing.assert_array_equal(out[1], info.ub[i])
        np.testing.assert_array_equal(mask, info.repaired[i])


@pytest.mark.parametrize("index", range(4))
def test_no_state_in_range_has_both_sides_binding(index: int) -> None:
    """The theorem of docs/velocity_envelope.md section 2 on the FR3 and the hidden sets: its
    conditions hold, and on states in and around the envelope, a side binds (its bound strictly
    inside the window) only where (A) the velocity and (B) the position say it may, so no state
    in range is a conflict."""
    limits = [fr3_limits(), *hidden_sets()][index]
    e = limits.velocity_envelope
    assert e is not None
    s, up, brake = limits.dddq_max * DT, limits.ddq_max, -limits.ddq_min
    rho_up, rho_lo = DT * up * (up / s + 1.0), DT * brake * (brake / s + 1.0)
    w = rho_up + rho_lo + e.margin
    n = np.maximum(np.ceil((up + brake) / s), 1.0)
    x_up, x_lo = w * (n * DT + w / (2.0 * brake)), w * (n * DT + w / (2.0 * up))
    h = (w + e.offset + e.margin) ** 2 / (2.0 * e.decel)
    top = np.minimum(limits.q_max, e.q_upper - h)
    bottom = np.maximum(limits.q_min, e.q_lower + h)
    assert np.all(w <= np.minimum(limits.dq_max, e.v_max - e.margin))
    assert np.all(top - bottom >= x_up + x_lo)
    q, dq, a_prev = envelope_states(limits, 400, seed=30 + index)
    rng = np.random.default_rng(index)
    q = np.concatenate([q, rng.uniform(limits.q_min, limits.q_max, (400, 7))])
    dq = np.concatenate([dq, rng.uniform(-0.1, 0.1, (400, 7))])
    a_prev = np.concatenate([a_prev, rng.uniform(limits.ddq_min, limits.ddq_max, (400, 7))])
    info = core.jerk_acc_bounds_with_info(q, dq, a_prev, limits, DT)
    window, acceleration = JerkConstraint.WINDOW, JerkConstraint.ACCELERATION
    w_lo = np.maximum(info.lower[window], info.lower[acceleration])
    w_hi = np.minimum(info.upper[window], info.upper[acceleration])
    in_range = (q >= limits.q_min) & (q <= limits.q_max) & (w_lo <= w_hi)
    upper_binds = in_range & (info.upper.min(axis=0) < w_hi)
    lower_binds = in_range & (info.lower.max(axis=0) > w_lo)
    assert upper_binds.sum() > 100 and lower_binds.sum() > 100
    assert np.all(dq[lower_binds] <= np.broadcast_to(rho_lo + e.margin, q.shape)[lower_binds])
    assert np.all(dq[upper_binds] >= -np.broadcast_to(rho_up + e.margin, q.shape)[upper_binds])
    slow_up = upper_binds & (dq <= rho_lo + e.margin)
    slow_lo = lower_binds & (dq >= -(rho_up + e.margin))
    assert slow_up.sum() > 10 and slow_lo.sum() > 10
    assert np.all(q[slow_up] > np.broadcast_to(top - x_up, q.shape)[slow_up])
    assert np.all(q[slow_lo] < np.broadcast_to(bottom + x_lo, q.shape)[slow_lo])
    assert not np.any(upper_binds & lower_binds)
