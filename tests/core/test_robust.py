"""Robust bounds (core.robust.bounds): reduction, nesting, closed-loop safety, tightness, checks.

The references are independent of the code under test: an exact continuous-time simulator
of a step with a time-varying acceleration error (piecewise linear, so the position is a
cubic whose extrema are found from the roots of the velocity), and exact rational
arithmetic for the tightness argument. Deterministic under the ``ci`` profile.
"""

import math
import re
from fractions import Fraction

import core_reference as ref
import numba
import numpy as np
import pytest
from core_support import limits_of
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from core import (
    AccBoundsCalculator,
    BoundsError,
    EmptyRobustKernelError,
    ErrorBounds,
    InvalidErrorBoundsError,
    JointLimits,
    RobustAccBoundsCalculator,
    acc_bounds,
    acc_bounds_with_info,
    robust_acc_bounds,
    robust_acc_bounds_with_info,
    satisfies_discretization_condition,
    satisfies_robust_discretization_condition,
)
from core.robust.viability import empty_kernel_reasons

EPS = np.finfo(float).eps


def exponent(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False).map(lambda e: 10.0**e)


def unit():
    return st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False)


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
    """Errors as fractions of the braking scales, capped by fractions of the limits (so that
    the robust kernel is rarely empty: ``E dt`` and ``edq`` below ``dq_max / 4``, ``eq``
    and ``E dt^2`` below a tenth of the range)."""
    brake = min(joint.brake_up, joint.brake_down)
    span, dq_max = joint.q_max - joint.q_min, joint.dq_max
    f_acc, f_q, f_dq = fractions
    acc_error = f_acc * min(brake, 0.25 * dq_max / dt, 0.1 * span / dt**2)
    return ErrorBounds(
        acc_error, f_q * min(brake * dt * dt, 0.1 * span), f_dq * min(brake * dt, 0.25 * dq_max)
    )


def state_in_box(joint: ref.Joint, a: float, b: float):
    """A state in (and a little beyond) the feasible box, for properties that hold anywhere."""
    span = joint.q_max - joint.q_min
    return joint.q_min - 0.1 * span + 1.2 * span * a, joint.dq_max * (2.4 * b - 1.2)


# --------------------------------------------------------------------------------------------
# Reduction to Algorithm 3 and nesting
# --------------------------------------------------------------------------------------------


def bitwise(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=float).view(np.int64)


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # random sets, in or outside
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


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # random sets, in or outside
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


def test_the_calculator_writes_into_preallocated_arrays():
    limits = JointLimits([-1.0, -2.0], [1.0, 2.0], [2.0, 3.0], [10.0, 20.0])
    calculator = RobustAccBoundsCalculator(limits, 0.01, ErrorBounds(1.0, 1e-3, 1e-2))
    q, dq = np.array([0.9, -1.9]), np.array([1.0, -2.5])
    out = (np.empty(2), np.empty(2))
    lb, ub = calculator(q, dq, out=out)
    assert lb is out[0] and ub is out[1]
    expected = calculator(q, dq)
    assert np.array_equal(out[0], expected[0]) and np.array_equal(out[1], expected[1])
    with pytest.raises(BoundsError):
        calculator(q, dq, out=(np.empty(3), np.empty(3)))


# --------------------------------------------------------------------------------------------
# An exact simulator of one step with a bounded, time-varying acceleration error
# --------------------------------------------------------------------------------------------

SUBSTEPS = 4


@numba.njit(cache=True)
def _step_one_joint(q, dq, a, e_start, e_end, dt):
    """One joint through SUBSTEPS sub-intervals, each with a linear error; see true_step."""
    h = dt / SUBSTEPS
    p_lo = p_hi = q
    v_lo = v_hi = dq
    for i in range(SUBSTEPS):
        acc0 = a + e_start[i]
        slope = (e_end[i] - e_start[i]) / h
        # Interior extrema: of the position where the velocity dq + acc0 t + slope t^2 / 2
        # vanishes, of the velocity where the acceleration acc0 + slope t does.
        times = [h]
        if slope != 0.0:
            times.append(-acc0 / slope)
            disc = acc0 * acc0 - 2.0 * slope * dq
            if disc >= 0.0:
                root = math.sqrt(disc)
                times.append((-acc0 + root) / slope)
                times.append((-acc0 - root) / slope)
        elif acc0 != 0.0:
            times.append(-dq / acc0)
        for t in times:
            if 0.0 < t <= h:
                p = q + dq * t + 0.5 * acc0 * t * t + slope * t * t * t / 6.0
                v = dq + acc0 * t + 0.5 * slope * t * t
                p_lo, p_hi = min(p_lo, p), max(p_hi, p)
                v_lo, v_hi = min(v_lo, v), max(v_hi, v)
        q, dq = (
            q + dq * h + 0.5 * acc0 * h * h + slope * h * h * h / 6.0,
            dq + acc0 * h + 0.5 * slope * h * h,
        )
    return q, dq, p_lo, p_hi, v_lo, v_hi


