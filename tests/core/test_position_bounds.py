"""Algorithm 1 (core.kernel.sides.position_bound, through core.paper): position limits over
the whole time step, eq. (13)."""

import math

import core_reference as ref
import numpy as np
import pytest

from core import JointLimits
from core.paper import acc_bounds_from_pos_limits

FIG3, DT = ref.FIG3, 0.1
LIMITS = JointLimits(FIG3.q_min, FIG3.q_max, FIG3.dq_max, FIG3.ddq_max)
BIG = 1e6  # bracket of the single-constraint reference bisection, far beyond any bound here


def core_position_bounds(q, dq, limits=LIMITS, dt=DT):
    lb, ub = acc_bounds_from_pos_limits(np.array([q]), np.array([dq]), limits, dt)
    return float(lb[0]), float(ub[0])


def reference_upper(q, dq, joint=FIG3, dt=DT):
    """Largest a with q + t dq + t^2 a / 2 <= q_max on [0, dt], by exact bisection."""
    return ref.single_constraint_upper_bound(ref.ExactStep(joint, dt, q, dq).position_upper_ok, BIG)


def reference_lower(q, dq, joint=FIG3, dt=DT):
    return -reference_upper(-q, -dq, joint.mirrored(), dt)


def test_hand_case_at_rest():
    # dq = 0: the parabola q + t^2 a / 2 is monotone on [0, dt], so only t = dt matters:
    # a <= 2 (0.5 - 0) / 0.01 = 100 and a >= 2 (-0.5 - 0) / 0.01 = -100.
    assert core_position_bounds(0.0, 0.0) == pytest.approx((-100.0, 100.0), rel=1e-15)


def test_hand_case_apex_inside_the_step():
    # (0.49, 0.3): braking puts the apex inside the step; the apex height q + dq^2 / (2 |a|)
    # equals q_max for |a| = 0.09 / 0.02 = 4.5, reached at t* = 0.3 / 4.5 < 0.1. The end-point
    # bound 2 (0.01 - 0.03) / 0.01 = -4 alone would let the apex overshoot.
    lb, ub = core_position_bounds(0.49, 0.3)
    assert ub == pytest.approx(-4.5, rel=1e-14)
    assert lb == pytest.approx(2 * (-0.5 - 0.49 - 0.03) / 0.01, rel=1e-14)  # -204
    _, p_hi = ref.step_position_extrema(0.49, 0.3, -4.0, DT)
    assert p_hi > FIG3.q_max  # why -4 is not enough


def test_hand_case_at_the_limit_at_rest():
    # (q_max, 0): q_max + t^2 a / 2 <= q_max iff a <= 0. The printed Algorithm 1 computes
    # ddq_M2 = -0 / 0 here; the bound must be the finite 0.
    lb, ub = core_position_bounds(FIG3.q_max, 0.0)
    assert ub == 0.0
    assert lb == pytest.approx(2 * (FIG3.q_min - FIG3.q_max) / DT**2, rel=1e-15)  # -200
    lb, ub = core_position_bounds(FIG3.q_min, 0.0)
    assert (lb, ub) == pytest.approx((0.0, 200.0), rel=1e-15)


def test_apex_exactly_at_the_end_of_the_step():
    # 2 (q_max - q) = dt dq: ddq_M1 = ddq_M2 = ddq_M3 = -dq / dt, all -8 here (binary-exact).
    joint, dt = ref.DYADIC, 0.125
    limits = JointLimits(joint.q_min, joint.q_max, joint.dq_max, joint.ddq_max)
    assert ref.paper_orderings_position(0.4375, 1.0, joint.q_max, dt) == (-8.0, -8.0, -8.0)
    assert core_position_bounds(0.4375, 1.0, limits, dt)[1] == -8.0


def test_outside_the_limit_admits_no_acceleration():
    # Beyond q_max, or at q_max moving outward, q(t) > q_max for small t whatever a is.
    for q, dq in [(0.5 + 1e-9, 0.0), (0.6, -0.5), (0.5, 1e-9)]:
        assert reference_upper(q, dq) == -math.inf
        assert core_position_bounds(q, dq)[1] == -math.inf
        assert core_position_bounds(-q, -dq)[0] == math.inf


