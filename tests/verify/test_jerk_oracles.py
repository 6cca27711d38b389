"""The jerk oracles: the horizon programs against the greedy-braking simulation, hand values,
the infinite-jerk limit against Algorithm 3, and the set outside the jerk condition.

The greedy oracle simulates a braking sequence and bisects ``a_0``; the horizon oracles solve
the two-sided truncated program with Clarabel and Ipopt. They share no code beyond the exact
step-0 interval of :mod:`verify.oracles.horizon_problem`.
"""

import functools
import math

import numpy as np
import pytest

from core import acc_bounds
from verify.models.jerk_limited.greedy import GreedyBrakingOracle, braking_steps, greedy_interval
from verify.models.jerk_limited.ipopt import JerkIpoptHorizonOracle
from verify.models.jerk_limited.keys import jerk_step
from verify.models.jerk_limited.sets import (
    fig4_jerk_parameter_set,
    franka_parameter_sets,
    jerk_violating_parameter_set,
)
from verify.models.jerk_limited.socp import JerkSocpHorizonOracle
from verify.oracles import INFEASIBLE, OK, build_oracle
from verify.sets.definition import ParameterSet

FIG4_JERK = fig4_jerk_parameter_set()
FR3_1 = next(p for p in franka_parameter_sets() if p.name == "fr3_joint1_jerk")
OUTSIDE = jerk_violating_parameter_set()
HORIZON = {"socp": JerkSocpHorizonOracle, "ipopt": JerkIpoptHorizonOracle}

#: (q, dq, ddq_prev) of the Fig. 4 joint: near q_max approaching with the previous command
#: pushing, braking, at rest mid-range, near the velocity limit, near q_min, at q_max at rest.
FIG4_STATES = [
    (1.9, 1.0, 6.0),
    (1.95, 0.8, -8.0),
    (0.0, 0.0, 0.0),
    (0.5, 1.98, 0.0),
    (-1.97, -0.6, 3.0),
    (2.0, 0.0, 0.0),
    (1.8312, -0.05924, 11.54),
]


@functools.cache
def oracle(kind: str, params: ParameterSet):
    if kind == "greedy":
        return GreedyBrakingOracle(params)
    return HORIZON[kind](params)


def tol(params: ParameterSet, *kinds: str) -> float:
    return sum(oracle(kind, params).tolerance().value for kind in kinds)


def test_registry_builds_the_jerk_variants():
    assert isinstance(build_oracle("socp", FIG4_JERK), JerkSocpHorizonOracle)
    assert isinstance(build_oracle("ipopt", FIG4_JERK), JerkIpoptHorizonOracle)
    assert isinstance(build_oracle("dense", FIG4_JERK), GreedyBrakingOracle)


def test_stopping_horizons_by_hand():
    # FR3 joint 1: 2.62 / (10 * 1e-3) = 262 steps of full braking, 10 / 5 = 2 steps of ramp.
    assert FR3_1.stopping_steps == 262 + 5 * 2 + 4
    assert braking_steps(FR3_1) == 2 * 2 + 262 + 2
    # Fig. 4: 2 / 0.12 -> 17, 12 / 5 -> 3.
    assert FIG4_JERK.stopping_steps == 17 + 15 + 4
    assert oracle("socp", FIG4_JERK).n_steps == FIG4_JERK.stopping_steps


def test_greedy_hand_values():
    greedy = oracle("greedy", FIG4_JERK)
    # At rest mid-range: only the jerk window binds, [-J dt, J dt] = [-5, 5].
    r = greedy.solve(0.0, 0.0, 0.0)
    assert (r.lb, r.ub) == (-5.0, 5.0)
    # Near the velocity limit, far from the positions: a_1 <= a_0 - 5 <= 0 for a_0 <= 5, so
    # the peak velocity is dq_1 = dq + dt a_0 <= dq_max: a_0 <= (2 - 1.98) / 0.01 = 2.
    r = greedy.solve(0.5, 1.98, 0.0)
    assert r.ub == pytest.approx(2.0, abs=tol(FIG4_JERK, "greedy"))
    assert r.lb == -5.0
    g = greedy_interval(0.5, 1.98, 0.0, FIG4_JERK)
    assert g.upper.binding == "peak_velocity" and g.lower.binding == "jerk_window"


@pytest.mark.parametrize("kind", sorted(HORIZON))
@pytest.mark.parametrize("state", FIG4_STATES)
def test_horizon_oracles_agree_with_greedy_braking(kind, state):
    """Inside the jerk condition the two-sided program equals the greedy interval."""
    assert FIG4_JERK.ddq_max**3 / FIG4_JERK.jerk_max**2 < 0.01 * (FIG4_JERK.q_max - FIG4_JERK.q_min)
    horizon, greedy = (
        oracle(kind, FIG4_JERK).solve(*state),
        oracle("greedy", FIG4_JERK).solve(*state),
    )
    assert horizon.status in (OK, INFEASIBLE) and horizon.status == greedy.status
    if greedy.ok:
        t = tol(FIG4_JERK, kind, "greedy")
        assert horizon.lb == pytest.approx(greedy.lb, abs=t)
        assert horizon.ub == pytest.approx(greedy.ub, abs=t)
        # The bracket: outer values contain the inner ones, and the horizon closes it.
        assert horizon.lb_outer <= horizon.lb + t and horizon.ub <= horizon.ub_outer + t
        assert horizon.ub_outer - horizon.ub <= t and horizon.lb - horizon.lb_outer <= t