@numba.njit(cache=True)
def _true_step(q, dq, a, e_start, e_end, dt):
    n = q.size
    out = np.empty((6, n))
    for j in range(n):
        out[:, j] = _step_one_joint(q[j], dq[j], a[j], e_start[:, j], e_end[:, j], dt)
    return out


def true_step(q, dq, a, e_start, e_end, dt):
    """Integrate a step whose error is linear on each of SUBSTEPS sub-intervals, exactly.

    ``e_start``/``e_end`` have shape ``(SUBSTEPS, n)``: the error at both ends of each
    sub-interval. The position is a cubic on each sub-interval; its extrema are at the
    ends or where the velocity (a quadratic) vanishes, and the velocity's at the ends or
    where the acceleration (linear) does. Returns the next state and the extrema of
    position and velocity over the step.
    """
    out = _true_step(
        *(np.ascontiguousarray(x, dtype=float) for x in (q, dq, a, e_start, e_end)), dt
    )
    return out[0], out[1], (out[2], out[3]), (out[4], out[5])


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


def loop_parameters(rng: np.random.Generator, dt: float, accept=None):
    """Per-joint limits and errors accepted by the robust condition.

    Half the loops have generous limits that are hit many times within STEPS steps; the
    other half sit close to condition (11) (``dq_max`` a few ``brake dt``, the range a few
    ``brake dt^2``), where the robust condition matters. Errors are drawn as fractions of
    the joint's scales and halved until ``accept(limits, dt, errors)`` (by default the
    robust condition) holds for every joint.
    """
    accept = accept or satisfies_robust_discretization_condition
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
        bad = ~accept(limits, dt, errors)
        if not bad.any():
            return limits, errors
        fractions[:, bad] *= 0.5
    raise AssertionError("could not draw accepted errors")


def run_loop(seed: int, dt: float, robust: bool, accept=None):
    """One closed loop per joint; returns worst relative violations, conflicts and reach."""
    rng = np.random.default_rng(seed)
    limits, errors = loop_parameters(rng, dt, accept)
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
        # corner, the corner toward the nearer limit, or uniform in the box, at random.
        mode = rng.integers(0, 4, LOOPS)
        toward = np.where(dq > 0.0, 1.0, np.where(dq < 0.0, -1.0, rng.choice([-1.0, 1.0])))
        nearer = np.where(q - q_min > q_max - q, 1.0, -1.0)
        corners = [toward, -toward, nearer]
        u_q = np.select([mode == 0, mode == 1, mode == 2], corners, rng.uniform(-1, 1, LOOPS))
        u_v = np.select([mode == 0, mode == 1, mode == 2], corners, rng.uniform(-1, 1, LOOPS))
        q_hat, dq_hat = q + eq * u_q, dq + edq * u_v
        if robust:
            info = robust_calculator.with_info(q_hat, dq_hat)
            lb, ub = info.lb, info.ub
            conflicts += int(np.count_nonzero(info.conflict))
        else:
            lb, ub = nominal_calculator(q_hat, dq_hat)
        assert np.all(lb <= ub)
        desired, sign = ref.adversary_commands(rng, adversary, sign, dq, huge)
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


@settings(max_examples=6)
@given(st.integers(0, 2**32 - 1), st.floats(-3.5, -1.0, allow_nan=False))
def test_robust_closed_loop_never_leaves_the_limits(seed, log_dt):
    worst_q, worst_v, worst_a, conflicts, reach, eq_rel = run_loop(seed, 10.0**log_dt, True)
    assert worst_q <= 1e-9 and worst_v <= 1e-9 and worst_a <= 0.0, (worst_q, worst_v, worst_a)
    # The robust condition holds for every loop: no repair ever had both sides binding.
    assert conflicts == 0
    # Not vacuous: the pushing adversaries end up at their limits, up to the errors.
    assert np.all(reach <= 1e-3 + 4.0 * eq_rel), reach.max()