@pytest.mark.parametrize("dq", [1e-150, 1e-200, 5e-324])
def test_at_the_limit_moving_outward_slowly_admits_no_acceleration(dq):
    # Found while writing these tests (see the report): at d = q_max - q = 0 with a tiny
    # outward velocity, dq^2 underflows to 0 while dt dq does not, so the apex branch computes
    # 0 / -0 = NaN instead of the documented -inf. q(t) = q_max + t dq + t^2 a / 2 > q_max
    # for small t whatever a is, so -inf is the exact bound (the reference agrees).
    assert reference_upper(FIG3.q_max, dq) == -math.inf
    assert core_position_bounds(FIG3.q_max, dq)[1] == -math.inf
    assert core_position_bounds(FIG3.q_min, -dq)[0] == math.inf


# --------------------------------------------------------------------------------------------
# The six orderings of Fig. 2a (upper side): M1 = -dq/dt, M2 = -dq^2/(2 d), M3 = 2(d - dt dq)/dt^2
# --------------------------------------------------------------------------------------------
# In units of dq/dt and with x = dt dq / (2 d): M1 = -1, M2 = -x, M3 = 1/x - 2, and
# M3 - M2 = (1 - x)^2 / x. So, for d = q_max - q:
#   d > 0, dq > 0, x < 1:  M1 < M2 < M3                     (apex after the step: M3)
#   d > 0, dq > 0, x > 1:  M2 < M3 < M1                     (apex inside: M2)
#   d > 0, dq < 0:         M2 < M1 < M3                     (moving away: M3)
#   d < 0, dq > 0:         M3 < M1 < M2                     (beyond q_max: empty)
#   d < 0, dq < 0, dt |dq| > 2 |d|:  M1 < M3 < M2           (beyond q_max: empty)
#   d < 0, dq < 0, dt |dq| < 2 |d|:  M3 < M2 < M1           (beyond q_max: empty)
# Every ordering is realised somewhere in the plane; inside the position limits only the
# first three, and the one that makes (22) disconnected, M2 < M1 < M3, only with dq < 0,
# where (22) does not apply (the extremum is then a minimum) and the bound is M3.

ORDERINGS = {
    "M1 < M2 < M3": (0.0, 1.0, 80.0),  # M3 = 2 (0.5 - 0.1) / 0.01
    "M2 < M3 < M1": (0.49, 0.3, -4.5),  # M2 = -0.09 / 0.02
    "M2 < M1 < M3": (0.0, -1.0, 120.0),  # M3 = 2 (0.5 + 0.1) / 0.01
    "M3 < M1 < M2": (0.51, 1.0, -math.inf),
    "M1 < M3 < M2": (0.51, -1.0, -math.inf),
    "M3 < M2 < M1": (0.6, -0.5, -math.inf),
}


def ordering_of(q, dq, q_max=FIG3.q_max, dt=DT):
    m1, m2, m3 = ref.paper_orderings_position(q, dq, q_max, dt)
    values = {"M1": m1, "M2": m2, "M3": m3}
    names = sorted(values, key=values.get)
    assert len(set(values.values())) == 3
    return " < ".join(names)


@pytest.mark.parametrize("ordering", sorted(ORDERINGS))
def test_each_ordering_of_fig_2a(ordering):
    q, dq, expected = ORDERINGS[ordering]
    assert ordering_of(q, dq) == ordering
    ub = core_position_bounds(q, dq)[1]
    reference = reference_upper(q, dq)
    if math.isinf(expected):
        assert ub == reference == expected
    else:
        assert ub == pytest.approx(expected, rel=1e-14)
        assert reference == pytest.approx(expected, rel=1e-12)
        assert ub == pytest.approx(ref.paper_algorithm_1(q, dq, FIG3.q_min, FIG3.q_max, DT)[1])
    # The lower side is the same analysis mirrored.
    assert core_position_bounds(-q, -dq)[0] == pytest.approx(-ub, rel=1e-15)


def test_disconnected_ordering_never_occurs_where_22_applies():
    # Over a grid of states inside the position limits with dq > 0 (where (22) is used), only
    # the two connected orderings occur, both of them.
    seen = set()
    for q in np.linspace(FIG3.q_min, FIG3.q_max, 201)[:-1]:
        for dq in np.linspace(0.0, FIG3.dq_max, 101)[1:]:
            m1, m2, m3 = ref.paper_orderings_position(q, dq, FIG3.q_max, DT)
            assert not (m2 < m1 < m3), (q, dq)
            gaps = np.diff(np.sort([m1, m2, m3]))
            if gaps.min() > 1e-9 * abs(m1):  # x = 1 makes all three equal: a tie, not an order
                seen.add(ordering_of(q, dq))
    assert seen == {"M1 < M2 < M3", "M2 < M3 < M1"}


