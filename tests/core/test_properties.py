"""Hypothesis properties of Algorithm 3 (core.acc_bounds), checked against independent references.

Deterministic under the ``ci`` profile (registered in tests/conftest.py). Limits are drawn
over several orders of magnitude; states are drawn inside Vc with eqs. (8)-(9) computed by
the reference, and kept only if the exact (rational) test of eq. (10) accepts them.
"""

import math

import core_reference as ref
import numpy as np
import pytest
from core_support import limits_of
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

from core import AccBoundsCalculator, Constraint, JointLimits, acc_bounds_with_info

EPS = np.finfo(float).eps

#: Limits are drawn at random, inside or outside the model's condition; what is tested holds
#: in both, so the warning of a calculator built outside it is not asked for here.
pytestmark = pytest.mark.filterwarnings("ignore::core.ConditionWarning")


def exponent(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False).map(lambda e: 10.0**e)


def unit():
    return st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False)


def scaled_to_condition_11(joint: ref.Joint, dt: float) -> ref.Joint:
    """Shrink both acceleration limits by one factor until (11) holds (the paper's remedy,
    done here by hand: the left-hand sides of (11) are homogeneous of degree one in them)."""
    span = joint.q_max - joint.q_min
    drop = max(
        ref.simulated_braking_drop(joint.brake_up, joint.brake_down, dt),
        ref.simulated_braking_drop(joint.brake_down, joint.brake_up, dt),
    )
    scale = min(1.0, joint.dq_max / (dt * joint.acc_scale), span / drop) * (1.0 - 1e-9)
    return ref.Joint(
        joint.q_min, joint.q_max, joint.dq_max, joint.ddq_max * scale, joint.ddq_min * scale
    )


@st.composite
def joints(draw, symmetric=None, condition_11=False):
    """(joint, dt): q_min in [-10, 10], span 1e-3..10, dq_max 1e-2..1e2, ddq_max 1e-1..1e4,
    |ddq_min| / ddq_max in 1e-1..10 (or 1), dt 1e-5..1e-1."""
    q_min = draw(st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False))
    span = draw(exponent(-3.0, 1.0))
    dq_max = draw(exponent(-2.0, 2.0))
    ddq_max = draw(exponent(-1.0, 4.0))
    if symmetric is None:
        symmetric = draw(st.booleans())
    ratio = 1.0 if symmetric else draw(exponent(-1.0, 1.0))
    dt = draw(exponent(-5.0, -1.0))
    q_max = q_min + span
    assume(q_max > q_min)
    joint = ref.Joint(q_min, q_max, dq_max, ddq_max, -ddq_max * ratio)
    if condition_11:
        joint = scaled_to_condition_11(joint, dt)
        assume(ref.general_condition_11(joint, dt))
        if symmetric:
            assert ref.paper_condition_11(joint, dt)
    return joint, dt


@st.composite
def viable_states(draw, joint: ref.Joint, margin: float = 0.0):
    """States of Vc, stratified (uniform sampling mostly finds +-ddq_max active).

    q: uniform in [q_min, q_max], or at a log-uniform distance from a limit, or where the
    curve (8) (or (9)) lies below dq_max. dq: between eq. (9) and eq. (8) (both shrunk by the
    relative ``margin``; with margin 0 the ends are on the boundary), clipped to dq_max,
    uniformly or at a log-uniform distance from one end.
    """
    span = joint.q_max - joint.q_min
    upper_side = draw(st.booleans())
    kind = draw(st.sampled_from(["uniform", "near a limit", "under the curve"]))
    if kind == "uniform":
        q = joint.q_min + draw(unit()) * span
    elif kind == "near a limit":
        gap = span * draw(exponent(-9.0, 0.0))
        q = joint.q_max - gap if upper_side else joint.q_min + gap
    else:
        brake = joint.brake_up if upper_side else joint.brake_down
        reach = min(joint.dq_max**2 / (2.0 * brake), span) * draw(unit())
        q = joint.q_max - reach if upper_side else joint.q_min + reach
    q = min(max(q, joint.q_min), joint.q_max)
    lo = max(float(ref.min_viable_velocity(q, joint)) * (1.0 - margin), -joint.dq_max)
    hi = min(float(ref.max_viable_velocity(q, joint)) * (1.0 - margin), joint.dq_max)
    s = draw(st.one_of(unit(), exponent(-12.0, 0.0).map(lambda x: 1.0 - x)))
    dq = lo + s * (hi - lo) if upper_side else hi - s * (hi - lo)
    dq = min(max(dq, lo), hi)
    assume(ref.exactly_viable(joint, q, dq))
    return q, dq


