"""Robust bounds (core.robust): reduction, nesting, closed-loop safety, tightness, validation.

The references are independent of the code under test: an exact continuous-time simulator
of a step with a time-varying acceleration error (piecewise linear, so the position is a
cubic whose extrema are found from the roots of the velocity), and exact rational
arithmetic for the tightness argument. Deterministic under the ``ci`` profile.
"""

import core_reference as ref
import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from core import (
    AccBoundsCalculator,
    EmptyRobustKernelError,
    ErrorBounds,
    JointLimits,
    RobustAccBoundsCalculator,
    acc_bounds,
    acc_bounds_with_info,
    robust_acc_bounds,
    robust_acc_bounds_with_info,
    satisfies_discretization_condition,
    satisfies_robust_discretization_condition,
)

EPS = np.finfo(float).eps


def exponent(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False).map(lambda e: 10.0**e)


def unit():
    return st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False)


def limits_of(joint: ref.Joint) -> JointLimits:
    return JointLimits(joint.q_min, joint.q_max, joint.dq_max, joint.ddq_max, joint.ddq_min)


@st.composite
def joints(draw):
    """(joint, dt): span 1e-2..10, dq_max 1e-1..1e2, ddq_max 1..1e4, ratio 0.2..5, dt 1e-4..1e-1."""
    q_min = draw(st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False))
    span = draw(exponent(-2.0, 1.0))
    dq_max = draw(exponent(-1.0, 2.0))
    ddq_max = draw(exponent(0.0, 4.0))
    ratio = draw(st.sampled_from([1.0])) if draw(st.booleans()) else draw(exponent(-0.7, 0.7))
    dt = draw(exponent(-4.0, -1.0))
    return ref.Joint(q_min, q_min + span, dq_max, ddq_max, -ddq_max * ratio), dt


@st.composite
def error_fractions(draw):
    """Errors as fractions of the joint's natural scales (braking, braking dt^2, braking dt)."""
    return draw(unit()) * 0.5, draw(unit()) * 2.0, draw(unit()) * 1.0


def errors_for(joint: ref.Joint, dt: float, fractions) -> ErrorBounds:
    brake = min(joint.brake_up, joint.brake_down)
    f_acc, f_q, f_dq = fractions
    return ErrorBounds(f_acc * brake, f_q * brake * dt * dt, f_dq * brake * dt)


def state_in_box(joint: ref.Joint, a: float, b: float):
    """A state in (and a little beyond) the feasible box, for properties that hold anywhere."""
    span = joint.q_max - joint.q_min
    return joint.q_min - 0.1 * span + 1.2 * span * a, joint.dq_max * (2.4 * b - 1.2)


# --------------------------------------------------------------------------------------------
# Reduction to Algorithm 3 and nesting
# --------------------------------------------------------------------------------------------


def bitwise(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=float).view(np.int64)


@given(joints(), st.lists(st.tuples(unit(), unit()), min_size=1, max_size=8), st.booleans())
def test_zero_errors_give_algorithm_3_bit_for_bit(joint_dt, fractions, negative_zero):
    joint, dt = joint_dt
    limits = limits_of(joint)
    q, dq = np.array([state_in_box(joint, a, b) for a, b in fractions]).T
    if negative_zero:
        dq[0] = -0.0
    expected = acc_bounds(q[:, None], dq[:, None], limits, dt)
    got = robust_acc_bounds(q[:, None], dq[:, None], limits, dt, ErrorBounds())
    for e, g in zip(expected, got, strict=True):
        assert np.array_equal(bitwise(e), bitwise(g))
    nominal = acc_bounds_with_info(q[:, None], dq[:, None], limits, dt)
    robust = robust_acc_bounds_with_info(q[:, None], dq[:, None], limits, dt, ErrorBounds(0, 0, 0))
    for name in ("lb", "ub", "lower", "upper", "repaired"):
        assert np.array_equal(bitwise(getattr(nominal, name)), bitwise(getattr(robust, name)))


def rounding_scale(joint: ref.Joint, dt: float, q: float, dq: float) -> float:
    """A bound on the rounding of the per-constraint bounds (their inputs' magnitudes, scaled)."""
    position = max(abs(joint.q_min), abs(joint.q_max), abs(q)) + dt * abs(dq)
    return 1e-12 * (2.0 * position / dt**2 + abs(dq) / dt + joint.acc_scale)


