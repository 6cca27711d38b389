"""Algorithm 3 (core.nominal.acceleration_bounds) against hand-derived values, a brute-force
solver of problem (12), and a transcription of the paper's algorithms; edge states, the
empty-interval policy and broadcasting."""

import math

import core_reference as ref
import numpy as np
import pytest
from core_support import limits_of

from core import (
    AccBoundsCalculator,
    Constraint,
    acc_bounds,
    acc_bounds_with_info,
    resolve_empty_intervals,
)
from core.paper import (
    acc_bounds_from_pos_limits,
    acc_bounds_from_vel_limits,
    acc_bounds_from_viability,
)


def bounds_at(joint: ref.Joint, dt: float, q: float, dq: float):
    info = acc_bounds_with_info(np.array([q]), np.array([dq]), limits_of(joint), dt)
    return float(info.lb[0]), float(info.ub[0]), bool(info.repaired[0]), info


# --------------------------------------------------------------------------------------------
# Hand-derived cases, Fig. 3: q in [-0.5, 0.5], dq_max = 2, ddq_max = 10, dt = 0.1
# --------------------------------------------------------------------------------------------

FIG3, DT3 = ref.FIG3, 0.1


def test_state_at_rest_in_the_middle():
    # (q, dq) = (0, 0):
    #   position (20): 2 (q_max - q - dt dq) / dt^2 = 2 * 0.5 / 0.01 = 100; mirror -100.
    #   velocity (23): (dq_max - dq) / dt = 20; mirror -20.
    #   viability (24): next state (0.005 a, 0.1 a); (0.1 a)^2 = 20 (0.5 - 0.005 a)
    #     <=> 0.01 a^2 + 0.1 a - 10 = 0 <=> a = 50 (sqrt(0.41) - 0.1) = 5 (sqrt(41) - 1).
    #   acceleration: +-10, the tightest: the interval is [-10, 10].
    lb, ub, repaired, info = bounds_at(FIG3, DT3, 0.0, 0.0)
    assert (lb, ub, repaired) == (-10.0, 10.0, False)
    viability = 5.0 * (math.sqrt(41.0) - 1.0)
    np.testing.assert_allclose(info.upper[:, 0], [100.0, 20.0, viability, 10.0], rtol=1e-13)
    np.testing.assert_allclose(info.lower[:, 0], [-100.0, -20.0, -viability, -10.0], rtol=1e-13)
    assert info.active_upper[0] == Constraint.ACCELERATION
    assert info.active_lower[0] == Constraint.ACCELERATION


def test_position_bound_with_the_apex_inside_the_step():
    # (0.49, 0.3): d = 0.01 and dt dq = 0.03 > 2 d, so braking at a puts the apex at
    # t* = 0.3 / |a| inside the step; the apex q - dq^2 / (2 a) = q_max gives
    # a = -0.09 / 0.02 = -4.5 (at t* = 1/15 < 0.1). Velocity allows 17; viability -v/dt = -3
    # (stopping by the end of the step, w = 0); so ub = -4.5, set by the position.
    lb, ub, repaired, info = bounds_at(FIG3, DT3, 0.49, 0.3)
    assert ub == pytest.approx(-4.5, rel=1e-13)
    assert lb == -10.0 and not repaired
    assert info.active_upper[0] == Constraint.POSITION
    assert info.upper[Constraint.VIABILITY, 0] == pytest.approx(-3.0, rel=1e-13)
    assert info.upper[Constraint.VELOCITY, 0] == pytest.approx(17.0, rel=1e-13)


def test_velocity_bound_near_the_velocity_limit():
    # (0, 1.95): (2 - 1.95) / 0.1 = 0.5; at a = 0.5 the next state (0.1975, 2.0) is viable
    # (sqrt(20 * 0.3025) = 2.46 > 2) and the position bound is 2 (0.5 - 0.195) / 0.01 = 61.
    lb, ub, repaired, info = bounds_at(FIG3, DT3, 0.0, 1.95)
    assert ub == pytest.approx(0.5, rel=1e-12)
    assert lb == -10.0 and not repaired
    assert info.active_upper[0] == Constraint.VELOCITY
    assert info.upper[Constraint.POSITION, 0] == pytest.approx(61.0, rel=1e-13)


