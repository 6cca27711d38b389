"""The heuristics Algorithm 3 replaces (core.baselines): eq. (2) and a braking-distance bound."""

import math

import core_reference as ref
import numpy as np
import pytest

from core import JointLimits, acc_bounds, braking_distance_acc_bounds, naive_acc_bounds

FIG4, DT = ref.FIG4, 0.01
LIMITS4 = JointLimits(-2.0, 2.0, 2.0, 12.0)
JOINTS = [ref.FIG3, FIG4, ref.Joint(-1.0, 0.5, 3.0, 20.0, -5.0)]
LIMITS = JointLimits(
    [j.q_min for j in JOINTS],
    [j.q_max for j in JOINTS],
    [j.dq_max for j in JOINTS],
    [j.ddq_max for j in JOINTS],
    [j.ddq_min for j in JOINTS],
)


def eq_2(q, dq, joint, dt):
    """Eq. (2), written out for one joint."""
    ub = min(joint.ddq_max, (joint.dq_max - dq) / dt, 2 / dt**2 * (joint.q_max - q - dt * dq))
    lb = max(joint.ddq_min, (-joint.dq_max - dq) / dt, 2 / dt**2 * (joint.q_min - q - dt * dq))
    return lb, ub


def random_states(seed, n=300):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, (n, 3)), rng.uniform(-3.5, 3.5, (n, 3))


@pytest.mark.parametrize("dt", [0.1, 0.01, 0.05])
def test_naive_bounds_are_eq_2(dt):
    q, dq = random_states(61)
    lb, ub = naive_acc_bounds(q, dq, LIMITS, dt)
    for i in range(q.shape[0]):
        for j, joint in enumerate(JOINTS):
            e_lb, e_ub = eq_2(q[i, j], dq[i, j], joint, dt)
            assert lb[i, j] == pytest.approx(e_lb, rel=1e-13, abs=1e-12)
            assert ub[i, j] == pytest.approx(e_ub, rel=1e-13, abs=1e-12)


def test_naive_bounds_can_be_incompatible():
    # (1.99, 2) is in F. Eq. (2): ub = min(12, (2 - 2) / 0.01, 2 (2 - 1.99 - 0.02) / 1e-4)
    # = -200, lb = max(-12, -400, 2 (-2 - 1.99 - 0.02) / 1e-4) = -12 > ub.
    lb, ub = naive_acc_bounds([1.99], [2.0], LIMITS4, DT)
    assert lb[0] == pytest.approx(-12.0) and ub[0] == pytest.approx(-200.0)
    assert lb[0] > ub[0]  # returned as such, not repaired
    # Algorithm 3 at the same state returns a usable (repaired) point instead.
    a_lb, a_ub = acc_bounds([1.99], [2.0], LIMITS4, DT)
    assert a_lb[0] <= a_ub[0]


def test_naive_control_reaches_incompatible_bounds_from_a_viable_state():
    # The paper's point: following eq. (2) from (1, 0) at its upper bound keeps every step
    # "feasible" until the joint is too fast to stop, and eq. (2) then has lb > ub.
    q, dq = 1.0, 0.0
    assert ref.exactly_viable(FIG4, q, dq)
    for _ in range(400):
        lb, ub = naive_acc_bounds([q], [dq], LIMITS4, DT)
        if lb[0] > ub[0]:
            break
        q, dq = ref.integrate(q, dq, float(ub[0]), DT)
    else:
        pytest.fail("eq. (2) never became incompatible")
    assert q <= FIG4.q_max and not ref.exactly_viable(FIG4, q, dq)


def test_naive_upper_bound_exceeds_the_exact_one():
    # (1.85, 1.8) is viable (sqrt(24 * 0.15) = 1.90 > 1.8) but must brake now: eq. (2) allows
    # full acceleration, 12, while the solution of (12) is negative.
    assert ref.exactly_viable(FIG4, 1.85, 1.8)
    _, naive_ub = naive_acc_bounds([1.85], [1.8], LIMITS4, DT)
    _, exact_ub = ref.solve_problem_12(FIG4, DT, 1.85, 1.8)
    assert naive_ub[0] == 12.0 and exact_ub < 0.0
    assert acc_bounds([1.85], [1.8], LIMITS4, DT)[1][0] == pytest.approx(exact_ub, abs=1e-9)
    # And the naive choice leaves V.
    q_next, dq_next = ref.integrate(1.85, 1.8, 12.0, DT)
    assert not ref.exactly_viable(FIG4, q_next, dq_next)


def test_braking_distance_bounds():
    # Eq. (2) and dq(dt) <= sqrt(2 |ddq_min| (q_max - q)) (eq. (8) at the current position),
    # dq(dt) >= -sqrt(2 ddq_max (q - q_min)).
    q, dq = random_states(62)
    lb, ub = braking_distance_acc_bounds(q, dq, LIMITS, DT)
    for i in range(q.shape[0]):
        for j, joint in enumerate(JOINTS):
            e_lb, e_ub = eq_2(q[i, j], dq[i, j], joint, DT)
            up = math.sqrt(2 * joint.brake_up * max(joint.q_max - q[i, j], 0.0))
            down = math.sqrt(2 * joint.brake_down * max(q[i, j] - joint.q_min, 0.0))
            e_ub = min(e_ub, (up - dq[i, j]) / DT)
            e_lb = max(e_lb, (-down - dq[i, j]) / DT)
            assert ub[i, j] == pytest.approx(e_ub, rel=1e-12, abs=1e-10)
            assert lb[i, j] == pytest.approx(e_lb, rel=1e-12, abs=1e-10)


def test_braking_distance_bound_is_not_exact():
    # At (1.85, 1.8) the heuristic still allows 9.74 > 0 where (12) requires braking.
    _, ub = braking_distance_acc_bounds([1.85], [1.8], LIMITS4, DT)
    expected = (math.sqrt(2 * 12 * 0.15) - 1.8) / DT
    assert ub[0] == pytest.approx(expected, rel=1e-10)
    assert ub[0] > ref.solve_problem_12(FIG4, DT, 1.85, 1.8)[1] + 1.0