@st.composite
def boundary_states(draw, joint: ref.Joint):
    """States on the curves (8) or (9) as rounded (clipped to dq_max), kept if exactly viable."""
    q = min(joint.q_min + draw(unit()) * (joint.q_max - joint.q_min), joint.q_max)
    if draw(st.booleans()):
        dq = min(float(ref.max_viable_velocity(q, joint)), joint.dq_max)
    else:
        dq = max(float(ref.min_viable_velocity(q, joint)), -joint.dq_max)
    assume(ref.exactly_viable(joint, q, dq))
    return q, dq


@st.composite
def problems(draw, symmetric=None, condition_11=False, margin=0.0):
    joint, dt = draw(joints(symmetric=symmetric, condition_11=condition_11))
    q, dq = draw(viable_states(joint, margin))
    return joint, dt, q, dq


def relaxed_step(joint, dt, q, dq):
    """Problem (12) relaxed by 1e-9 of the limits, for the rounding of lb and ub."""
    tol_q = 1e-9 * (joint.q_max - joint.q_min)
    return ref.ExactStep(joint, dt, q, dq, tol_q=tol_q, tol_v=1e-9 * joint.dq_max)


def solve(joint, dt, q, dq):
    info = acc_bounds_with_info(np.array([q]), np.array([dq]), limits_of(joint), dt)
    # Coverage, shown by --hypothesis-show-statistics.
    if info.repaired[0]:
        event("repaired")
    else:
        event(f"upper set by {Constraint(int(info.active_upper[0])).name}")
        event(f"lower set by {Constraint(int(info.active_lower[0])).name}")
    return float(info.lb[0]), float(info.ub[0]), bool(info.repaired[0])


def accuracy(joint: ref.Joint, dt: float) -> float:
    """How closely Algorithm 3 can match the exact (12) in floating point.

    1e-9 of the acceleration scale, plus the bounds' sensitivity to one rounding of the
    state: the velocity and viability bounds are (w - dq) / dt and the position bound, where
    it binds, is ~2 (d - dt dq) / dt^2 with d ~ dt dq_max, so an ulp of dq_max costs
    ~eps dq_max / dt.
    """
    return 1e-9 * joint.acc_scale + 64 * EPS * joint.dq_max / dt


# --------------------------------------------------------------------------------------------
# (a) safety of every acceleration in [lb, ub]
# --------------------------------------------------------------------------------------------


@given(problems(), unit())
def test_every_acceleration_in_the_interval_is_safe(problem, s):
    joint, dt, q, dq = problem
    lb, ub, repaired = solve(joint, dt, q, dq)
    assert math.isfinite(lb) and math.isfinite(ub) and lb <= ub
    assert joint.ddq_min <= lb and ub <= joint.ddq_max
    if repaired:
        assert lb == ub
        if not ref.general_condition_11(joint, dt):
            return  # (12) may be truly empty outside (11): only the acceleration limits hold
    a = min(max(lb + s * (ub - lb), lb), ub)
    # Exact check of the continuous trajectory over [0, dt] (vertex included), of
    # |dq(dt)| <= dq_max and of the next state's viability (eqs. (8)-(10)), with a tolerance
    # of 1e-9 of the limits for the rounding of lb and ub.
    assert relaxed_step(joint, dt, q, dq).violated(a) == [], (a, lb, ub)


# --------------------------------------------------------------------------------------------
# (b) recursive feasibility under condition (11)
# --------------------------------------------------------------------------------------------


@given(problems(condition_11=True, margin=1e-14))
def test_viable_states_have_non_empty_intervals_under_condition_11(problem):
    # Viable states, at least 1e-14 (relative) inside the curves (8)-(9).
    joint, dt, q, dq = problem
    lb, ub, repaired = solve(joint, dt, q, dq)
    assert lb <= ub and not repaired, (lb, ub)


@given(joints(condition_11=True), st.data())
def test_on_the_boundary_of_vc_the_interval_is_the_exact_point(joint_dt, data):
    # Exactly on the curves (8)-(9) the interval of (12) is (nearly) one point, which rounding
    # can make empty; then the policy must return that point (``docs/design.md``, "Numerics
    # at the boundary").
    joint, dt = joint_dt
    q, dq = data.draw(boundary_states(joint))
    lb, ub, repaired = solve(joint, dt, q, dq)
    assert lb <= ub
    reference = ref.solve_problem_12(joint, dt, q, dq)
    assert reference is not None
    tol = accuracy(joint, dt)
    assert abs(lb - reference[0]) <= tol and abs(ub - reference[1]) <= tol, (lb, ub, reference)
    if repaired:
        assert lb == ub and reference[1] - reference[0] <= tol
        assert relaxed_step(joint, dt, q, dq).violated(lb) == []


# --------------------------------------------------------------------------------------------
# (c) tightness: just beyond each end, some constraint of (12) is violated
# --------------------------------------------------------------------------------------------