def test_viability_bound_near_the_viability_boundary():
    # (0.3, 1.8) is viable: sqrt(2 * 10 * 0.2) = 2 > 1.8. In the next velocity
    # w = 1.8 + 0.1 a the next position is 0.48 + 0.005 a = 0.39 + 0.05 w, and (8) at the
    # next state reads w^2 <= 20 (0.5 - 0.39 - 0.05 w) = 2.2 - w, i.e. w^2 + w - 2.2 <= 0,
    # w <= (sqrt(9.8) - 1) / 2, so a <= 10 (w - 1.8) = 5 sqrt(9.8) - 23 = -7.3475.
    # Position allows 2 (0.2 - 0.18) / 0.01 = 4 and velocity 2: viability is active.
    lb, ub, repaired, info = bounds_at(FIG3, DT3, 0.3, 1.8)
    assert ub == pytest.approx(5.0 * math.sqrt(9.8) - 23.0, rel=1e-12)
    assert lb == -10.0 and not repaired
    assert info.active_upper[0] == Constraint.VIABILITY
    assert info.upper[Constraint.POSITION, 0] == pytest.approx(4.0, rel=1e-12)


def test_hand_cases_mirrored_give_the_lower_bounds():
    # The joint is symmetric, so (-q, -dq) has the interval [-ub, -lb] of (q, dq).
    for q, dq, lb, ub in [
        (0.49, 0.3, -10.0, -4.5),
        (0.0, 1.95, -10.0, 0.5),
        (0.3, 1.8, -10.0, 5.0 * math.sqrt(9.8) - 23.0),
    ]:
        mirror_lb, mirror_ub, _, _ = bounds_at(FIG3, DT3, -q, -dq)
        assert mirror_lb == pytest.approx(-ub, rel=1e-12)
        assert mirror_ub == pytest.approx(-lb, rel=1e-12)


# --------------------------------------------------------------------------------------------
# Brute force (12) on stratified viable states, several parameter sets
# --------------------------------------------------------------------------------------------


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # violates_11 is outside (11)
@pytest.mark.parametrize("name", sorted(ref.PARAMETER_SETS))
def test_matches_brute_force_solution_of_problem_12(name):
    joint, dt = ref.PARAMETER_SETS[name]
    rng = np.random.default_rng(sum(map(ord, name)))
    q, dq = ref.sample_viable_states(joint, rng, 96)
    assert q.size > 80  # the sampler keeps only exactly viable states
    info = acc_bounds_with_info(q[:, None], dq[:, None], limits_of(joint), dt)
    lb, ub, repaired = info.lb[:, 0], info.ub[:, 0], info.repaired[:, 0]
    tol = 1e-9 * joint.acc_scale
    empty = 0
    for i in range(q.size):
        reference = ref.solve_problem_12(joint, dt, q[i], dq[i])
        if reference is None:
            # No feasible acceleration (possible only outside condition (11)): the policy
            # must have been applied.
            empty += 1
            assert repaired[i], (q[i], dq[i])
            continue
        assert abs(lb[i] - reference[0]) <= tol, (q[i], dq[i], lb[i], reference)
        assert abs(ub[i] - reference[1]) <= tol, (q[i], dq[i], ub[i], reference)
        # The feasible set is one interval (which the bisection assumes): an acceleration
        # grid is feasible exactly inside [lb, ub], up to the tolerance at its ends.
        step = ref.ExactStep(joint, dt, q[i], dq[i])
        for a in np.linspace(joint.ddq_min, joint.ddq_max, 13):
            if a < lb[i] - tol or a > ub[i] + tol:
                assert not step.feasible(a), (q[i], dq[i], a)
            elif lb[i] + tol < a < ub[i] - tol:
                assert step.feasible(a), (q[i], dq[i], a)
        if repaired[i]:  # only tolerable when the exact interval is a point
            assert reference[1] - reference[0] <= tol
    if ref.general_condition_11(joint, dt):
        assert empty == 0
    else:  # the set outside (11) has viable states where (12) is empty (see below)
        assert empty > 0
    # The stratified sample exercises other active constraints than +-ddq_max.
    for active in (info.active_upper[:, 0], info.active_lower[:, 0]):
        assert np.count_nonzero(active != Constraint.ACCELERATION) >= 10


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # outside it on purpose
def test_outside_condition_11_a_viable_state_can_have_no_feasible_acceleration():
    # dq_max = 1 < dt ddq_max = 2 violates (11). The state (0.4875, 0.49) lies in Vc
    # (sqrt(2 * 10 * 0.0125) = 0.5 > 0.49), but staying below the viability curve needs
    # nearly full braking, and a = -10 ends the step at 0.49 - 2 = -1.51 < -dq_max.
    joint, dt = ref.Joint(-0.5, 0.5, 1.0, 10.0), 0.2
    assert not ref.paper_condition_11(joint, dt)
    assert ref.exactly_viable(joint, 0.4875, 0.49)
    assert ref.solve_problem_12(joint, dt, 0.4875, 0.49) is None
    lb, ub, repaired, _ = bounds_at(joint, dt, 0.4875, 0.49)
    assert repaired and lb == ub
    # Policy: the kinematic bounds are ub_kin = ddq_M2 = -0.49^2 / (2 * 0.0125) = -9.604
    # (apex inside the step: 2 d = 0.025 < dt dq = 0.098) and lb_kin = (-1 - 0.49) / 0.2
    # = -7.45 (velocity), both within +-10, so the point is their midpoint -8.527.
    assert lb == pytest.approx(0.5 * (-9.604 - 7.45), rel=1e-12)