def non_empty_kernel(limits, dt, errors):
    return ~np.logical_or.reduce(list(empty_kernel_reasons(limits, dt, errors).values()))


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # outside it on purpose
def test_without_the_robust_condition_conflicts_and_violations_occur():
    """The robust condition is not vacuous: drop it (keep only a non-empty kernel) and the
    same loops meet two-sided conflicts, and the policy's point then violates the limits."""
    worst_q, worst_v, _, conflicts, _, _ = run_loop(0, 1e-2, True, accept=non_empty_kernel)
    assert conflicts > 0
    assert max(worst_q, worst_v) > 1e-3, (worst_q, worst_v)


def test_nominal_bounds_violate_the_limits_in_the_same_loops():
    worst_q, worst_v, _, _, _, _ = run_loop(0, 1e-2, False)
    assert worst_q > 1e-3 and worst_v > 1e-3, (worst_q, worst_v)


# --------------------------------------------------------------------------------------------
# Tightness: just beyond a robust bound, the worst case makes a violation unavoidable
# --------------------------------------------------------------------------------------------


def upper_violation_unavoidable(joint: ref.Joint, dt, q, dq, a, acc_error) -> bool:
    """Exact (rational) check: from the true state ``(q, dq)``, command ``a`` for one step
    under the constant error ``+E``, then any continuation: is ``q_max`` or ``dq_max`` violated?

    Under ``e = +E`` a larger command never lowers a later position or velocity, so full
    braking (``ddq_min`` every step, the acceleration ``ddq_min + E < 0`` throughout) is the
    best continuation for the upper limits: if it violates them, every continuation does.
    """
    F = Fraction
    q, dq, dt, q_max, dq_max = F(q), F(dq), F(dt), F(joint.q_max), F(joint.dq_max)
    acc = F(a) + F(acc_error)
    brake = -F(joint.ddq_min) - F(acc_error)
    positions = [q + dt * dq + dt * dt * acc / 2]
    if acc != 0 and 0 < -dq / acc < dt:
        positions.append(q - dq * dq / (2 * acc))
    p1, v1 = positions[0], dq + dt * acc
    if max(positions) > q_max or v1 > dq_max:
        return True
    # Full braking from (p1, v1): the apex p1 + v1^2 / (2 brake) when still moving up.
    return v1 > 0 and p1 + v1 * v1 / (2 * brake) > q_max


@st.composite
def near_limit_states(draw, joint: ref.Joint, brake: float):
    """A state at a log-uniform distance below ``q_max``, moving at most as fast as (8) allows
    with braking ``brake`` (sometimes exactly on that curve), or away from the limit."""
    span = joint.q_max - joint.q_min
    d = span * 10.0 ** draw(st.floats(-8.0, -1.0, allow_nan=False))
    top = min(joint.dq_max, math.sqrt(2.0 * brake * d))
    v = top if draw(st.booleans()) else -joint.dq_max + (top + joint.dq_max) * draw(unit())
    return joint.q_max - d, v


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # random sets, in or outside
@given(joints(), error_fractions(), st.data(), st.booleans())
def test_just_beyond_a_robust_bound_a_violation_is_unavoidable(joint_dt, fractions, data, lower):
    """Upper bound: from the worst corner ``(q_hat + eq, dq_hat + edq)`` under ``e = +E``,
    ``ub + delta`` violates whatever follows, ``ub - delta`` does not with full braking. The
    lower bound is checked on the mirrored joint (``q -> -q``), written out by hand."""
    joint, dt = joint_dt
    side = joint.mirrored() if lower else joint
    errors = errors_for(joint, dt, fractions)
    acc_error, eq, edq = (float(x[0]) for x in errors.per_joint(1))
    brake = -side.ddq_min - acc_error
    assume(brake > 0.0)
    q_corner, dq_corner = data.draw(near_limit_states(side, brake))
    # The measured state whose worst corner toward this limit is (about) the drawn state.
    q_hat, dq_hat = q_corner - eq, dq_corner - edq
    # The exact corner of that measured state (q_hat was rounded).
    corner = (Fraction(q_hat) + Fraction(eq), Fraction(dq_hat) + Fraction(edq))
    if lower:
        q_hat, dq_hat = -q_hat, -dq_hat
    try:
        info = robust_acc_bounds_with_info(q_hat, dq_hat, limits_of(joint), dt, errors)
    except EmptyRobustKernelError:
        assume(False)
    kinematic = -info.lower[:3, 0].max() if lower else info.upper[:3, 0].min()
    # Informative only where a kinematic bound is active inside the acceleration limits.
    assume(side.ddq_min < kinematic < side.ddq_max)
    # The core rounds the distance to the limit, d = (q_max - q_hat) - eq, to a few ulps of
    # the positions: relative to d, that is the accuracy of the bounds near the limit.
    d = float(Fraction(side.q_max) - corner[0])
    accuracy = 1e-7 + 16.0 * EPS * (abs(side.q_max) + eq) / max(d, 1e-300)
    delta = accuracy * (side.acc_scale + abs(kinematic))
    assume(kinematic + delta <= side.ddq_max and kinematic - delta >= side.ddq_min)
    args = (side, dt, *corner)
    assert upper_violation_unavoidable(*args, kinematic + delta, acc_error)
    assert not upper_violation_unavoidable(*args, kinematic - delta, acc_error)