@given(joints(), error_fractions(), error_fractions(), unit(), unit())
def test_intervals_shrink_as_errors_grow(joint_dt, small, extra, a, b):
    joint, dt = joint_dt
    limits = limits_of(joint)
    errors = errors_for(joint, dt, small)
    larger = errors_for(joint, dt, tuple(s + e for s, e in zip(small, extra, strict=True)))
    q, dq = state_in_box(joint, a, b)
    try:
        tight = robust_acc_bounds_with_info(q, dq, limits, dt, larger)
    except EmptyRobustKernelError:
        assume(False)
    loose = robust_acc_bounds_with_info(q, dq, limits, dt, errors)
    tol = rounding_scale(joint, dt, q, dq)
    assert np.all(tight.upper <= loose.upper + tol)
    assert np.all(tight.lower >= loose.lower - tol)
    if not (tight.repaired[0] or loose.repaired[0]):
        assert loose.lb[0] - tol <= tight.lb[0] <= tight.ub[0] <= loose.ub[0] + tol


def test_batches_broadcast_like_single_states():
    limits = JointLimits([-1.0, -2.0, 0.0], [1.0, 2.0, 0.5], [2.0, 3.0, 1.0], [10.0, 20.0, 5.0])
    errors = ErrorBounds([1.0, 2.0, 0.5], 1e-3, [0.01, 0.02, 0.0])
    rng = np.random.default_rng(5)
    q = rng.uniform(-1.0, 1.0, (4, 5, 3))
    dq = rng.uniform(-2.0, 2.0, (5, 3))
    lb, ub = robust_acc_bounds(q, dq, limits, 0.01, errors)
    assert lb.shape == ub.shape == (4, 5, 3) and np.all(np.isfinite(lb)) and np.all(lb <= ub)
    calculator = RobustAccBoundsCalculator(limits, 0.01, errors)
    for i in range(4):
        for j in range(5):
            one = calculator(q[i, j], dq[j])
            assert np.array_equal(one[0], lb[i, j]) and np.array_equal(one[1], ub[i, j])


# --------------------------------------------------------------------------------------------
# An exact simulator of one step with a bounded, time-varying acceleration error
# --------------------------------------------------------------------------------------------

SUBSTEPS = 4