def test_feasible_set_of_the_position_constraint_is_the_computed_interval():
    # Exact membership test on an acceleration grid: the feasible accelerations form one
    # interval, and it is [lb, ub] of Algorithm 1 (up to the grid's resolution).
    accelerations = np.linspace(-300.0, 300.0, 241)
    for q in np.linspace(FIG3.q_min, FIG3.q_max, 9):
        for dq in np.linspace(-FIG3.dq_max, FIG3.dq_max, 9):
            step = ref.ExactStep(FIG3, DT, q, dq)
            ok = np.array([step.position_ok(a) for a in accelerations])
            if ok.any():
                first, last = np.flatnonzero(ok)[[0, -1]]
                assert ok[first : last + 1].all(), (q, dq)  # connected
            lb, ub = core_position_bounds(q, dq)
            inside = (accelerations >= lb) & (accelerations <= ub)
            near_end = np.minimum(abs(accelerations - lb), abs(accelerations - ub)) < 1e-9
            np.testing.assert_array_equal(ok[~near_end], inside[~near_end], err_msg=f"{q}, {dq}")


# --------------------------------------------------------------------------------------------
# Against the exact reference and the printed algorithm on random states
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["fig3", "fig4", "fig4_dt_1e-5", "limits_1e4", "asymmetric"])
def test_matches_exact_reference_on_random_states(name):
    joint, dt = ref.PARAMETER_SETS[name]
    limits = JointLimits(joint.q_min, joint.q_max, joint.dq_max, joint.ddq_max, joint.ddq_min)
    rng = np.random.default_rng(21)
    span = joint.q_max - joint.q_min
    # States near q_max, where the bound is finite and moderate, plus uniform ones.
    gap = span * 10.0 ** rng.uniform(-8, 0, 60)
    q = np.concatenate([joint.q_max - gap, joint.q_min + gap])
    dq = joint.dq_max * rng.uniform(-1.0, 1.0, q.size)
    lb, ub = acc_bounds_from_pos_limits(q, dq, limits, dt)
    for i in range(q.size):
        # Search bracket (not the answer): beyond 2 (span + dt dq_max) / dt^2 and the apex
        # value dq^2 / (2 d) of either side.
        d = min(joint.q_max - q[i], q[i] - joint.q_min)
        big = 8 * ((span + dt * joint.dq_max) / dt**2 + dq[i] ** 2 / d)
        upper = ref.single_constraint_upper_bound(
            ref.ExactStep(joint, dt, q[i], dq[i]).position_upper_ok, big
        )
        lower = -ref.single_constraint_upper_bound(
            ref.ExactStep(joint.mirrored(), dt, -q[i], -dq[i]).position_upper_ok, big
        )
        assert ub[i] == pytest.approx(upper, rel=1e-12, abs=1e-9), (q[i], dq[i])
        assert lb[i] == pytest.approx(lower, rel=1e-12, abs=1e-9), (q[i], dq[i])


def test_matches_printed_algorithm_1():
    rng = np.random.default_rng(22)
    for joint, dt in [(FIG3, DT), (ref.FIG4, 0.01), (ref.FIG4, 1e-5)]:
        limits = JointLimits(joint.q_min, joint.q_max, joint.dq_max, joint.ddq_max)
        span = joint.q_max - joint.q_min
        q = joint.q_min + span * rng.uniform(1e-9, 1 - 1e-9, 300)
        dq = joint.dq_max * rng.uniform(-1.0, 1.0, 300)
        # dq = 0 exactly, including at both limits: the one place the transcription changes
        # the printed text (0/0 avoided).
        q = np.concatenate([q, [joint.q_max, joint.q_min, 0.0]])
        dq = np.concatenate([dq, [0.0, 0.0, 0.0]])
        lb, ub = acc_bounds_from_pos_limits(q, dq, limits, dt)
        for i in range(q.size):
            p_lb, p_ub = ref.paper_algorithm_1(q[i], dq[i], joint.q_min, joint.q_max, dt)
            tol = 1e-13 * (span / dt**2 + joint.dq_max / dt)
            assert lb[i] == pytest.approx(p_lb, abs=tol), (q[i], dq[i])
            assert ub[i] == pytest.approx(p_ub, abs=tol), (q[i], dq[i])


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # outside (11) on purpose
def test_does_not_depend_on_velocity_or_acceleration_limits():
    other = JointLimits(FIG3.q_min, FIG3.q_max, 100.0, 1.0, -50.0)
    q, dq = np.linspace(-0.5, 0.5, 11), np.linspace(-2, 2, 11)
    for a, b in zip(
        acc_bounds_from_pos_limits(q, dq, LIMITS, DT),
        acc_bounds_from_pos_limits(q, dq, other, DT),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)