# --------------------------------------------------------------------------------------------
# Validation and the kernel's emptiness
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"ddq": -1.0}, "ddq[0]"),
        ({"q": [0.0, float("nan")]}, "q[1]"),
        ({"dq": [0.1, 0.2, float("inf")]}, "dq[2]"),
        ({"q": [[0.0]]}, "1-D"),
        ({"dq": "fast"}, "real numbers"),
    ],
)
def test_invalid_error_bounds_name_field_and_joint(kwargs, message):
    with pytest.raises(InvalidErrorBoundsError, match=re.escape(message)) as caught:
        ErrorBounds(**kwargs)
    assert isinstance(caught.value, BoundsError) and isinstance(caught.value, ValueError)
    ((field, value),) = kwargs.items()
    assert caught.value.field == field
    if caught.value.joint is None:  # not one bad entry: the shape or the type
        assert caught.value.value is None and message in ("1-D", "real numbers")
    else:
        np.testing.assert_equal(caught.value.value, np.atleast_1d(value)[caught.value.joint])
        assert f"{field}[{caught.value.joint}]" == message


def test_error_bounds_of_the_wrong_length_are_rejected():
    limits = JointLimits([-1.0, -1.0], [1.0, 1.0], 2.0, 10.0)
    with pytest.raises(InvalidErrorBoundsError, match="3 entries for 2 joints") as caught:
        robust_acc_bounds([0.0, 0.0], [0.0, 0.0], limits, 0.01, ErrorBounds(q=[0.0, 0.1, 0.2]))
    assert (caught.value.field, caught.value.joint, caught.value.value) == ("q", None, None)


FIG4 = JointLimits([-2.0, -2.0], [2.0, 2.0], 2.0, 12.0, [-12.0, -6.0])


@pytest.mark.parametrize(
    ("errors", "reason"),
    [
        # Joint 1 brakes toward q_max with only 6 rad/s^2.
        (ErrorBounds(ddq=[1.0, 6.0]), "joint 1: .*braking capability"),
        (ErrorBounds(ddq=[12.0, 1.0]), "joint 0: .*braking capability"),
        (ErrorBounds(q=[0.0, 2.0 + 1e-9]), "joint 1: .*position range"),
        (ErrorBounds(dq=[2.0 + 1e-9, 0.0]), "joint 0: .*velocity limit"),
        # Both fit alone, not the box of next states (velocity extent 2 edq + 2 E dt).
        (ErrorBounds(ddq=[11.5, 0.0], dq=[1.3, 0.0]), "joint 0: .*does not fit"),
        (ErrorBounds(ddq=[0.0, 1.0], dq=[0.0, 1.995]), "joint 1: .*velocity limit"),
        (ErrorBounds(ddq=[5.0, 0.0], q=[1.999, 0.0], dq=[0.1, 0.0]), "joint 0: .*position"),
    ],
)
def test_empty_robust_kernels_raise_and_say_why(errors, reason):
    with pytest.raises(EmptyRobustKernelError, match=reason) as caught:
        RobustAccBoundsCalculator(FIG4, 0.01, errors)
    assert isinstance(caught.value, BoundsError) and isinstance(caught.value, ValueError)
    refusal = caught.value
    assert f"joint {refusal.joint}:" == reason.split()[0] + " " + reason.split()[1]
    assert refusal.reason in str(refusal)
    assert empty_kernel_reasons(FIG4, 0.01, errors)[refusal.reason][refusal.joint]
    per_joint = errors.per_joint(FIG4.n_joints)
    assert (refusal.ddq, refusal.q, refusal.dq) == tuple(e[refusal.joint] for e in per_joint)
    with pytest.raises(EmptyRobustKernelError):
        robust_acc_bounds([0.0, 0.0], [0.0, 0.0], FIG4, 0.01, errors)
    assert not satisfies_robust_discretization_condition(FIG4, 0.01, errors).all()