# --------------------------------------------------------------------------------------------
# The paper's Algorithm 3 transcribed as printed
# --------------------------------------------------------------------------------------------

SYMMETRIC_SETS = [name for name, (j, _) in ref.PARAMETER_SETS.items() if j.ddq_min == -j.ddq_max]


@pytest.mark.parametrize("name", SYMMETRIC_SETS)
def test_matches_the_paper_transcription(name):
    joint, dt = ref.PARAMETER_SETS[name]
    rng = np.random.default_rng(7 + len(name))
    span = joint.q_max - joint.q_min
    # Uniform states of F strictly inside the position limits (where the printed algorithm
    # is well defined), viable or not, plus the stratified viable sample.
    q_box = joint.q_min + span * rng.uniform(1e-6, 1 - 1e-6, 200)
    dq_box = joint.dq_max * rng.uniform(-1.0, 1.0, 200)
    q_v, dq_v = ref.sample_viable_states(joint, rng, 200)
    inside = (q_v > joint.q_min) & (q_v < joint.q_max)
    q = np.concatenate([q_box, q_v[inside]])
    dq = np.concatenate([dq_box, dq_v[inside]])
    info = acc_bounds_with_info(q[:, None], dq[:, None], limits_of(joint), dt)
    checked = 0
    for i in range(q.size):
        lb, ub, lower, upper = ref.paper_algorithm_3(q[i], dq[i], joint, dt)
        # Rounding of the printed formulas (the quadratic formula cancels near the
        # boundary of Vc): relative 1e-9 plus the terms' own scales times 1e-13.
        scale = (abs(q[i]) + joint.q_max - joint.q_min) / dt**2 + (abs(dq[i]) + joint.dq_max) / dt
        tol = 1e-9 * joint.ddq_max + 1e-13 * scale
        for c in (Constraint.POSITION, Constraint.VELOCITY, Constraint.VIABILITY):
            assert info.lower[c, i, 0] == pytest.approx(lower[c], abs=tol), (q[i], dq[i], c)
            assert info.upper[c, i, 0] == pytest.approx(upper[c], abs=tol), (q[i], dq[i], c)
        if lb <= ub:
            checked += 1
            assert info.lb[i, 0] == pytest.approx(lb, abs=tol)
            assert info.ub[i, 0] == pytest.approx(ub, abs=tol)
    assert checked > 100


# --------------------------------------------------------------------------------------------
# Edge states of V: the value must be the exact one, with no repair
# --------------------------------------------------------------------------------------------

DYADIC, DT8 = ref.DYADIC, 0.125  # q in [-0.5, 0.5], dq_max = 2, ddq_max = 8, dt = 1/8
FIG4, DT4 = ref.FIG4, 0.01
BIG = ref.Joint(-1e4, 1e4, 1e4, 1e4)

