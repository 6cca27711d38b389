"""The inner/outer bracket of the truncated (4) in N, and where the closed form stops being exact.

The SOCP oracle is the fast one; the Ipopt oracle is checked on the decisive states.
"""

import functools

import pytest

import core
from verify.oracles import INFEASIBLE, build_oracle
from verify.sets.definition import ParameterSet

pytestmark = pytest.mark.slow

FIG3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)  # N* = 4
#: dq_max < ddq_max dt: violates (11), so V is smaller than Vc.
COARSE = ParameterSet("violates-11", -0.05, 0.05, 0.5, 10.0, 0.1)
#: Fig. 3 states where every term of Algorithm 3 is active at some N.
STATES = [(0.3, 1.5), (0.0, 2.0), (-0.2, -1.8), (0.45, 0.5), (0.2, 1.9), (0.0, 0.0)]
HORIZONS = range(1, FIG3.stopping_steps + 4)


@functools.cache
def socp(params: ParameterSet, n_steps: int):
    return build_oracle("socp", params, n_steps=n_steps)


@pytest.mark.parametrize("state", STATES)
def test_bracket_closes_as_the_horizon_grows(state):
    """``docs/design.md``, "bracketing (4)": outer decreases and inner increases in N, inner exact
    from N = N*.
    """
    lb, ub = (b[0] for b in core.acc_bounds(*state, FIG3.limits, FIG3.dt))
    tol = socp(FIG3, 1).tolerance().value
    previous = None
    for n in HORIZONS:
        r = socp(FIG3, n).solve(*state)
        assert r.lb_outer <= lb + tol and ub <= r.ub_outer + tol  # outer: a relaxation of (4)
        if r.status == INFEASIBLE:  # cannot stop within n steps: inner empty, outer not
            assert n < FIG3.stopping_steps and r.ub_outer >= r.lb_outer
        else:
            assert r.ok and lb - tol <= r.lb <= r.ub + tol <= ub + 2 * tol  # inner: a restriction
        if n >= FIG3.stopping_steps:
            assert abs(r.lb - lb) <= tol and abs(r.ub - ub) <= tol
            assert abs(r.lb_outer - lb) <= tol and abs(r.ub_outer - ub) <= tol  # closed
        if previous is not None:
            assert r.ub_outer <= previous.ub_outer + tol and r.lb_outer >= previous.lb_outer - tol
            if previous.ok:
                assert r.ub >= previous.ub - tol and r.lb <= previous.lb + tol
        previous = r


def test_inner_value_below_n_star_can_be_strictly_smaller():
    """With too few steps to stop, the inner problem admits less than (4)."""
    state, n = (0.3, 1.5), FIG3.stopping_steps - 1
    ub = core.acc_bounds(*state, FIG3.limits, FIG3.dt)[1][0]
    r = socp(FIG3, n).solve(*state)
    assert r.ok and r.ub < ub - 0.1


@pytest.mark.parametrize("name", ["socp", "ipopt"])
def test_closed_form_is_not_exact_where_11_fails(name):
    """Outside (11) Algorithm 3 admits accelerations from which no feasible future exists.

    At (0.01, 0.3), viable by (10), the *outer* problem (a relaxation of (4), so a proof) at
    a long horizon caps the acceleration below the closed-form upper bound.
    """
    assert not COARSE.condition_11
    state = (0.01, 0.3)
    assert core.is_viable(*state, COARSE.limits)[0]
    lb, ub = (b[0] for b in core.acc_bounds(*state, COARSE.limits, COARSE.dt))
    oracle = build_oracle(name, COARSE, n_steps=4 * COARSE.stopping_steps)
    r = oracle.solve(*state)
    tol = oracle.tolerance().value
    assert r.ok, r.status
    assert r.ub_outer < ub - 0.1 and r.ub < ub - 0.1 and abs(r.lb - lb) <= tol