def test_fr3_probe_has_no_jerk_feasible_continuation():
    """FR3 joint 1 at 1 kHz, q = q_max - 0.205, dq = 2, a_prev = 10: Algorithm 3 admits all of
    [-10, 10], but no jerk-limited sequence stops in time."""
    q, dq, a_prev = FR3_1.q_max - 0.205, 2.0, 10.0
    lb, ub = acc_bounds(np.array([q]), np.array([dq]), FR3_1.limits, FR3_1.dt)
    assert (lb[0], ub[0]) == (-10.0, 10.0)
    for kind in ("greedy", "socp"):
        assert oracle(kind, FR3_1).solve(q, dq, a_prev).status == INFEASIBLE
    # Braking earlier, 0.5 rad before the limit, it can: the window [5, 10] is all admissible.
    g, s = (
        oracle("greedy", FR3_1).solve(q - 0.295, dq, a_prev),
        oracle("socp", FR3_1).solve(q - 0.295, dq, a_prev),
    )
    assert (g.lb, g.ub) == (5.0, 10.0)
    assert s.ok and abs(s.lb - 5.0) <= tol(FR3_1, "socp") and abs(s.ub - 10.0) <= tol(FR3_1, "socp")


def test_greedy_mirror_symmetry():
    mirrored = ParameterSet(
        "mirror", -FIG4_JERK.q_max, -FIG4_JERK.q_min, 2.0, 12.0, 0.01, jerk_max=FIG4_JERK.jerk_max
    )
    rng = np.random.default_rng(3)
    q, dq, a = (rng.uniform(-lim, lim, 40) for lim in (2.0, 2.0, 12.0))
    g, m = greedy_interval(q, dq, a, FIG4_JERK), greedy_interval(-q, -dq, -a, mirrored)
    np.testing.assert_array_equal(g.feasible, m.feasible)
    f = g.feasible
    t = tol(FIG4_JERK, "greedy")
    np.testing.assert_allclose(g.lb[f], -m.ub[f], atol=t)
    np.testing.assert_allclose(g.ub[f], -m.lb[f], atol=t)


def test_infinite_jerk_limit_is_algorithm_3():
    """With J dt far above 2 ddq_max the window never binds and greedy braking is full
    braking: the greedy interval is the exact (12), Algorithm 3 (condition (11) holds)."""
    huge = ParameterSet("fig4_unlimited", -2.0, 2.0, 2.0, 12.0, 0.01, jerk_max=1e9)
    rng = np.random.default_rng(5)
    q = np.concatenate([rng.uniform(-2.0, 2.0, 60), 2.0 - 10 ** rng.uniform(-5, 0, 60)])
    dq = rng.uniform(-2.0, 2.0, q.size)
    lb, ub = acc_bounds(q[:, None], dq[:, None], huge.limits, huge.dt)
    g = greedy_interval(q, dq, 0.0, huge)
    viable = lb[:, 0] < ub[:, 0] - 1e-9
    assert viable.sum() > 60
    np.testing.assert_array_equal(g.feasible[viable], True)
    t = tol(huge, "greedy") + 1e-9
    np.testing.assert_allclose(g.lb[viable], lb[viable, 0], atol=t)
    np.testing.assert_allclose(g.ub[viable], ub[viable, 0], atol=t)


def test_outside_the_jerk_condition_greedy_is_only_an_outer_estimate():
    """q in [0, 0.01], dq_max 0.3, ddq_max 10, J 200, dt 0.01: recovering from a stop needs
    more room than the range, so the greedy interval strictly contains the exact one."""
    state = (0.009855482067542842, -0.012569221115499574, -6.805221707258429)
    horizon, greedy = oracle("socp", OUTSIDE).solve(*state), oracle("greedy", OUTSIDE).solve(*state)
    assert horizon.ok and greedy.ok
    t = tol(OUTSIDE, "socp", "greedy")
    assert horizon.ub_outer - horizon.ub <= t and horizon.lb - horizon.lb_outer <= t  # closed
    assert greedy.lb < horizon.lb - 10 * t  # the greedy lower end is not admissible
    assert greedy.ub >= horizon.ub - t


def test_jerk_oracles_refuse_a_set_without_jerk_limit():
    plain = ParameterSet("plain", -1.0, 1.0, 1.0, 10.0, 0.01)
    for cls in (GreedyBrakingOracle, JerkSocpHorizonOracle):
        with pytest.raises(ValueError, match="no jerk limit"):
            cls(plain)
    assert math.isinf(jerk_step(plain))