def grid_box_fit_width(joint: ref.Joint, acc_error: float, extent: float, points: int = 200001):
    """The largest velocity extent of an ``extent`` wide box inside the robust kernel, by a
    dense search over the box's centre (a lower estimate of the exact maximum)."""
    up, down = joint.brake_up - acc_error, joint.brake_down - acc_error
    s = joint.q_max - joint.q_min - extent
    u = np.linspace(0.0, s, points)  # distance of the upper corner to q_max
    top = np.minimum(joint.dq_max, np.sqrt(2.0 * up * u))
    bottom = np.minimum(joint.dq_max, np.sqrt(2.0 * down * np.maximum(s - u, 0.0)))
    return float(np.max(top + bottom))


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # random sets, in or outside
@settings(max_examples=50)
@given(joints(), unit(), unit(), exponent(-0.5, 0.5))
def test_the_kernel_is_refused_exactly_when_no_box_of_next_states_fits(joint_dt, a, b, speed):
    """The two worst trajectories end a step ``P = 2 eq + 2 edq dt + E dt^2`` apart in
    position and ``W = 2 edq + 2 E dt`` in velocity; the robust kernel is refused iff no
    ``P x W`` box fits in it (the grid's widest box, just below and just above)."""
    joint, dt = joint_dt
    # The velocity limit near the speeds of the curves (8)-(9), so that either may bind.
    span = joint.q_max - joint.q_min
    dq_max = speed * math.sqrt(2.0 * joint.acc_scale * span)
    joint = ref.Joint(joint.q_min, joint.q_max, dq_max, joint.ddq_max, joint.ddq_min)
    acc_error = 0.5 * min(joint.brake_up, joint.brake_down) * a
    eq = 0.25 * span * b
    limits = limits_of(joint)

    def extent(edq):
        return 2.0 * eq + 2.0 * edq * dt + acc_error * dt * dt

    def velocity_error(width):  # the edq with W = width
        return 0.5 * width - acc_error * dt

    def fits(edq):
        try:
            RobustAccBoundsCalculator(limits, dt, ErrorBounds(acc_error, eq, edq))
        except EmptyRobustKernelError as error:
            assert "does not fit" in str(error)
            return False
        return True

    widest = grid_box_fit_width(joint, acc_error, extent(0.0))
    above = velocity_error(widest * (1.0 + 1e-3))
    # Not one of the named special cases (the velocity or position limit alone too short).
    assume(above > 0.0 and 2.0 * above + 2.0 * acc_error * dt < 2.0 * dq_max)
    assume(extent(above) < span)
    # The widest box shrinks as P grows, so this edq (whose P is below extent(above))
    # leaves a W below the exact widest box.
    below = velocity_error(grid_box_fit_width(joint, acc_error, extent(above)) * (1.0 - 1e-7))
    assume(below >= 0.0)
    assert fits(below)
    # The grid's maximum is below the exact one by much less than this margin (the concave
    # extent has a bounded slope near its maximiser for these braking ratios).
    assert not fits(above)


@given(joints())
def test_with_zero_errors_the_robust_condition_is_condition_11(joint_dt):
    joint, dt = joint_dt
    limits = limits_of(joint)
    assert satisfies_robust_discretization_condition(limits, dt, ErrorBounds()) == (
        satisfies_discretization_condition(limits, dt)
    )


@given(joints(), error_fractions())
def test_the_robust_condition_only_fails_more_as_errors_grow(joint_dt, direction):
    """Along a ray of errors ``s (E, eq, edq)``, ``s`` from 0 up to where ``E`` is twice the
    braking capability: the condition holds up to some ``s`` and fails beyond it, it is (11)
    at ``s = 0``, and it fails at the end of a ray whose ``E`` gets there (the kernel is
    empty)."""
    joint, dt = joint_dt
    limits = limits_of(joint)
    unit_error = errors_for(joint, dt, direction).per_joint(1)[0][0]
    brake = min(joint.brake_up, joint.brake_down)
    # E reaches twice the braking capability within the ray (not for a vanishing E)
    reaches = unit_error > 2.0 * brake * 2.0**-30
    top = max(8.0, 2.0 * brake / unit_error) if reaches else 8.0
    scales = [0.0, *(2.0**k for k in range(-6, 4)), top]
    held = [
        bool(
            satisfies_robust_discretization_condition(
                limits, dt, errors_for(joint, dt, tuple(s * f for f in direction))
            )[0]
        )
        for s in scales
    ]
    assert held == sorted(held, reverse=True), held
    assert held[0] == bool(satisfies_discretization_condition(limits, dt)[0])
    if reaches:
        assert not held[-1]
