"""The three oracles against Algorithm 3 and each other, on the Fig. 3 and Fig. 4 limits."""

import functools
import math
import subprocess
import sys

import numpy as np
import pytest

import core
from verify.oracles import INFEASIBLE, OK, ORACLES, build_oracle
from verify.sets.definition import ParameterSet

pytestmark = pytest.mark.slow

PARAMS = {
    "fig3": ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1),
    "fig4": ParameterSet("fig4", -2.0, 2.0, 2.0, 12.0, 0.01),
}
N_STATES = 45  # per parameter set: 3 oracles x 2 sets x 45 = 270 solves


def viable_states(params: ParameterSet, n: int, seed: int = 0) -> list[tuple[float, float]]:
    """Viable states (eq. (10)) where every term of Algorithm 3 gets its turn.

    A third uniform in ``V``; then, in turn, just inside the boundary of ``Vc`` (8)/(9), near
    a position limit (within a few ``ddq_max dt^2``, where (13) can bind), at the velocity
    limit, and the corners ``(q_lim, 0)``. Margins stay above 1e-6 of the scales: states on
    the boundary itself are the campaign's borderline ones.
    """
    rng = np.random.default_rng(seed)
    p, limits = params, params.limits
    step = p.ddq_max * p.dt**2
    states = [(p.q_max, 0.0), (p.q_min, 0.0)]
    while len(states) < n:
        kind = len(states) % 6
        q = rng.uniform(p.q_min, p.q_max)
        side = 1.0 if rng.random() < 0.5 else -1.0
        if kind < 2:
            dq = rng.uniform(-p.dq_max, p.dq_max)
        elif kind == 2:
            room = (p.q_max - q) if side > 0 else (q - p.q_min)
            edge = min(math.sqrt(2.0 * p.ddq_max * room), p.dq_max)
            dq = side * edge * (1.0 - 10.0 ** rng.uniform(-6.0, -1.0))
        elif kind in (3, 4):
            room = step * 10.0 ** rng.uniform(-6.0, 0.6)
            q = p.q_max - room if side > 0 else p.q_min + room
            dq = side * rng.uniform(-1.0, 1.0) * min(math.sqrt(2.0 * p.ddq_max * room), p.dq_max)
        else:
            dq = side * p.dq_max
        if core.is_viable(q, dq, limits)[0]:
            states.append((float(q), float(dq)))
    return states


@functools.cache
def oracle(name: str, set_name: str):
    return build_oracle(name, PARAMS[set_name])


@functools.cache
def results(name: str, set_name: str):
    params = PARAMS[set_name]
    states = viable_states(params, N_STATES)
    q, dq = np.array(states).T
    lb, ub = core.acc_bounds(q[:, None], dq[:, None], params.limits, params.dt)
    solved = [oracle(name, set_name).solve(*state) for state in states]
    return states, lb[:, 0], ub[:, 0], solved


@pytest.mark.parametrize("set_name", PARAMS)
@pytest.mark.parametrize("name", ORACLES)
def test_oracle_matches_algorithm_3(name, set_name):
    """Under (11), N >= N*: every oracle reproduces Algorithm 3 within its tolerance."""
    assert PARAMS[set_name].condition_11
    states, lb, ub, solved = results(name, set_name)
    tol = oracle(name, set_name).tolerance().value
    assert [r.status for r in solved] == [OK] * len(states)
    err = np.array(
        [max(abs(r.lb - lo), abs(r.ub - hi)) for r, lo, hi in zip(solved, lb, ub, strict=True)]
    )
    worst = int(np.argmax(err))
    assert err[worst] <= tol, (states[worst], solved[worst], lb[worst], ub[worst])


@pytest.mark.parametrize("set_name", PARAMS)
def test_horizon_oracles_agree_inner_and_outer(set_name):
    tol = sum(oracle(name, set_name).tolerance().value for name in ("ipopt", "socp"))
    *_, ipopt = results("ipopt", set_name)
    *_, socp = results("socp", set_name)
    for a, b in zip(ipopt, socp, strict=True):
        for field in ("lb", "ub", "lb_outer", "ub_outer"):
            assert abs(getattr(a, field) - getattr(b, field)) <= tol, (field, a, b)


@pytest.mark.parametrize("set_name", PARAMS)
@pytest.mark.parametrize("name", ["ipopt", "socp"])
def test_horizon_oracles_bracket(name, set_name):
    """``docs/design.md``, "bracketing (4)": lb_outer <= lb <= ub <= ub_outer (outer relaxes
    inner).
    """
    tol = oracle(name, set_name).tolerance().value
    for r in results(name, set_name)[-1]:
        assert r.lb_outer <= r.lb + tol and r.ub <= r.ub_outer + tol and r.lb <= r.ub + tol


