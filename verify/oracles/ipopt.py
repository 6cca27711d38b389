"""Horizon oracle: the truncated problem (4) as a smooth convex NLP, by Ipopt through CasADi.

Variables: the accelerations ``a_k``, the states ``(q_k, dq_k)`` at the step ends and, per
step and side, the certificate term ``z = h^2 c2 + mu`` of :mod:`verify.oracles.horizon`.
Constraints: recursion (1) (equalities), ``|a_k| <= ddq_max``, ``|dq_k| <= dq_max`` (and
``dq_N = 0`` for the inner variant), ``q_min <= q_k <= q_max`` (variable bounds), and the
certificate of DESIGN §3 as ``mu = z - h^2 c2 >= 0`` with ``z >= 0`` (a bound) and::

    (4 y z - x^2) / (y + z) = y + z - (x^2 + (y - z)^2) / (y + z) >= 0.

That function is concave (``y + z`` minus a quadratic-over-linear), smooth where ``y + z > 0``
(interior iterates keep ``z > 0``), and in position units: about four times the lowest
margin of the step when it binds. So the NLP is convex, every KKT point is the optimum, and
``constr_viol_tol`` is a tolerance in radians. (The plain product ``4 y z - x^2 >= 0`` is
neither: near a limit its values are ~1e-10 rad^2, so Ipopt's absolute tolerance accepted
trajectories through the limit, and bounds off by more than ``ddq_max / 10`` came back as
solved.)

The initial state and the sense are the NLP parameter ``p = (q_0, dq_0, s)``, the objective
``-s a_0``: one ``nlpsol`` per variant (and one for the retry with the options
:data:`RETRY_OPTIONS`) serves every state and both senses. Every solve starts
from the same neutral point (at rest at mid-range): warm starts from the previous state's
solution took more iterations (median 15 against 10) and failed more often, as interior-point
warm starts tend to.
"""

from __future__ import annotations

import itertools
import math
import time

import casadi as ca
import numpy as np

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

#: Ipopt settings: quiet, tight enough for :meth:`IpoptHorizonOracle.tolerance`, monotone
#: barrier (the adaptive one failed more often on these degenerate problems) and
#: infeasibility detection early (states outside ``V`` otherwise hit ``max_iter``).
IPOPT_OPTIONS = {
    "print_level": 0,
    "sb": "yes",
    "tol": 1e-8,
    "constr_viol_tol": 1e-10,
    "compl_inf_tol": 1e-10,
    "acceptable_iter": 0,
    "bound_relax_factor": 0.0,
    "mu_strategy": "monotone",
    "expect_infeasible_problem": "yes",
    "max_iter": 500,
}

#: A failed solve (neither success nor infeasibility) is repeated once with these options:
#: the adaptive barrier rescues the one-point intervals on the boundary of ``Vc``, where the
#: monotone one can stall at "Solved_To_Acceptable_Level".
RETRY_OPTIONS = {"mu_strategy": "adaptive"}

#: The senses of the optimisation of ``a_0`` and the value of ``s`` in ``p = (q0, dq0, s)``.
SENSES = {"max": 1.0, "min": -1.0}


