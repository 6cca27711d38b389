"""Velocity oracle ``socp``: the truncated problem with rest at ``N`` as a linear program
(cvxpy, Clarabel).

Variables: the commands ``w_0 .. w_{N-1}`` and the positions ``p_1 .. p_N`` in the units of
:mod:`verify.models.velocity.horizon`, tied by ``p_{k+1} = p_k + w_k`` (``p_0 = 0``), so
every row touches one or two steps and the linear systems stay banded. Parameters (DPP, one
compiled problem per sense): the last command and the room to each limit. The method's name
is the campaign's ``socp`` (the conic back end; here the cone is the nonnegative orthant).
"""

from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np

from verify.models.velocity.horizon import ScaledState, VelocityHorizonOracle, tolerance
from verify.models.velocity.keys import command_steps
from verify.oracles.base import INFEASIBLE, OK, Tolerance

#: Clarabel's settings and the retry (more regularisation, shorter steps).
LP_CLARABEL_OPTIONS = {
    "tol_gap_abs": 1e-11,
    "tol_gap_rel": 1e-11,
    "tol_feas": 1e-11,
    "max_iter": 200,
}
LP_RETRY_OPTIONS = {"static_regularization_constant": 1e-10, "max_step_fraction": 0.95}


class VelocityLpOracle(VelocityHorizonOracle):
    """The truncated velocity problem by Clarabel (see the module docstring)."""

    name = "velocity_socp"

    def build(self) -> None:
        n = self.n_steps
        self.w_prev = cp.Parameter(name="w_prev")
        self.up = cp.Parameter(name="up", nonneg=True)
        self.down = cp.Parameter(name="down", nonneg=True)
        self.w = cp.Variable(n, name="w")
        p = cp.Variable(n, name="p")
        d, u = (h / self.params.dq_max for h in command_steps(self.params))
        w = self.w
        change = cp.hstack([w[0] - self.w_prev, w[1:] - w[:-1]]) if n > 1 else w - self.w_prev
        constraints = [
            p[0] == w[0],
            w <= 1.0,
            w >= -1.0,
            change <= u,
            change >= -d,
            p <= self.up,
            p >= -self.down,
            w[n - 1] == 0.0,
        ]
        if n > 1:
            constraints.append(p[1:] == p[:-1] + w[1:])
        self._problems = {
            sense: cp.Problem(objective(w[0]), constraints)
            for sense, objective in (("max", cp.Maximize), ("min", cp.Minimize))
        }
        for problem in self._problems.values():
            assert problem.is_dcp(dpp=True), "the velocity program must be DPP"  # type: ignore[call-arg]

    def tolerance(self) -> Tolerance:
        return tolerance(
            self.params,
            self.n_steps,
            "Clarabel at gap and feasibility tolerances of 1e-11",
            "on the other side Clarabel stops at a duality gap of tol_gap_abs + tol_gap_rel "
            "|w_0| <= 2e-11 dq_max (the objective is w_0, in units of dq_max)",
        )

    def attempt(self, s: ScaledState, sense: str, index: int):
        self.w_prev.value, self.up.value, self.down.value = s.w_prev, s.up, s.down
        options = {**LP_CLARABEL_OPTIONS, **(LP_RETRY_OPTIONS if index else {})}
        problem = self._problems[sense]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                problem.solve(solver=cp.CLARABEL, warm_start=False, **options)
        except cp.SolverError as error:
            return None, str(error)
        if problem.status == cp.OPTIMAL and self.w.value is not None:
            return np.asarray(self.w.value, dtype=float), OK
        if problem.status == cp.INFEASIBLE:
            return None, INFEASIBLE
        return None, str(problem.status)