EDGE_STATES = {
    # At (q_max, 0) the position allows a <= 0 (q_max + t^2 a / 2 <= q_max) and full braking
    # keeps everything else (next state (2 - 6e-4, -0.12)). Algorithm 1 as printed is 0/0 here.
    "at q_max at rest": (FIG4, DT4, 2.0, 0.0, (-12.0, 0.0)),
    "at q_min at rest": (FIG4, DT4, -2.0, 0.0, (0.0, 12.0)),
    "at q_max at rest, dt 1e-5": (FIG4, 1e-5, 2.0, 0.0, (-12.0, 0.0)),
    "at q_max at rest, limits 1e4": (BIG, DT4, 1e4, 0.0, (-1e4, 0.0)),
    # On the curve (8): dq = 1 = sqrt(2 * 8 * (0.5 - 0.4375)), exactly in binary. Only full
    # braking stays below the curve; it reaches (0.5, 0) at t = dt exactly: the set is {-8}.
    "on the viability boundary": (DYADIC, DT8, 0.4375, 1.0, (-8.0, -8.0)),
    "on the viability boundary, mirrored": (DYADIC, DT8, -0.4375, -1.0, (8.0, 8.0)),
    # Velocity limit: (dq_max - dq) / dt = 0 and full braking is allowed.
    "at +dq_max": (FIG4, DT4, 0.0, 2.0, (-12.0, 0.0)),
    "at -dq_max": (FIG4, DT4, 0.0, -2.0, (0.0, 12.0)),
    "at +dq_max, limits 1e4": (BIG, DT4, 0.0, 1e4, (-1e4, 0.0)),
    # Corner of the viability curve and the velocity limit: dq = 2 = sqrt(2 * 8 * 0.25).
    "viability boundary at dq_max": (DYADIC, DT8, 0.25, 2.0, (-8.0, -8.0)),
    # Zero discriminant of Algorithm 2: dq = ddq_max dt / 2 = 0.5, q_max - q = ddq_max dt^2 / 8
    # = 1/64 (checked in test_viability_bounds); this is also on the curve (8), so {-8}.
    "zero discriminant": (DYADIC, DT8, 0.5 - 1.0 / 64.0, 0.5, (-8.0, -8.0)),
}


@pytest.mark.parametrize("name", sorted(EDGE_STATES))
def test_edge_states(name):
    joint, dt, q, dq, expected = EDGE_STATES[name]
    lb, ub, repaired, _ = bounds_at(joint, dt, q, dq)
    assert math.isfinite(lb) and math.isfinite(ub) and lb <= ub
    assert not repaired
    tol = 1e-12 * joint.acc_scale
    assert lb == pytest.approx(expected[0], abs=tol)
    assert ub == pytest.approx(expected[1], abs=tol)
    reference = ref.solve_problem_12(joint, dt, q, dq)
    assert reference is not None
    assert reference == pytest.approx(expected, abs=1e-9 * joint.acc_scale)


# --------------------------------------------------------------------------------------------
# States outside V: the empty-interval policy
# --------------------------------------------------------------------------------------------

OUTSIDE_V = {
    # q beyond q_max: already violated, so (12) is empty; ub_kin = -inf (position) and every
    # kinematic lower bound is below -12 (position 2 (-4.000001) / 1e-4, velocity -200,
    # full braking keeps the next state viable toward q_min), so both clip to -12:
    # full braking away from q_max.
    "beyond q_max": (FIG4, DT4, 2.0 + 1e-6, 0.0, -12.0),
    "beyond q_min": (FIG4, DT4, -2.0 - 1e-6, 0.0, 12.0),
    # dq = 2.2 > dq_max + ddq_max dt = 2.12: the velocity bound (2 - 2.2) / 0.01 = -20 is
    # beyond -12; lower bounds: velocity -420, position -40440: full braking.
    "beyond dq_max": (FIG4, DT4, 0.0, 2.2, -12.0),
    "beyond -dq_max": (FIG4, DT4, 0.0, -2.2, 12.0),
    # (1.9, 1.8) is above the curve (8): sqrt(24 * 0.1) = 1.55. Full braking still ends at
    # (1.9174, 1.68), where the curve is sqrt(24 * 0.0826) = 1.41: nothing is feasible; the
    # viability bound is (w_3 - 1.8) / 0.01 = -38.1 < -12: full braking.
    "non-viable velocity": (FIG4, DT4, 1.9, 1.8, -12.0),
    "non-viable velocity, mirrored": (FIG4, DT4, -1.9, -1.8, 12.0),
    "far outside": (FIG4, DT4, 5.0, 5.0, -12.0),
    "beyond q_max, limits 1e4": (BIG, DT4, 1e4 + 1.0, 0.0, -1e4),
    # One ulp above the curve (8) at the exact boundary state: the one-point interval {-8}
    # of the boundary state becomes empty; the policy returns the point -8 itself
    # (ub_kin = -8 (1 + 2^-52) clips to -8).
    "one ulp above the viability boundary": (DYADIC, DT8, 0.4375, np.nextafter(1.0, 2.0), -8.0),
}


