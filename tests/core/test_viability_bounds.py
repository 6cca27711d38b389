"""Algorithm 2 (core.kernel.sides.viability_bound, through core.paper): the next state must be
viable, eqs. (24)-(29)."""

import math

import core_reference as ref
import numpy as np
import pytest
from core_support import limits_of

from core.paper import acc_bounds_from_viability

FIG3, DT = ref.FIG3, 0.1


def core_viability_bounds(q, dq, joint=FIG3, dt=DT):
    lb, ub = acc_bounds_from_viability(np.array([q]), np.array([dq]), limits_of(joint), dt)
    return float(lb[0]), float(ub[0])


def reference_upper(q, dq, joint=FIG3, dt=DT, big=1e6):
    """Largest a whose next state satisfies (24), evaluated directly, by exact bisection."""
    return ref.single_constraint_upper_bound(ref.ExactStep(joint, dt, q, dq).viable_upper_ok, big)


def reference_lower(q, dq, joint=FIG3, dt=DT, big=1e6):
    step = ref.ExactStep(joint.mirrored(), dt, -q, -dq)
    return -ref.single_constraint_upper_bound(step.viable_upper_ok, big)


def test_hand_case_at_rest():
    # (0, 0): (0.1 a)^2 <= 20 (0.5 - 0.005 a) <=> 0.01 a^2 + 0.1 a - 10 <= 0, whose larger
    # root is a = 5 (sqrt(41) - 1); the lower bound is its mirror.
    expected = 5.0 * (math.sqrt(41.0) - 1.0)
    assert core_viability_bounds(0.0, 0.0) == pytest.approx((-expected, expected), rel=1e-14)


def test_hand_case_stopping_within_the_step():
    # (0.49, 0.3): dt dq = 0.03 > 2 (q_max - q) = 0.02. Any a > -dq/dt = -3 ends the step
    # with w = 0.3 + 0.1 a > 0, and (24) squared needs w^2 <= 20 (q_max - q_next)
    # = 20 (0.01 - 0.03 - 0.005 a), negative for a > -4: only w <= 0 works, the bound is
    # ddq_1 = -3.
    assert core_viability_bounds(0.49, 0.3)[1] == pytest.approx(-3.0, rel=1e-15)


# --------------------------------------------------------------------------------------------
# The three orderings of Fig. 2b: ddq_1 = -dq/dt and the roots ddq_2 <= ddq_3 of (26)
# --------------------------------------------------------------------------------------------
# The parabola (26) has its vertex at ddq_1 - ddq_max / 2 < ddq_1, so ddq_2 < ddq_1 always:
# the ordering ddq_1 < ddq_2 <= ddq_3 (feasible set (-inf, ddq_1] U [ddq_2, ddq_3],
# disconnected) cannot occur. Its value at ddq_1 is ddq_max (dt dq - 2 d), so
#   dt dq <= 2 d:              ddq_2 <= ddq_1 <= ddq_3, the bound is ddq_3;
#   dt dq > 2 d and Delta >= 0: ddq_2 <= ddq_3 < ddq_1, the bound is ddq_1;
# and Delta < 0 (no roots: bound ddq_1) needs dt dq - 2 d > ddq_max dt^2 / 4, which no state
# of Vc has (dt dq - 2 d <= dt dq - dq^2 / ddq_max <= ddq_max dt^2 / 4 there).

ORDERINGS = {
    "ddq_2 <= ddq_1 <= ddq_3": (0.0, 0.0, 5.0 * (math.sqrt(41.0) - 1.0)),
    "ddq_2 <= ddq_3 < ddq_1": (0.49, 0.3, -3.0),
}


@pytest.mark.parametrize("ordering", sorted(ORDERINGS))
def test_each_realisable_ordering_of_fig_2b(ordering):
    q, dq, expected = ORDERINGS[ordering]
    assert ref.exactly_viable(FIG3, q, dq)
    ddq_1, ddq_2, ddq_3 = ref.paper_roots_viability(q, dq, FIG3.q_max, FIG3.ddq_max, DT)
    if ordering == "ddq_2 <= ddq_1 <= ddq_3":
        assert ddq_2 <= ddq_1 <= ddq_3
    else:
        assert ddq_2 <= ddq_3 < ddq_1
    ub = core_viability_bounds(q, dq)[1]
    assert ub == pytest.approx(expected, rel=1e-14)
    assert reference_upper(q, dq) == pytest.approx(expected, rel=1e-12)
    assert ub == pytest.approx(ref.paper_algorithm_2(q, dq, -0.5, 0.5, 10.0, DT)[1], rel=1e-12)


def test_no_real_roots_outside_vc():
    # (0.495, 0.5): dt dq - 2 d = 0.04 > ddq_max dt^2 / 4 = 0.025, so Delta < 0 and the
    # bound is ddq_1 = -5: any w > 0 ends beyond q_max. Not viable: sqrt(20 * 0.005) < 0.5.
    assert not ref.exactly_viable(FIG3, 0.495, 0.5)
    assert ref.paper_roots_viability(0.495, 0.5, 0.5, 10.0, DT)[1] is None
    assert core_viability_bounds(0.495, 0.5)[1] == pytest.approx(-5.0, rel=1e-15)
    assert reference_upper(0.495, 0.5) == pytest.approx(-5.0, rel=1e-12)