@given(problems())
def test_bounds_are_tight(problem):
    joint, dt, q, dq = problem
    lb, ub, repaired = solve(joint, dt, q, dq)
    if repaired:
        return  # no interval to be tight about (see (a))
    step = ref.ExactStep(joint, dt, q, dq)
    eps = 2 * accuracy(joint, dt)
    assert step.violated(ub + eps), (ub, eps)
    assert step.violated(lb - eps), (lb, eps)
    # ... while the ends themselves are feasible (to the rounding tolerance of (a)).
    assert relaxed_step(joint, dt, q, dq).violated(ub) == []
    assert relaxed_step(joint, dt, q, dq).violated(lb) == []


@given(problems())
def test_matches_the_brute_force_solution_of_problem_12(problem):
    joint, dt, q, dq = problem
    lb, ub, repaired = solve(joint, dt, q, dq)
    reference = ref.solve_problem_12(joint, dt, q, dq)
    tol = accuracy(joint, dt)
    if reference is None:
        assert repaired
        return
    assert abs(lb - reference[0]) <= tol, (lb, reference, tol)
    assert abs(ub - reference[1]) <= tol, (ub, reference, tol)


# --------------------------------------------------------------------------------------------
# (d) mirror symmetry, (f) symmetric limits given explicitly
# --------------------------------------------------------------------------------------------


@st.composite
def any_states(draw, joint: ref.Joint):
    """States of F and around it, viable or not."""
    span = joint.q_max - joint.q_min
    q = joint.q_min + span * draw(st.floats(-0.2, 1.2, allow_nan=False))
    dq = joint.dq_max * draw(st.floats(-1.5, 1.5, allow_nan=False))
    return q, dq


@given(joints(), st.data())
def test_mirror_symmetry(joint_dt, data):
    joint, dt = joint_dt
    q, dq = data.draw(st.one_of(viable_states(joint), any_states(joint)))
    mirrored = JointLimits(
        q_min=-joint.q_max,
        q_max=-joint.q_min,
        dq_max=joint.dq_max,
        ddq_max=-joint.ddq_min,
        ddq_min=-joint.ddq_max,
    )
    info = acc_bounds_with_info(np.array([q]), np.array([dq]), limits_of(joint), dt)
    mirror = acc_bounds_with_info(np.array([-q]), np.array([-dq]), mirrored, dt)
    assert mirror.lb[0] == -info.ub[0] and mirror.ub[0] == -info.lb[0]
    assert mirror.repaired[0] == info.repaired[0]
    np.testing.assert_array_equal(mirror.upper, -info.lower)
    np.testing.assert_array_equal(mirror.lower, -info.upper)


@given(joints(symmetric=True), st.data())
def test_a_joint_symmetric_about_zero_is_its_own_mirror_image(joint_dt, data):
    """With ``q_min = -q_max`` and ``ddq_min = -ddq_max`` the same limits hold for the joint
    seen through ``q -> -q``: the interval at ``(-q, -dq)`` is the negated interval at
    ``(q, dq)``, bit for bit, each constraint's bound included."""
    joint, dt = joint_dt
    half = 0.5 * (joint.q_max - joint.q_min)
    centred = ref.Joint(-half, half, joint.dq_max, joint.ddq_max)
    q, dq = data.draw(st.one_of(viable_states(centred), any_states(centred)))
    info = acc_bounds_with_info(np.array([q, -q]), np.array([dq, -dq]), limits_of(centred), dt)
    assert info.lb[1] == -info.ub[0] and info.ub[1] == -info.lb[0]
    assert info.repaired[1] == info.repaired[0]
    np.testing.assert_array_equal(info.upper[:, 1], -info.lower[:, 0])
    np.testing.assert_array_equal(info.lower[:, 1], -info.upper[:, 0])


# --------------------------------------------------------------------------------------------
# (e) closed loop: adversarial bang-bang for thousands of steps, checked in continuous time
# --------------------------------------------------------------------------------------------

STEPS = 3000
JOINTS = 64  # independent episodes, one per joint, in one array


def episode_limits(rng: np.random.Generator, dt: float):
    """Per-joint limits scaled so that the limits are hit many times within STEPS steps."""
    horizon = STEPS * dt
    dq_max = 10.0 ** rng.uniform(-1.0, 1.0, JOINTS)
    span = dq_max * horizon * rng.uniform(0.02, 0.3, JOINTS)
    ddq_max = dq_max / (horizon * rng.uniform(0.002, 0.1, JOINTS))
    ratio = np.where(np.arange(JOINTS) % 2 == 0, 1.0, 10.0 ** rng.uniform(-1.0, 1.0, JOINTS))
    q_min = rng.uniform(-5.0, 5.0, JOINTS)
    joints = []
    for j in range(JOINTS):
        joint = ref.Joint(
            q_min[j], q_min[j] + span[j], dq_max[j], ddq_max[j], -ddq_max[j] * ratio[j]
        )
        joints.append(scaled_to_condition_11(joint, dt))
    return joints


