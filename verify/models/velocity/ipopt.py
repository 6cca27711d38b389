"""Velocity oracle ``ipopt``: the truncated problem with rest at ``N`` by Ipopt through
CasADi, written independently of the linear program of :mod:`verify.models.velocity.lp`.

Here the *positions* are the variables: ``p_1 .. p_N`` (units of
:mod:`verify.models.velocity.horizon`, ``p_0 = 0``), the commands are their first
differences ``w_k = p_{k+1} - p_k`` and the command changes their second differences. The
position limits are variable bounds (met exactly: no bound relaxation), the velocity limit
is ``|p_{k+1} - p_k| <= 1``, the command change ``-d <= p_{k+1} - 2 p_k + p_{k-1} <= u``
(with ``p_1 - w_prev`` at step 0), rest ``p_N = p_{N-1}``, the objective ``+-p_1``. Another
variable set, another constraint matrix, another solver (a primal-dual interior-point NLP
method with a filter line search, not a conic one) and another infeasibility detection
(Ipopt's restoration phase), so an error in either program's construction shows as a
disagreement. The state enters only the constraint and variable bounds: one ``nlpsol``
serves every state and sense. The start is the braking start (:func:`braking_start`): the
command moved from ``w_prev`` to 0 as fast as the limits allow, which meets every row but
the positions' (from a state that no command saves, those too). An answer is Ipopt's
``Solve_Succeeded`` whose rows pass the check of :mod:`verify.models.velocity.horizon`; the
duality gap is at most the sum of the complementarity products, ``(3 N + 1)`` rows at
``compl_inf_tol`` each.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from verify.models.velocity.horizon import ScaledState, VelocityHorizonOracle, tolerance
from verify.oracles.base import INFEASIBLE, OK, Tolerance
from verify.oracles.ipopt import ipopt_nlpsol

#: Ipopt's settings: complementarity and constraint violation 1e-12 on the unscaled
#: problem, overall and dual tolerance 1e-9, the adaptive barrier, no bound relaxation, the
#: linear program's constant derivatives declared (measured: ``docs/velocity_oracles.md``).
#: The retry is the monotone barrier at an overall tolerance of 1e-12.
VELOCITY_IPOPT_OPTIONS: dict[str, Any] = {
    "print_level": 0,
    "sb": "yes",
    "tol": 1e-9,
    "dual_inf_tol": 1e-9,
    "constr_viol_tol": 1e-12,
    "compl_inf_tol": 1e-12,
    "acceptable_iter": 0,
    "bound_relax_factor": 0.0,
    "nlp_scaling_method": "none",
    "mu_strategy": "adaptive",
    "max_iter": 300,
    "hessian_constant": "yes",
    "jac_c_constant": "yes",
    "jac_d_constant": "yes",
}
VELOCITY_IPOPT_RETRY = {"mu_strategy": "monotone", "tol": 1e-12, "dual_inf_tol": 1e-10}


class VelocityIpoptOracle(VelocityHorizonOracle):
    """The truncated velocity problem by Ipopt, positions as variables (module docstring)."""

    name = "velocity_ipopt"

    def build(self) -> None:
        n = self.n_steps
        p = ca.SX.sym("p", n)
        sense = ca.SX.sym("s")
        p_all = ca.vertcat(0.0, p)
        first = p_all[1:] - p_all[:-1]  # w_0 .. w_{N-1}
        second = first[1:] - first[:-1]  # w_k - w_{k-1}, k = 1 .. N - 1
        g = ca.vertcat(first, p_all[1], second, first[n - 1])
        nlp = {"x": p, "p": sense, "f": -sense * p[0], "g": g}
        self._solvers = [
            ipopt_nlpsol(f"velocity_ipopt_{i}", nlp, options)
            for i, options in enumerate(
                (VELOCITY_IPOPT_OPTIONS, {**VELOCITY_IPOPT_OPTIONS, **VELOCITY_IPOPT_RETRY})
            )
        ]

    def tolerance(self) -> Tolerance:
        rows = 3 * self.n_steps + 1
        return tolerance(
            self.params,
            self.n_steps,
            "Ipopt at a complementarity and constraint violation of 1e-12 (unscaled)",
            f"on the other side the duality gap of the linear program at Ipopt's point is the "
            f"sum of its complementarity products, {rows} rows at 1e-12 each: "
            f"{rows * 1e-12:.2g} dq_max, with the dual infeasibility at 1e-9 (measured "
            "against the LP and the closed form: docs/velocity_oracles.md)",
        )

    def bounds(self, s: ScaledState) -> dict[str, np.ndarray]:
        """The variable and constraint bounds of the state ``s``: positions within the room
        to the limits; ``|w_k| <= 1``; ``p_1 - w_prev`` (the change at step 0) and the
        second differences within ``[-d, u]``; the last difference 0."""
        n = self.n_steps
        lbg = np.concatenate([-np.ones(n), [s.w_prev - s.d], np.full(n - 1, -s.d), [0.0]])
        ubg = np.concatenate([np.ones(n), [s.w_prev + s.u], np.full(n - 1, s.u), [0.0]])
        return {
            "lbx": np.full(n, -s.down),
            "ubx": np.full(n, s.up),
            "lbg": lbg,
            "ubg": ubg,
        }

    def attempt(self, s: ScaledState, sense: str, index: int):
        solver = self._solvers[index]
        try:
            sol = solver(
                x0=braking_start(s, self.n_steps),
                p=1.0 if sense == "max" else -1.0,
                **self.bounds(s),
            )
        except RuntimeError as error:  # CasADi raises on evaluation errors only
            return None, str(error)
        status = solver.stats()["return_status"]
        if status == "Solve_Succeeded":
            positions = np.concatenate([[0.0], np.asarray(sol["x"], dtype=float).ravel()])
            return np.diff(positions), OK
        if status == "Infeasible_Problem_Detected":
            return None, INFEASIBLE
        return None, status


def braking_start(s: ScaledState, n_steps: int) -> np.ndarray:
    """The positions of the commands that move from ``w_prev`` towards 0 by the largest
    steps, ``d`` down and ``u`` up, clipped to ``[-1, 1]`` (at rest from some step on)."""
    w, last = np.empty(n_steps), s.w_prev
    for k in range(n_steps):
        last = (
            min(max(0.0, last - s.d), last + s.u, 1.0)
            if last > 0
            else max(min(0.0, last + s.u), last - s.d, -1.0)
        )
        w[k] = last
    return np.cumsum(w)