class IpoptHorizonOracle(Oracle):
    """Truncated (4) at ``n_steps`` steps (default ``N*``) by Ipopt: 4 solves per state.

    ``ipopt_options`` override :data:`IPOPT_OPTIONS` (e.g. ``{"max_iter": 1}``).
    """

    name = "ipopt"

    def __init__(
        self,
        params: ParameterSet,
        n_steps: int | None = None,
        ipopt_options: dict | None = None,
    ) -> None:
        super().__init__(params)
        self.n_steps = horizon_length(params, n_steps)
        self.ipopt_options = {**IPOPT_OPTIONS, **(ipopt_options or {})}
        retry = {**self.ipopt_options, **RETRY_OPTIONS}
        self._solvers = {
            variant: [self._build(variant, options) for options in (self.ipopt_options, retry)]
            for variant in VARIANTS
        }
        # A fixed neutral start (rest at mid-range): measured faster and more reliable than
        # warm starts from the previous state's solution or from a braking trajectory.
        mid = 0.5 * (params.q_min + params.q_max)
        self._x0 = np.concatenate(
            [np.zeros(self.n_steps), np.full(self.n_steps, mid), np.zeros(3 * self.n_steps)]
        )

    def _build(self, variant: str, options: dict):
        """The ``nlpsol`` of one variant and its variable and constraint bounds."""
        n, dt, limits = self.n_steps, self.params.dt, self.params.limits
        a, q, dq = (ca.SX.sym(name, n) for name in ("a", "q", "dq"))
        z = {side: ca.SX.sym(f"z_{side}", n) for side in SIDES}
        p = ca.SX.sym("p", 3)
        q_all, dq_all = ca.vertcat(p[0], q), ca.vertcat(p[1], dq)
        rows = [(g, 0.0, 0.0) for g in recursion_residuals(q_all, dq_all, a, dt)]
        margins = position_margins(q_all[:n], dq_all[:n], a, limits)
        for side, (c0, c1, c2) in margins.items():
            mu = z[side] - dt * dt * c2
            x, y, _ = certificate(c0, c1, c2, mu, dt)
            cone = y + z[side] - (x * x + (y - z[side]) ** 2) / (y + z[side])
            rows += [(mu, 0.0, np.inf), (cone, 0.0, np.inf)]
        nlp = {
            "x": ca.vertcat(a, q, dq, z["upper"], z["lower"]),
            "p": p,
            "f": -p[2] * a[0],
            "g": ca.vertcat(*(row[0] for row in rows)),
        }
        solver = ca.nlpsol(
            f"ipopt_{variant}",
            "ipopt",
            nlp,
            {
                "ipopt": options,
                "print_time": False,
                "error_on_fail": False,
                "show_eval_warnings": False,
            },
        )
        ddq_max, dq_max = float(limits.ddq_max[0]), float(limits.dq_max[0])
        dq_last = 0.0 if variant == "inner" else dq_max
        lower = [-ddq_max, limits.q_min[0], -dq_max, 0.0, 0.0]
        upper = [ddq_max, limits.q_max[0], dq_max, np.inf, np.inf]
        bounds = {
            "lbx": np.repeat(lower, n),
            "ubx": np.repeat(upper, n),
            "lbg": np.repeat([row[1] for row in rows], n),
            "ubg": np.repeat([row[2] for row in rows], n),
        }
        bounds["lbx"][3 * n - 1], bounds["ubx"][3 * n - 1] = -dq_last, dq_last
        return solver, bounds

    def tolerance(self) -> Tolerance:
        ddq_max = self.params.ddq_max
        return Tolerance(
            1e-6 * ddq_max,
            "Ipopt stops at an unscaled complementarity of 1e-10 (compl_inf_tol; for the "
            "active constraint of a_0, multiplier x slack is the objective error in rad/s^2) "
            "and a constraint violation of 1e-10 rad (the certificate is in position units), "
            "with no bound relaxation; the scaled KKT error tol = 1e-8. A violation eps "
            "becomes an acceleration error through the sensitivity 2 / t^2 of the binding "
            "constraint at the binding time t, up to ~1e5 s^-2 near a limit: ~1e-5 rad/s^2 "
            "at worst. Measured: at most 2e-11 ddq_max over the stratified states of the "
            "Fig. 3 / Fig. 4 limits; 1e-6 ddq_max leaves the worst case its margin. States "
            "within ~1e-8 rad of a limit, approached at ~1e-5 rad/s, have sensitivities "
            "beyond 1e9 and exceed it (so does any solver at double precision).",
        )

    def _solve_one(self, variant: str, sense: str, q: float, dq: float) -> tuple[float, str]:
        """``a_0`` maximised or minimised, and the status of the solve.

        The first attempt that succeeds gives the value; an infeasible verdict ends the
        attempts; if every attempt fails, the status lists each attempt's Ipopt status.
        """
        failures = []
        for solver, bounds in self._solvers[variant]:
            try:
                sol = solver(p=[q, dq, SENSES[sense]], x0=self._x0, **bounds)
            except RuntimeError as error:  # CasADi raises on evaluation errors only
                failures.append(str(error))
                continue
            status = solver.stats()["return_status"]
            if status == "Solve_Succeeded":
                return float(sol["x"][0]), OK
            if status == "Infeasible_Problem_Detected":
                return math.nan, INFEASIBLE
            failures.append(status)
        return math.nan, f"ipopt {variant} {sense}: {'; retried: '.join(failures)}"

    def solve(self, q: float, dq: float) -> OracleResult:
        start = time.perf_counter()
        status = OK if in_feasible_set(q, dq, self.params.limits) else INFEASIBLE
        values: dict[tuple[str, str], float] = {}
        # Outer first: it relaxes the inner problem, so its infeasibility ends the solve.
        for variant, sense in itertools.product(VARIANTS, SENSES):
            if status != OK:
                break
            values[variant, sense], status = self._solve_one(variant, sense, q, dq)
        return OracleResult(
            lb=values.get(("inner", "min"), math.nan),
            ub=values.get(("inner", "max"), math.nan),
            lb_outer=values.get(("outer", "min"), math.nan),
            ub_outer=values.get(("outer", "max"), math.nan),
            status=status,
            solve_time=time.perf_counter() - start,
        )