def test_disconnected_ordering_never_occurs():
    # Over a grid of F (and beyond the position limits), whenever the roots exist,
    # ddq_2 <= ddq_3 and ddq_2 < ddq_1: never ddq_1 < ddq_2. On Vc the roots always exist.
    seen = set()
    for q in np.linspace(-0.6, 0.6, 121):
        for dq in np.linspace(-2.0, 2.0, 81):
            ddq_1, ddq_2, ddq_3 = ref.paper_roots_viability(q, dq, FIG3.q_max, 10.0, DT)
            if ddq_2 is None:
                assert not ref.exactly_viable(FIG3, q, dq), (q, dq)
                seen.add("no roots")
                continue
            assert ddq_2 <= ddq_3 and not ddq_1 < ddq_2, (q, dq)
            seen.add("ddq_3 >= ddq_1" if ddq_3 >= ddq_1 else "ddq_3 < ddq_1")
    assert seen == {"no roots", "ddq_3 >= ddq_1", "ddq_3 < ddq_1"}


def test_zero_discriminant():
    # dq = ddq_max dt / 2 and q_max - q = ddq_max dt^2 / 8 give Delta = 0 exactly (binary:
    # ddq_max = 8, dt = 1/8, dq = 1/2, q = 1/2 - 1/64): a = 1/64, b = 1/4, c = 1, so
    # b^2 - 4 a c = 0 and ddq_2 = ddq_3 = -b / (2 a) = -8 < ddq_1 = -4: the bound is -4.
    joint, dt, q, dq = ref.DYADIC, 0.125, 0.5 - 1.0 / 64.0, 0.5
    _, p_ub, delta_upper, _ = ref.paper_algorithm_2(
        q, dq, joint.q_min, joint.q_max, joint.ddq_max, dt, with_discriminants=True
    )
    assert delta_upper == 0.0 and p_ub == -4.0
    assert ref.paper_roots_viability(q, dq, joint.q_max, joint.ddq_max, dt) == (-4.0, -8.0, -8.0)
    assert core_viability_bounds(q, dq, joint, dt)[1] == -4.0
    assert reference_upper(q, dq, joint, dt) == pytest.approx(-4.0, rel=1e-12)


def test_on_the_viability_boundary_the_bound_is_full_braking():
    # (0.4375, 1) with ddq_max = 8, dt = 1/8 lies on the curve (8); from there only full
    # braking follows it: the viability bound is exactly -8.
    assert core_viability_bounds(0.4375, 1.0, ref.DYADIC, 0.125)[1] == -8.0


@pytest.mark.parametrize(
    "name", ["fig3", "fig4", "fig4_dt_1e-5", "limits_1e4", "asymmetric", "asymmetric_reversed"]
)
def test_matches_exact_reference_on_random_states(name):
    joint, dt = ref.PARAMETER_SETS[name]
    rng = np.random.default_rng(31)
    q_v, dq_v = ref.sample_viable_states(joint, rng, 60)
    span = joint.q_max - joint.q_min
    q_f = joint.q_min + span * rng.uniform(0.0, 1.0, 40)  # states of F, viable or not
    dq_f = joint.dq_max * rng.uniform(-1.0, 1.0, 40)
    q, dq = np.concatenate([q_v, q_f]), np.concatenate([dq_v, dq_f])
    lb, ub = acc_bounds_from_viability(q, dq, limits_of(joint), dt)
    big = 4 * (joint.acc_scale + span / dt**2 + joint.dq_max / dt)
    tol = 1e-9 * joint.acc_scale
    for i in range(q.size):
        assert ub[i] == pytest.approx(reference_upper(q[i], dq[i], joint, dt, big), abs=tol)
        assert lb[i] == pytest.approx(reference_lower(q[i], dq[i], joint, dt, big), abs=tol)


@pytest.mark.parametrize("name", ["fig3", "fig4", "fig4_dt_1e-5", "limits_1e4", "fig1_dt_0.05"])
def test_matches_printed_algorithm_2(name):
    joint, dt = ref.PARAMETER_SETS[name]
    rng = np.random.default_rng(32)
    span = joint.q_max - joint.q_min
    q = joint.q_min + span * rng.uniform(-0.05, 1.05, 300)  # also a little beyond the limits
    dq = joint.dq_max * rng.uniform(-1.1, 1.1, 300)
    q_v, dq_v = ref.sample_viable_states(joint, rng, 100)
    q, dq = np.concatenate([q, q_v]), np.concatenate([dq, dq_v])
    lb, ub = acc_bounds_from_viability(q, dq, limits_of(joint), dt)
    for i in range(q.size):
        p_lb, p_ub = ref.paper_algorithm_2(q[i], dq[i], joint.q_min, joint.q_max, joint.ddq_max, dt)
        # The printed quadratic formula cancels near the boundary of Vc: ~eps b / a.
        tol = 1e-9 * joint.ddq_max + 1e-13 * (abs(dq[i]) + joint.dq_max) / dt
        assert ub[i] == pytest.approx(p_ub, abs=tol), (q[i], dq[i])
        assert lb[i] == pytest.approx(p_lb, abs=tol), (q[i], dq[i])


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # outside (11) on purpose
def test_braking_toward_q_max_uses_the_lower_acceleration_limit():
    # Asymmetric limits: toward q_max the joint brakes with |ddq_min| = 2, toward q_min with
    # ddq_max = 30. At (0, 0), q in [-1, 1], dt = 0.1: (0.1 a)^2 <= 2 * 2 * (1 - 0.005 a)
    # <=> 0.01 a^2 + 0.02 a - 4 = 0 -> a = -1 + sqrt(401); and (0.1 a)^2 <= 60 (1 + 0.005 a)
    # <=> 0.01 a^2 - 0.3 a - 60 = 0 -> a = 15 - sqrt(6225) for the lower bound.
    joint = ref.Joint(-1.0, 1.0, 5.0, 30.0, -2.0)
    lb, ub = core_viability_bounds(0.0, 0.0, joint, 0.1)
    assert ub == pytest.approx(-1.0 + math.sqrt(401.0), rel=1e-13)
    assert lb == pytest.approx(15.0 - math.sqrt(6225.0), rel=1e-13)