@pytest.mark.parametrize("name", sorted(OUTSIDE_V))
def test_states_outside_v_follow_the_policy(name):
    joint, dt, q, dq, expected = OUTSIDE_V[name]
    assert not ref.exactly_viable(joint, q, dq)
    assert ref.solve_problem_12(joint, dt, q, dq) is None  # truly empty
    lb, ub, repaired, _ = bounds_at(joint, dt, q, dq)
    assert math.isfinite(lb) and lb == ub
    # An interval split by rounding (one ulp off the boundary) is not a repair: it is the
    # one-point interval of a boundary state, and ``repaired`` means "outside by more".
    assert repaired == (name != "one ulp above the viability boundary")
    assert joint.ddq_min <= lb <= joint.ddq_max
    assert lb == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_output_is_finite_at_a_limit_with_a_tiny_outward_velocity(side):
    # Found while writing these tests (the hypothesis mirror property finds it under the dev
    # profile): q = q_max, dq = 1e-200, where dq^2 underflows and the printed Algorithm 1
    # divides 0 by 0. Exactly, no acceleration keeps q(t) <= q_max there (eq. (8) allows
    # dq <= 0); but the state is at rest on the limit up to rounding (docs/settling_bounds.md,
    # Section 5), so the interval ignores the outward ulp and stops it: finite, not repaired.
    joint, dt = ref.Joint(0.0, 1.0, 1.0, 1.0), 0.1
    q = joint.q_max if side > 0 else joint.q_min
    for dq in (1e-150, 1e-200):
        lb, ub, repaired, _ = bounds_at(joint, dt, q, side * dq)
        assert math.isfinite(lb) and math.isfinite(ub), (dq, lb, ub)
        # at rest on the limit up to rounding: the interval is every braking down to the one
        # that stops the residual velocity (-dq / dt), not a repair
        assert not repaired
        assert (lb, ub) == ((-1.0, -dq / dt) if side > 0 else (dq / dt, 1.0))


def test_small_overspeed_is_an_interval_that_recovers_the_velocity():
    # dq = 2.05 > dq_max = 2 is outside F, so (12) (which asks (q(t), dq(t)) in F from t = 0)
    # is empty. Algorithm 3 constrains the velocity at t = dt only (eq. (23)), so the core
    # returns the paper's interval [-12, (2 - 2.05) / 0.01 = -5] without repair: every
    # acceleration in it brings |dq(dt)| back within dq_max.
    lb, ub, repaired, _ = bounds_at(FIG4, DT4, 0.0, 2.05)
    assert ref.solve_problem_12(FIG4, DT4, 0.0, 2.05) is None
    assert not repaired
    assert (lb, ub) == pytest.approx((-12.0, -5.0), rel=1e-12)
    assert (lb, ub) == pytest.approx(ref.paper_algorithm_3(0.0, 2.05, FIG4, DT4)[:2], rel=1e-12)
    for a in np.linspace(lb, ub, 11):
        assert abs(2.05 + DT4 * a) <= FIG4.dq_max * (1 + 1e-15)