def _linear_roots_in(c2, c1, c0, h):
    """Roots in (0, h) of ``c2 t^2 + c1 t + c0`` (vectorised), as two arrays with NaN fill."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = c1 * c1 - 4.0 * c2 * c0
        sq = np.sqrt(np.maximum(disc, 0.0))
        # Stable quadratic formula; a vanishing c2 leaves the linear root -c0 / c1.
        q = -0.5 * (c1 + np.copysign(sq, c1))
        quadratic = np.abs(c2) * h > 1e-12 * (np.abs(c1) + np.abs(c0) / h)
        r1 = np.where(quadratic, q / c2, -c0 / c1)
        r2 = np.where(quadratic, c0 / q, np.nan)
        ok = disc >= 0.0
        out = []
        for r in (r1, r2):
            out.append(np.where(ok & (r > 0.0) & (r < h), r, np.nan))
    return out


def true_step(q, dq, a, e_start, e_end, dt):
    """Integrate a step whose error is linear on each of SUBSTEPS sub-intervals.

    ``e_start``/``e_end`` have shape ``(SUBSTEPS, n)``: the error at both ends of each
    sub-interval. Returns the next state and the extrema of position and velocity over the
    step (ends, roots of the velocity, zeros of the acceleration).
    """
    h = dt / SUBSTEPS
    p_lo, p_hi = q.copy(), q.copy()
    v_lo, v_hi = dq.copy(), dq.copy()
    for i in range(SUBSTEPS):
        acc0 = a + e_start[i]
        slope = (e_end[i] - e_start[i]) / h

        def position(t, q=q, dq=dq, acc0=acc0, slope=slope):
            return q + dq * t + 0.5 * acc0 * t * t + slope * t * t * t / 6.0

        def velocity(t, dq=dq, acc0=acc0, slope=slope):
            return dq + acc0 * t + 0.5 * slope * t * t

        for t in _linear_roots_in(0.5 * slope, acc0, dq, h):
            p = np.where(np.isnan(t), q, position(np.nan_to_num(t)))
            p_lo, p_hi = np.minimum(p_lo, p), np.maximum(p_hi, p)
        with np.errstate(divide="ignore", invalid="ignore"):
            t_acc = np.where(slope != 0.0, -acc0 / slope, np.nan)
        t_acc = np.where((t_acc > 0.0) & (t_acc < h), t_acc, 0.0)
        v = velocity(t_acc)
        v_lo, v_hi = np.minimum(v_lo, v), np.maximum(v_hi, v)
        q, dq = position(h), velocity(h)
        p_lo, p_hi = np.minimum(p_lo, q), np.maximum(p_hi, q)
        v_lo, v_hi = np.minimum(v_lo, dq), np.maximum(v_hi, dq)
    return q, dq, (p_lo, p_hi), (v_lo, v_hi)


def test_true_step_matches_the_closed_form_for_constant_and_linear_errors():
    rng = np.random.default_rng(3)
    n, dt = 200, 0.1
    q, dq, a = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-20, 20, n)
    e0, e1 = rng.uniform(-5, 5, n), rng.uniform(-5, 5, n)
    # One linear ramp over the whole step, split into sub-intervals.
    ts = np.linspace(0.0, dt, SUBSTEPS + 1)[:, None]
    ramp = e0 + (e1 - e0) * ts / dt
    q1, dq1, (p_lo, p_hi), (v_lo, v_hi) = true_step(q, dq, a, ramp[:-1], ramp[1:], dt)
    s = (e1 - e0) / dt
    assert np.allclose(q1, q + dq * dt + 0.5 * (a + e0) * dt**2 + s * dt**3 / 6, atol=1e-13)
    assert np.allclose(dq1, dq + (a + e0) * dt + 0.5 * s * dt**2, atol=1e-13)
    grid = np.linspace(0.0, dt, 20001)[:, None]
    p = q + dq * grid + 0.5 * (a + e0) * grid**2 + s * grid**3 / 6
    v = dq + (a + e0) * grid + 0.5 * s * grid**2
    assert np.all(p_hi >= p.max(axis=0) - 1e-12) and np.all(p_hi - p.max(axis=0) <= 1e-9)
    assert np.all(p_lo <= p.min(axis=0) + 1e-12) and np.all(p.min(axis=0) - p_lo <= 1e-9)
    assert np.all(v_hi >= v.max(axis=0) - 1e-12) and np.all(v_lo <= v.min(axis=0) + 1e-12)


# --------------------------------------------------------------------------------------------
# Closed loops: true continuous-time trajectories under adversarial errors and commands
# --------------------------------------------------------------------------------------------

STEPS = 3000
ROUNDING = 64 * EPS  # positions are floats near q_min, q_max: relative rounding of |q|
LOOPS = 96  # independent episodes, one per joint, in one array


def loop_parameters(rng: np.random.Generator, dt: float):
    """Per-joint limits and errors accepted by the robust condition.

    Half the loops have generous limits that are hit many times within STEPS steps; the
    other half sit close to condition (11) (``dq_max`` a few ``brake dt``, the range a few
    ``brake dt^2``), where the robust condition matters. Errors are drawn as fractions of
    the joint's scales and halved until the robust condition accepts them.
    """
    horizon = STEPS * dt
    tight = np.arange(LOOPS) % 2 == 1
    ratio = np.where(np.arange(LOOPS) % 4 < 2, 1.0, 10.0 ** rng.uniform(-0.5, 0.5, LOOPS))
    dq_max = 10.0 ** rng.uniform(-1.0, 1.0, LOOPS)
    span = dq_max * horizon * rng.uniform(0.02, 0.3, LOOPS)
    ddq_max = np.minimum(dq_max / (horizon * rng.uniform(0.002, 0.1, LOOPS)), 0.3 * dq_max / dt)
    fastest = ddq_max * np.maximum(1.0, ratio)
    dq_max = np.where(tight, fastest * dt * rng.uniform(1.05, 6.0, LOOPS), dq_max)
    span = np.where(tight, fastest * dt * dt * rng.uniform(3.0, 30.0, LOOPS), span)
    q_min = rng.uniform(-5.0, 5.0, LOOPS)
    limits = JointLimits(q_min, q_min + span, dq_max, ddq_max, -ddq_max * ratio)
    assert satisfies_discretization_condition(limits, dt).all()
    brake = np.minimum(limits.ddq_max, -limits.ddq_min)
    scale = np.stack([brake, brake * dt * dt, brake * dt])
    fractions = rng.uniform(0.0, 1.0, (3, LOOPS)) * np.array([[0.5], [4.0], [1.0]])
    # Some loops have a single kind of error, so that each kind is seen alone.
    kind = np.arange(LOOPS) % 8
    for i in range(3):
        fractions[i, kind == i + 1] = 0.0
    for _ in range(60):
        errors = ErrorBounds(*(fractions * scale))
        bad = ~satisfies_robust_discretization_condition(limits, dt, errors)
        if not bad.any():
            return limits, errors
        fractions[:, bad] *= 0.5
    raise AssertionError("could not draw errors satisfying the robust condition")


def run_loop(seed: int, dt: float, robust: bool):
    """One closed loop per joint; returns worst relative violations, conflicts and reach."""
    rng = np.random.default_rng(seed)
    limits, errors = loop_parameters(rng, dt)
    acc_error, eq, edq = errors.per_joint(LOOPS)
    q_min, q_max, dq_max = limits.q_min, limits.q_max, limits.dq_max
    span = q_max - q_min
    magnitude = np.maximum(np.abs(q_max), np.abs(q_min))
    robust_calculator = RobustAccBoundsCalculator(limits, dt, errors)
    nominal_calculator = AccBoundsCalculator(limits, dt)
    # Start at rest, inside the limits by the estimation error.
    q = q_min + 2.0 * eq + (span - 4.0 * eq) * rng.uniform(0.0, 1.0, LOOPS)
    dq = np.zeros(LOOPS)
    adversary = np.arange(LOOPS) % 4  # push up, push down, follow the velocity, bang-bang
    sign = rng.choice([-1.0, 1.0], LOOPS)
    huge = 1e3 * np.maximum(limits.ddq_max, -limits.ddq_min)
    worst_q = worst_v = worst_a = 0.0
    conflicts = 0
    q_high, q_low = q.copy(), q.copy()
    for _ in range(STEPS):
        # Estimation noise: the corner toward the limit being approached, the opposite
        # corner, or uniform in the box, switching at random.
        mode = rng.integers(0, 3, LOOPS)
        toward = np.where(dq > 0.0, 1.0, np.where(dq < 0.0, -1.0, rng.choice([-1.0, 1.0])))
        u_q = np.select([mode == 0, mode == 1], [toward, -toward], rng.uniform(-1, 1, LOOPS))
        u_v = np.select([mode == 0, mode == 1], [toward, -toward], rng.uniform(-1, 1, LOOPS))
        q_hat, dq_hat = q + eq * u_q, dq + edq * u_v
        if robust:
            info = robust_calculator.with_info(q_hat, dq_hat)
            lb, ub = info.lb, info.ub
            conflicts += int(np.count_nonzero(info.conflict))
        else:
            lb, ub = nominal_calculator(q_hat, dq_hat)
        assert np.all(lb <= ub)
        sign = np.where(rng.uniform(size=LOOPS) < 0.05, -sign, sign)
        desired = np.select(
            [adversary == 0, adversary == 1, adversary == 2],
            [huge, -huge, np.where(dq >= 0.0, huge, -huge)],
            sign * huge,
        )
        a = np.clip(desired, lb, ub)
        # Acceleration error: constant at +-E toward the limit being approached, random
        # piecewise constant, random ramps, or a sign switch in the middle of the step.
        shape = (SUBSTEPS, LOOPS)
        e_kind = rng.integers(0, 4, LOOPS)
        constant = np.broadcast_to(toward * acc_error, shape)
        pieces = rng.choice([-1.0, 1.0], shape) * acc_error
        ends = rng.uniform(-1.0, 1.0, (SUBSTEPS + 1, LOOPS)) * acc_error
        switch = np.where(np.arange(SUBSTEPS)[:, None] < SUBSTEPS // 2, 1.0, -1.0) * constant
        e_start = np.select([e_kind == 0, e_kind == 1, e_kind == 2], [constant, pieces, ends[:-1]])
        e_end = np.select([e_kind == 0, e_kind == 1, e_kind == 2], [constant, pieces, ends[1:]])
        e_start = np.where(e_kind == 3, switch, e_start)
        e_end = np.where(e_kind == 3, switch, e_end)
        q, dq, (p_lo, p_hi), (v_lo, v_hi) = true_step(q, dq, a, e_start, e_end, dt)
        beyond = np.maximum(p_hi - q_max, q_min - p_lo) - ROUNDING * magnitude
        worst_q = max(worst_q, float(np.max(beyond / span)))
        worst_v = max(worst_v, float(np.max(np.maximum(v_hi, -v_lo) / dq_max - 1.0)))
        worst_a = max(worst_a, float(np.max(np.maximum(a - limits.ddq_max, limits.ddq_min - a))))
        q_high, q_low = np.maximum(q_high, p_hi), np.minimum(q_low, p_lo)
    reach = np.where(adversary == 0, (q_max - q_high) / span, (q_low - q_min) / span)
    return worst_q, worst_v, worst_a, conflicts, reach[adversary < 2], (eq / span)[adversary < 2]


@settings(max_examples=3)
@given(st.integers(0, 2**32 - 1), st.floats(-3.5, -1.0, allow_nan=False))
def test_robust_closed_loop_never_leaves_the_limits(seed, log_dt):
    worst_q, worst_v, worst_a, conflicts, reach, eq_rel = run_loop(seed, 10.0**log_dt, True)
    assert worst_q <= 1e-9 and worst_v <= 1e-9 and worst_a <= 0.0, (worst_q, worst_v, worst_a)
    # The robust condition holds for every loop: no repair ever had both sides binding.
    assert conflicts == 0
    # Not vacuous: the pushing adversaries end up at their limits, up to the errors.
    assert np.all(reach <= 1e-3 + 4.0 * eq_rel), reach.max()


def test_nominal_bounds_violate_the_limits_in_the_same_loops():
    worst_q, worst_v, _, _, _, _ = run_loop(0, 1e-2, False)
    assert worst_q > 1e-3 and worst_v > 1e-3, (worst_q, worst_v)
