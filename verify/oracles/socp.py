"""Horizon oracle: the truncated problem (4) as a second-order cone program (Clarabel).

The same truncated problem as :mod:`verify.oracles.ipopt`, written as what it is, a convex
conic program (DESIGN §3): the recursion (1) and the velocity and acceleration limits are
linear, and the certificate of each step and side is one rotated second-order cone
``||(x, y - z)||_2 <= y + z`` (:func:`verify.oracles.horizon.certificate`). The initial state
enters as two ``cp.Parameter`` objects and every expression is affine in them, so each of the
four problems (inner/outer, max/min) is DPP: cvxpy canonicalises it once, and a solve only
substitutes the parameters and calls Clarabel (an interior-point method, so there is no warm
start to give it).

Tuning, measured on the stratified Fig. 3 / Fig. 4 states: Clarabel's default static
regularisation (1e-8) left near-limit solves crawling to "almost solved" (cvxpy's
``optimal_inaccurate``) with errors up to 0.4 rad/s^2; 1e-12 removes that. Gap and
feasibility tolerances of 1e-11 or 1e-12 buy accuracy on most states but turn a few percent
of the near-limit and boundary solves into ``optimal_inaccurate``; 1e-10 fails about one
solve in 500, which a retry with shorter steps (:data:`RETRY_OPTIONS`) solves.
"""

from __future__ import annotations

import itertools
import math
import time
import warnings

import cvxpy as cp

from verify.oracles.base import INFEASIBLE, OK, Oracle, OracleResult, Tolerance
from verify.oracles.horizon import (
    SIDES,
    VARIANTS,
    certificate,
    horizon_length,
    in_feasible_set,
    position_margins,
    recursion_residuals,
)
from verify.parameters import ParameterSet

#: Clarabel settings (see the module docstring for the tuning).
CLARABEL_OPTIONS = {
    "tol_gap_abs": 1e-10,
    "tol_gap_rel": 1e-10,
    "tol_feas": 1e-10,
    "tol_infeas_abs": 1e-10,
    "tol_infeas_rel": 1e-10,
    "tol_ktratio": 1e-8,
    "static_regularization_constant": 1e-12,
    "max_iter": 100,
}

#: A failed solve (neither optimal nor infeasible) is repeated once with these settings:
#: shorter interior-point steps rescue the rare solves that end "almost solved".
RETRY_OPTIONS = {"max_step_fraction": 0.95}

#: The senses of the optimisation of ``a_0``, one DPP problem each.
SENSES = {"max": cp.Maximize, "min": cp.Minimize}


class SocpHorizonOracle(Oracle):
    """Truncated (4) at ``n_steps`` steps (default ``N*``) by Clarabel: 4 solves per state.

    ``clarabel_options`` override :data:`CLARABEL_OPTIONS` (e.g. ``{"max_iter": 1}``).
    """

    name = "socp"

    def __init__(
        self,
        params: ParameterSet,
        n_steps: int | None = None,
        clarabel_options: dict | None = None,
    ) -> None:
        super().__init__(params)
        self.n_steps = horizon_length(params, n_steps)
        self.clarabel_options = {**CLARABEL_OPTIONS, **(clarabel_options or {})}
        self.q0 = cp.Parameter(name="q0")
        self.dq0 = cp.Parameter(name="dq0")
        self._problems = {
            (variant, sense): self._build(variant, SENSES[sense])
            for variant, sense in itertools.product(VARIANTS, SENSES)
        }

    def _build(self, variant: str, sense) -> cp.Problem:
        """One DPP problem: ``sense(a_0)`` over the truncated (4) of ``variant``."""
        n, dt, limits = self.n_steps, self.params.dt, self.params.limits
        a, q, dq = (cp.Variable(n, name=name) for name in ("a", "q", "dq"))
        mu = {side: cp.Variable(n, nonneg=True, name=f"mu_{side}") for side in SIDES}
        q_all, dq_all = cp.hstack([self.q0, q]), cp.hstack([self.dq0, dq])
        constraints = [residual == 0 for residual in recursion_residuals(q_all, dq_all, a, dt)]
        constraints += [cp.abs(a) <= limits.ddq_max[0], cp.abs(dq) <= limits.dq_max[0]]
        if variant == "inner":
            constraints.append(dq[n - 1] == 0)
        margins = position_margins(q_all[:n], dq_all[:n], a, limits)
        for side, coefficients in margins.items():
            x, y, z = certificate(*coefficients, mu[side], dt)
            constraints.append(cp.SOC(y + z, cp.vstack([x, y - z]), axis=0))
        problem = cp.Problem(sense(a[0]), constraints)
        assert problem.is_dcp(dpp=True), "the truncated (4) must be DPP"
        return problem

    def tolerance(self) -> Tolerance:
        ddq_max = self.params.ddq_max
        return Tolerance(
            2e-6 * ddq_max,
            "Clarabel stops at duality-gap and feasibility residuals of 1e-10 (relative); the "
            "cone terms are in position units, so the optimal a_0 inherits a residual "
            "eps ~ 1e-10 rad times the sensitivity of the binding constraint, 2 / t^2 at a "
            "binding time t inside a step: up to ~1e5 s^-2 near a position limit (the peak "
            "of (13) at the end of a step, or a next state a hair from the limit), i.e. "
            "~1e-5 rad/s^2. Measured: typically 1e-10 ddq_max, at most 4.7e-7 ddq_max over "
            "~1000 stratified states of the Fig. 3 / Fig. 4 limits; hence 2e-6 ddq_max.",
        )

    def _solve_one(self, variant: str, sense: str) -> tuple[float, str]:
        """``a_0`` maximised or minimised at the current parameters, and the status.

        The first attempt that is optimal gives the value; an infeasible verdict ends the
        attempts; if every attempt fails, the status lists each attempt's cvxpy status.
        """
        problem = self._problems[variant, sense]
        failures = []
        for options in (self.clarabel_options, {**self.clarabel_options, **RETRY_OPTIONS}):
            try:
                with warnings.catch_warnings():  # "solution may be inaccurate": in the status
                    warnings.simplefilter("ignore", UserWarning)
                    problem.solve(solver=cp.CLARABEL, **options)
            except cp.SolverError as error:
                failures.append(str(error))
                continue
            if problem.status == cp.OPTIMAL:
                return float(problem.value), OK
            if problem.status == cp.INFEASIBLE:
                return math.nan, INFEASIBLE
            failures.append(problem.status)
        return math.nan, f"socp {variant} {sense}: {'; retried: '.join(failures)}"

    def solve(self, q: float, dq: float) -> OracleResult:
        start = time.perf_counter()
        status = OK if in_feasible_set(q, dq, self.params.limits) else INFEASIBLE
        self.q0.value, self.dq0.value = q, dq
        values: dict[tuple[str, str], float] = {}
        # Outer first: it relaxes the inner problem, so its infeasibility ends the solve.
        for variant, sense in self._problems:
            if status != OK:
                break
            values[variant, sense], status = self._solve_one(variant, sense)
        return OracleResult(
            lb=values.get(("inner", "min"), math.nan),
            ub=values.get(("inner", "max"), math.nan),
            lb_outer=values.get(("outer", "min"), math.nan),
            ub_outer=values.get(("outer", "max"), math.nan),
            status=status,
            solve_time=time.perf_counter() - start,
        )