def test_resolve_empty_intervals_by_hand():
    # Non-empty intervals pass unchanged; an empty one becomes (clip(lb) + clip(ub)) / 2 with
    # clip onto [-12, 12]: (-12, -200) -> -12 (full braking), (3, -20) -> (3 - 12) / 2.
    lb, ub, empty = resolve_empty_intervals([-12.0, 5.0, 3.0], [-200.0, 6.0, -20.0], -12.0, 12.0)
    assert lb.tolist() == [-12.0, 5.0, -4.5]
    assert ub.tolist() == [-12.0, 6.0, -4.5]
    assert empty.tolist() == [True, False, True]


def test_repaired_bounds_are_the_policy_applied_to_the_raw_bounds():
    limits = limits_of(FIG4, ref.Joint(-1.0, 0.5, 3.0, 20.0, -5.0))
    rng = np.random.default_rng(4)
    q = rng.uniform(-2.5, 2.5, (300, 2))
    dq = rng.uniform(-3.0, 3.0, (300, 2))
    info = acc_bounds_with_info(q, dq, limits, DT4)
    raw_lb, raw_ub = info.lower.max(axis=0), info.upper.min(axis=0)
    assert np.array_equal(info.repaired, raw_lb > raw_ub) and info.repaired.any()
    lb, ub, empty = resolve_empty_intervals(raw_lb, raw_ub, limits.ddq_min, limits.ddq_max)
    np.testing.assert_array_equal(empty, info.repaired)
    np.testing.assert_array_equal(lb, info.lb)
    np.testing.assert_array_equal(ub, info.ub)


def test_repaired_mask_is_per_joint():
    limits = limits_of(FIG4, FIG4, FIG4)
    info = acc_bounds_with_info([2.0 + 1e-6, 0.0, 1.9], [0.0, 0.0, 1.8], limits, DT4)
    assert info.repaired.tolist() == [True, False, True]
    assert info.lb.tolist() == [-12.0, -12.0, -12.0]
    assert info.ub.tolist() == [-12.0, 12.0, -12.0]


# --------------------------------------------------------------------------------------------
# AccBounds: per-constraint terms and active constraints
# --------------------------------------------------------------------------------------------


def test_per_constraint_terms_are_the_individual_functions():
    joints = [FIG3, ref.Joint(-1.0, 0.5, 3.0, 20.0, -5.0)]
    limits = limits_of(*joints)
    rng = np.random.default_rng(3)
    q = rng.uniform(-1.2, 1.2, (50, 2))
    dq = rng.uniform(-3.5, 3.5, (50, 2))
    info = acc_bounds_with_info(q, dq, limits, DT3)
    assert info.lower.shape == info.upper.shape == (4, 50, 2)
    for constraint, function in [
        (Constraint.POSITION, acc_bounds_from_pos_limits),
        (Constraint.VELOCITY, acc_bounds_from_vel_limits),
        (Constraint.VIABILITY, acc_bounds_from_viability),
    ]:
        lb, ub = function(q, dq, limits, DT3)
        np.testing.assert_array_equal(info.lower[constraint], lb)
        np.testing.assert_array_equal(info.upper[constraint], ub)
    np.testing.assert_array_equal(info.upper[Constraint.ACCELERATION], [[10.0, 20.0]] * 50)
    np.testing.assert_array_equal(info.lower[Constraint.ACCELERATION], [[-10.0, -5.0]] * 50)
    # Unrepaired bounds are the tightest terms, and the active index points at them.
    ok = ~info.repaired
    assert ok.sum() > 10 and (~ok).sum() > 10
    np.testing.assert_array_equal(info.ub[ok], info.upper.min(axis=0)[ok])
    np.testing.assert_array_equal(info.lb[ok], info.lower.max(axis=0)[ok])
    picked_up = np.take_along_axis(info.upper, info.active_upper[None], axis=0)[0]
    picked_lo = np.take_along_axis(info.lower, info.active_lower[None], axis=0)[0]
    np.testing.assert_array_equal(picked_up[ok], info.ub[ok])
    np.testing.assert_array_equal(picked_lo[ok], info.lb[ok])
    lb, ub = acc_bounds(q, dq, limits, DT3)
    np.testing.assert_array_equal(lb, info.lb)
    np.testing.assert_array_equal(ub, info.ub)


