"""Regression: the horizon oracles near a position limit, where (13) is badly conditioned.

The states the default campaign failed on, and slow approaches a hair from a limit: a margin
that binds at time ``t`` moves the bound by ``2 / t^2`` per radian of solver residual, so
step 0 is imposed exactly (``verify.oracles.horizon_problem.first_step_bounds``) and positions are
measured from the nearer limit.
"""

import functools
import math

import numpy as np
import pytest

import core
from verify.oracles import OK, build_oracle
from verify.oracles.horizon_problem import recursion_residuals, to_frame
from verify.sets.definition import ParameterSet

pytestmark = pytest.mark.slow

#: The default campaign's Baxter sets, with the URDF limits (see verify.sets.config_file).
S0 = ParameterSet("baxter_right_s0_dt0.01", -1.70167993878, 1.70167993878, 1.5, 12.0, 0.01)
W0 = ParameterSet("baxter_right_w0_dt0.01", -3.059, 3.059, 4.0, 12.0, 0.01)
E0 = ParameterSet("baxter_right_e0_dt0.02", -3.05417993878, 3.05417993878, 1.5, 12.0, 0.02)
FIG3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)
FIG4 = ParameterSet("fig4", -2.0, 2.0, 2.0, 12.0, 0.01)
SETS = {p.name: p for p in (S0, W0, E0, FIG3, FIG4)}

STATES = [
    # SOCP inner lb 10.683431 against 10.68347: 1.4e-4 rad above q_min, approaching it, the
    # step-0 margin binding at t = 5 ms (sensitivity 2 / t^2 ~ 8e4 s^-2).
    ("baxter_right_s0_dt0.01", -1.701538058788125, -0.0550594359504607),
    # Ipopt inner min "Solved_To_Acceptable_Level; retried: Error_In_Step_Computation" at
    # the corner (q_min, 0) (the campaign's baxter_right_w0 and _w2 sets share these limits).
    ("baxter_right_w0_dt0.01", -3.059, 0.0),
    ("baxter_right_w0_dt0.01", 3.059, 0.0),
    # 1e-10 rad from a limit, approached at 1e-5 rad/s: the step-0 peak binds at 2e-5 s
    # (sensitivity 5e9 s^-2); both oracles used to report success with errors ~1e-2 ddq_max.
    ("fig4", 2.0 - 1e-10, 1e-5),
    ("fig4", -2.0 + 1e-10, -1e-5),
    # 1e-12 rad from the limit: Ipopt reported success with ub = -0.08 against -11.97.
    ("fig4", 2.0 - 1e-12, 4.89408050608079e-06),
    # Leaving the limit slowly: the next state lands 1e-10 rad from it, approaching at
    # 4.9e-5 rad/s, so step 1 binds (sensitivity 2 / h^2 = 2e4 s^-2, as for any step >= 1).
    ("fig4", 2.0 - 1e-10, -4.898979485566356e-05),
    # 8.6e-9 dq_max inside the boundary of Vc: the SOCP's inner max ended "almost solved"
    # with the first two Clarabel settings (the third, shorter steps, solves it).
    ("fig3", -0.3957133320059043, -1.4442068100003942),
]
#: On the boundary of Vc (margin 0): the one-point interval [-12, -12], where Ipopt's inner
#: min from the neutral start stalled at "Solved_To_Acceptable_Level" (a borderline state of
#: the campaign: the dense oracle finds it infeasible by rounding, which is accepted there).
BOUNDARY = ("baxter_right_e0_dt0.02", 3.016026788810538, 0.9569093997171778)


@functools.cache
def oracle(name: str, set_name: str):
    return build_oracle(name, SETS[set_name])


@pytest.mark.parametrize(
    ("name", "set_name", "q", "dq"),
    [(name, *state) for state in STATES for name in ("ipopt", "socp", "dense")]
    + [(name, *BOUNDARY) for name in ("ipopt", "socp")],
)
def test_near_limit_states_match_algorithm_3(name, set_name, q, dq):
    params = SETS[set_name]
    assert core.is_viable(q, dq, params.limits)[0]
    lb, ub = (b[0] for b in core.acc_bounds(q, dq, params.limits, params.dt))
    o = oracle(name, set_name)
    r = o.solve(q, dq)
    tol = o.tolerance().value
    assert r.status == OK, r.status
    assert abs(r.lb - lb) <= tol and abs(r.ub - ub) <= tol, (r, lb, ub, tol)
    if name != "dense":  # the outer problem relaxes the inner one, and is exact at N*
        assert abs(r.lb_outer - lb) <= tol and abs(r.ub_outer - ub) <= tol, (r, lb, ub)


@pytest.mark.parametrize("name", ["ipopt", "socp"])
def test_mirror_states_give_mirror_bounds(name):
    """Symmetric limits: (q, dq) and (-q, -dq) are one problem in the near-limit frame."""
    o = oracle(name, "fig4")
    for q, dq in [(1.9, 0.3), (2.0 - 1e-10, 1e-5), (0.4, -1.2)]:
        r, m = o.solve(q, dq), o.solve(-q, -dq)
        assert (r.lb, r.ub, r.lb_outer, r.ub_outer) == (-m.ub, -m.lb, -m.ub_outer, -m.lb_outer)


def test_ipopt_braking_start_is_a_feasible_trajectory():
    """From a state of V the start is the full-braking trajectory, stopped within N*."""
    o = oracle("ipopt", "fig4")
    n, h = o.n_steps, FIG4.dt
    q0, dq0, _ = to_frame(1.9, 1.5, FIG4)
    x = o.braking_start(q0, dq0)
    a, q, dq = x[:n], np.append(q0, x[n : 2 * n]), np.append(dq0, x[2 * n : 3 * n])
    for residual in recursion_residuals(q, dq, a, h):
        np.testing.assert_allclose(residual, 0.0, atol=1e-15)
    assert np.all(np.abs(a) <= FIG4.ddq_max) and dq[-1] == 0.0 and np.all(q <= 0.0)
    assert np.all(x[3 * n :] >= 0.0)  # certificate terms z


def test_socp_result_does_not_depend_on_the_states_solved_before():
    """A fresh Clarabel solver per solve: no data scaling carried over from other states."""
    state = (-1.701538058788125, -0.0550594359504607)
    first = build_oracle("socp", S0).solve(*state)
    o = build_oracle("socp", S0)
    for other in [(0.3, 1.2), (1.7016, 0.01), (-1.0, -1.5)]:
        o.solve(*other)
    again = o.solve(*state)
    assert (first.lb, first.ub, first.lb_outer, first.ub_outer) == (
        again.lb,
        again.ub,
        again.lb_outer,
        again.ub_outer,
    )
    assert math.isfinite(first.lb)


@pytest.mark.parametrize("n_steps", [1, 2])
def test_short_horizons_have_only_the_exact_step_0(n_steps):
    """With N = 1 no certificate is left (step 0 is the bound): both oracles still agree."""
    ipopt, socp = (build_oracle(name, FIG3, n_steps=n_steps) for name in ("ipopt", "socp"))
    tol = ipopt.tolerance().value + socp.tolerance().value
    a, b = ipopt.solve(0.3, 1.5), socp.solve(0.3, 1.5)
    assert a.status == b.status
    for field in ("lb_outer", "ub_outer") + (("lb", "ub") if a.ok else ()):
        assert abs(getattr(a, field) - getattr(b, field)) <= tol, (field, a, b)