@settings(max_examples=8)
@given(st.integers(0, 2**32 - 1), st.floats(-4.0, -1.5, allow_nan=False))
def test_closed_loop_never_leaves_the_limits(seed, log_dt):
    dt = 10.0**log_dt
    rng = np.random.default_rng(seed)
    joints = episode_limits(rng, dt)
    assert all(ref.general_condition_11(j, dt) for j in joints)
    limits = JointLimits(
        [j.q_min for j in joints],
        [j.q_max for j in joints],
        [j.dq_max for j in joints],
        [j.ddq_max for j in joints],
        [j.ddq_min for j in joints],
    )
    q_min, q_max, dq_max = limits.q_min, limits.q_max, limits.dq_max
    span = q_max - q_min
    calculator = AccBoundsCalculator(limits, dt)
    # Start at rest anywhere inside the limits.
    q = q_min + span * rng.uniform(0.0, 1.0, JOINTS)
    dq = np.zeros(JOINTS)
    # Adversaries: push to q_max, push to q_min, follow the velocity (accelerate in the
    # direction of motion), random bang-bang switching with probability 5% per step.
    kind = np.arange(JOINTS) % 4
    sign = rng.choice([-1.0, 1.0], JOINTS)
    huge = 1e3 * np.maximum(limits.ddq_max, -limits.ddq_min)
    worst_q = worst_v = worst_a = 0.0
    q_high, q_low = q.copy(), q.copy()
    for _ in range(STEPS):
        lb, ub = calculator(q, dq)
        assert np.all(lb <= ub)
        desired, sign = ref.adversary_commands(rng, kind, sign, dq, huge)
        a = np.clip(desired, lb, ub)
        p_lo, p_hi = ref.step_position_extrema(q, dq, a, dt)
        q, dq = ref.integrate(q, dq, a, dt)
        worst_q = max(worst_q, float(np.max(np.maximum(p_hi - q_max, q_min - p_lo) / span)))
        worst_v = max(worst_v, float(np.max((np.abs(dq) - dq_max) / dq_max)))
        worst_a = max(worst_a, float(np.max(np.maximum(a - limits.ddq_max, limits.ddq_min - a))))
        q_high, q_low = np.maximum(q_high, p_hi), np.minimum(q_low, p_lo)
    assert worst_q <= 1e-9 and worst_v <= 1e-9 and worst_a <= 0.0, (worst_q, worst_v, worst_a)
    # Not vacuous: the pushing adversaries end up at their limits.
    assert np.all((q_max - q_high)[kind == 0] <= 1e-3 * span[kind == 0])
    assert np.all((q_low - q_min)[kind == 1] <= 1e-3 * span[kind == 1])


# --------------------------------------------------------------------------------------------
# Batches equal single states
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# The settling bounds (settle=True, docs/settling_bounds.md)
# --------------------------------------------------------------------------------------------


@given(problems())
def test_the_settling_interval_lies_inside_the_exact_one(problem):
    """Where both are intervals (outside condition (11) some states of Vc have none)."""
    joint, dt, q, dq = problem
    limits = limits_of(joint)
    exact = acc_bounds_with_info(np.array([q]), np.array([dq]), limits, dt)
    settle = acc_bounds_with_info(np.array([q]), np.array([dq]), limits, dt, settle=True)
    assume(not exact.repaired[0] and not settle.repaired[0])
    tol = 1e-9 * joint.acc_scale
    assert settle.lb[0] >= exact.lb[0] - tol and settle.ub[0] <= exact.ub[0] + tol


@given(problems(), unit())
def test_every_command_of_the_settling_interval_can_stop_at_a_sample(problem, s):
    """Each command (ends included) is admissible for the exact stop at a sample (relaxed by
    1e-9 of the limits for rounding), and its next state keeps a non-empty interval."""
    joint, dt, q, dq = problem
    limits = limits_of(joint)
    info = acc_bounds_with_info(np.array([q]), np.array([dq]), limits, dt, settle=True)
    assume(not info.repaired[0])
    lb, ub = float(info.lb[0]), float(info.ub[0])
    tol_q = 1e-9 * (joint.q_max - joint.q_min)
    step = ref.SettleStep(joint, dt, q, dq, tol_q=tol_q, tol_v=1e-9 * joint.dq_max)
    for a in (lb, ub, min(lb + s * (ub - lb), ub)):
        assert step.feasible(a), (a, step.violated(a))
        q_next, dq_next = ref.integrate(q, dq, a, dt)
        following = acc_bounds_with_info(
            np.array([q_next]), np.array([dq_next]), limits, dt, settle=True
        )
        assert not following.repaired[0], (a, q_next, dq_next)
