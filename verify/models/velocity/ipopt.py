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
serves every state and sense. The start is rest at the state (``p = 0``), inside the bounds
of every state in ``[q_min, q_max]``.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from verify.models.velocity.horizon import ScaledState, VelocityHorizonOracle
from verify.oracles.base import INFEASIBLE, OK

#: Ipopt's settings: tight tolerances on the unscaled problem, no bound relaxation, the
#: linear program's constant derivatives declared. The retry adds the adaptive barrier.
VELOCITY_IPOPT_OPTIONS: dict[str, int | float | str] = {
    "print_level": 0,
    "sb": "yes",
    "tol": 1e-12,
    "constr_viol_tol": 1e-12,
    "compl_inf_tol": 1e-12,
    "dual_inf_tol": 1e-10,
    "acceptable_iter": 0,
    "bound_relax_factor": 0.0,
    "nlp_scaling_method": "none",
    "mu_strategy": "monotone",
    "max_iter": 500,
    "hessian_constant": "yes",
    "jac_c_constant": "yes",
    "jac_d_constant": "yes",
}
VELOCITY_IPOPT_RETRY = {"mu_strategy": "adaptive"}


class VelocityIpoptOracle(VelocityHorizonOracle):
    """The truncated velocity problem by Ipopt, positions as variables (module docstring)."""

    name = "velocity_ipopt"
    SOLVER = "Ipopt (tol, constraint violation and complementarity 1e-12)"
    GAP = 1e-11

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
            ca.nlpsol(
                f"velocity_ipopt_{i}",
                "ipopt",
                nlp,
                {
                    "ipopt": options,
                    "print_time": False,
                    "error_on_fail": False,
                    "show_eval_warnings": False,
                },
            )
            for i, options in enumerate(
                (VELOCITY_IPOPT_OPTIONS, {**VELOCITY_IPOPT_OPTIONS, **VELOCITY_IPOPT_RETRY})
            )
        ]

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
            sol = solver(x0=np.zeros(self.n_steps), p=1.0 if sense == "max" else -1.0, **self.bounds(s))
        except RuntimeError as error:  # CasADi raises on evaluation errors only
            return None, str(error)
        status = solver.stats()["return_status"]
        if status == "Solve_Succeeded":
            positions = np.concatenate([[0.0], np.asarray(sol["x"], dtype=float).ravel()])
            return np.diff(positions), OK
        if status == "Infeasible_Problem_Detected":
            return None, INFEASIBLE
        return None, status if status else f"no status ({math.nan})"