@pytest.mark.parametrize("set_name", PARAMS)
def test_dense_oracle_is_an_outer_approximation(set_name):
    """Sampling drops constraints between samples: its interval contains the exact one."""
    _, lb, ub, solved = results("dense", set_name)
    slack = 1e-9 * PARAMS[set_name].ddq_max  # bisection bracket and rounding of Algorithm 3
    for r, lo, hi in zip(solved, lb, ub, strict=True):
        assert r.lb <= lo + slack and r.ub >= hi - slack
        assert math.isnan(r.lb_outer) and math.isnan(r.ub_outer)


@pytest.mark.parametrize("set_name", PARAMS)
def test_dense_oracle_near_the_corner(set_name):
    """At (q_max - 1e-10, dq > 0) the step's peak binds within nanoseconds of its start.

    The sensitivity 2 / t^2 of the bound to the position is ~1e9 there: uniform samples are
    off by up to ddq_max / 4, the geometric ones of the oracle stay within its tolerance.
    """
    params = PARAMS[set_name]
    dense = oracle("dense", set_name)
    room = 1e-10
    for fraction in (1e-3, 0.1, 0.9):
        q, dq = params.q_max - room, fraction * math.sqrt(2.0 * params.ddq_max * room)
        lb, ub = core.acc_bounds(q, dq, params.limits, params.dt)
        r = dense.solve(q, dq)
        assert r.ok and abs(r.ub - ub[0]) <= dense.tolerance().value and r.lb == lb[0]


@pytest.mark.parametrize("set_name", PARAMS)
@pytest.mark.parametrize("name", ORACLES)
def test_states_outside_v_are_infeasible(name, set_name):
    p = PARAMS[set_name]
    span = p.q_max - p.q_min
    room = 0.25 * p.dq_max**2 / (2.0 * p.ddq_max)  # eq. (8): dq = dq_max / 2 stops in it
    q, beyond_vc = p.q_max - room, 0.6 * p.dq_max
    outside = [
        (p.q_max + 0.01 * span, 0.0),  # beyond the position limit
        (p.q_min - 1e-9, 0.0),
        (0.5 * (p.q_min + p.q_max), 1.1 * p.dq_max),  # beyond the velocity limit
        (q, beyond_vc),  # in F, but cannot stop before q_max: outside V
        (-q, -beyond_vc),
    ]
    for state in outside:
        assert not core.is_viable(*state, p.limits)[0]
        r = oracle(name, set_name).solve(*state)
        assert r.status == INFEASIBLE, (state, r)
        assert math.isnan(r.lb) and math.isnan(r.ub)


@pytest.mark.parametrize(
    ("name", "options"),
    [
        ("ipopt", {"solver_options": {"max_iter": 1}}),
        ("socp", {"solver_options": {"max_iter": 1}}),
    ],
)
def test_solver_failure_is_reported_not_raised(name, options):
    o = build_oracle(name, PARAMS["fig3"], **options)
    r = o.solve(0.3, 1.5)
    assert r.status not in (OK, INFEASIBLE) and r.status.startswith(name), r.status
    assert math.isnan(r.lb) and math.isnan(r.ub) and r.solve_time > 0.0


@pytest.mark.parametrize("set_name", ["fig3", "fig4"])
def test_horizon_tolerances_cover_the_solver_residuals(set_name):
    """A position residual eps moves a_0 by at most 2 eps / h^2 (steps k >= 1 bind at
    t >= h); the tolerance must cover that for the solvers' own settings."""
    h = PARAMS[set_name].dt
    ipopt = oracle("ipopt", set_name)
    residual = ipopt.solver_options["constr_viol_tol"]
    bound = 2.0 * residual / h**2 + ipopt.solver_options["compl_inf_tol"]
    assert ipopt.tolerance().value >= bound
    socp = oracle("socp", set_name)
    # Clarabel's feasibility tolerance is relative to data and iterate norms of up to ~10
    residual = 10.0 * socp.solver_options["tol_feas"]
    assert socp.tolerance().value >= 2.0 * residual / h**2


def test_dense_tolerance_covers_the_chord_error_between_samples():
    """Between geometric samples t_j < t < t_{j+1} the sampled position misses at most
    |a| (t - t_j) (t_{j+1} - t) / 2, which costs delta = that / (t^2 / 2) in acceleration:
    maximised by brute force over every interval, it stays within the tolerance."""
    o = oracle("dense", "fig4")
    ddq_max, t = o.params.ddq_max, o.times
    u = np.linspace(0.0, 1.0, 101)[None, :]
    s = t[:-1, None] + u * (t[1:] - t[:-1])[:, None]
    chord = ddq_max * (s - t[:-1, None]) * (t[1:, None] - s) / s**2
    assert 0.0 < chord.max() <= o.tolerance().value


def test_registry_and_lazy_imports():
    assert set(ORACLES) == {"ipopt", "socp", "dense"}
    assert build_oracle("ipopt", PARAMS["fig3"], n_steps=7).n_steps == 7
    with pytest.raises(KeyError, match="known"):
        build_oracle("gurobi", PARAMS["fig3"])
    code = "import sys, verify.oracles; assert not {'casadi', 'cvxpy'} & set(sys.modules)"
    subprocess.run([sys.executable, "-c", code], check=True)