def test_each_constraint_index_holds_that_constraint_of_algorithm_3():
    """``lower[c]``/``upper[c]`` are the paper's bounds of constraint ``c``, line by line."""
    rng = np.random.default_rng(21)
    joint = FIG3
    states = ref.sample_viable_states(joint, rng, 200)
    q = np.array([s[0] for s in states])
    dq = np.array([s[1] for s in states])
    info = acc_bounds_with_info(q[:, None], dq[:, None], limits_of(joint), DT3)
    for i, (qi, dqi) in enumerate(zip(q, dq, strict=True)):
        _, _, lower, upper = ref.paper_algorithm_3(qi, dqi, joint, DT3)
        for c in Constraint:
            scale = 1.0 + abs(upper[c])
            assert info.upper[c, i, 0] == pytest.approx(upper[c], rel=1e-9, abs=1e-9 * scale)
            assert info.lower[c, i, 0] == pytest.approx(lower[c], rel=1e-9, abs=1e-9 * scale)


# --------------------------------------------------------------------------------------------
# Broadcasting
# --------------------------------------------------------------------------------------------

THREE = [FIG3, FIG4, ref.Joint(-1.0, 0.5, 3.0, 20.0, -5.0)]


def test_joints_are_independent():
    """Each joint's bounds in a batch of three joints are those of the joint alone (one-joint
    limits); the batch against single states is the contract of test_model_contract.py."""
    limits = limits_of(*THREE)
    q, dq = ref.random_states(np.random.default_rng(11), (5, 3), THREE)
    lb, ub = acc_bounds(q, dq, limits, DT4)
    assert not (lb == ub).all()
    for i in range(5):
        for k in range(3):
            for j in range(3):
                s_lb, s_ub = acc_bounds([q[i, k, j]], [dq[i, k, j]], limits_of(THREE[j]), DT4)
                assert (s_lb[0], s_ub[0]) == (lb[i, k, j], ub[i, k, j])


def test_state_arguments_broadcast_against_each_other():
    limits = limits_of(*THREE)
    q, _ = ref.random_states(np.random.default_rng(12), (5, 3), THREE)
    dq = np.array([0.1, -0.2, 0.3])
    lb, ub = acc_bounds(q, dq, limits, DT4)
    full_lb, full_ub = acc_bounds(q, np.broadcast_to(dq, q.shape), limits, DT4)
    np.testing.assert_array_equal(lb, full_lb)
    np.testing.assert_array_equal(ub, full_ub)
    # A scalar state broadcasts over the joints.
    lb, ub = acc_bounds(0.0, 0.0, limits, DT4)
    assert lb.shape == (3,)
    np.testing.assert_array_equal(lb, acc_bounds(np.zeros(3), np.zeros(3), limits, DT4)[0])


def test_calculator_is_algorithm_3_and_keeps_no_state_between_calls():
    """The calculator against the paper's transcription, in every call form, in any order."""
    limits = limits_of(*THREE)
    q, dq = ref.random_states(np.random.default_rng(15), (200,), THREE)
    calculator = AccBoundsCalculator(limits, DT4)
    first_lb, first_ub = calculator(q, dq)
    calculator(q[:3, :1].repeat(3, axis=1), dq[:3, :1].repeat(3, axis=1))  # another batch
    out = (np.empty_like(q), np.empty_like(q))
    calculator(q, dq, out=out)
    info = calculator.with_info(q, dq)
    compared = 0
    for got_lb, got_ub in ((first_lb, first_ub), out, (info.lb, info.ub)):
        for i in range(q.shape[0]):
            for j, joint in enumerate(THREE[:2]):  # the transcription has symmetric limits
                if not ref.exactly_viable(joint, q[i, j], dq[i, j]):
                    continue  # the transcription holds inside Vc; outside, the policy does
                lb, ub, _, _ = ref.paper_algorithm_3(q[i, j], dq[i, j], joint, DT4)
                assert got_lb[i, j] == pytest.approx(lb, rel=1e-9, abs=1e-9)
                assert got_ub[i, j] == pytest.approx(ub, rel=1e-9, abs=1e-9)
                compared += 1
    assert compared > 3 * 200  # most of the 2 x 200 joint-states lie inside Vc
