"""Horizon oracle: the truncated problem (4) as a smooth convex NLP, by Ipopt through CasADi.

Everything is in the near-limit frame of :mod:`verify.oracles.horizon_problem` (positions
measured from the limit nearer to the initial state, limits ``[-(q_max - q_min), 0]``).
Variables: the accelerations ``a_k``, the states ``(q_k, dq_k)`` at the step ends and, per
step ``k >= 1`` and side, the certificate term ``z = h^2 c2 + mu`` of that module.
Constraints: recursion (1) (equalities), ``|a_k| <= ddq_max``, ``|dq_k| <= dq_max`` (and
``dq_N = 0`` for the inner variant), ``q_min <= q_k <= q_max`` and the exact step-0 interval
of ``a_0`` (:func:`~verify.oracles.horizon_problem.first_step_bounds`; all variable bounds,
set per solve), and the certificate of :mod:`verify.oracles.horizon_problem`
for the steps ``1 .. N - 1`` as ``mu = z - h^2 c2 >= 0`` with ``z >= 0`` (a bound) and::

    (4 y z - x^2) / (y + z) = y + z - (x^2 + (y - z)^2) / (y + z) >= 0.

That function is concave (``y + z`` minus a quadratic-over-linear), smooth where ``y + z > 0``
(interior iterates keep ``z > 0``), and in position units: about four times the lowest
margin of the step when it binds. So the NLP is convex, every KKT point is the optimum, and
``constr_viol_tol`` is a tolerance in radians. The plain product ``4 y z - x^2 >= 0`` is
neither: near a limit its values are ~1e-10 rad^2, below Ipopt's absolute tolerance, which
then accepts trajectories through the limit with bounds off by more than ``ddq_max / 10``.
At step 0 the certificate degenerates at a corner (``y = 0`` forces ``x = z = 0``, where the
function above is 0/0) and its sensitivity is unbounded near a limit; the exact step-0
interval, a variable bound, has neither problem.

The frame state and the sense are the NLP parameter ``p = (q_0, dq_0, s)``, the objective
``-s a_0``: one ``nlpsol`` per variant and option set (the settings, and with
:data:`RETRY_OPTIONS`)
serves every state and both senses. A solve starts from the state's braking trajectory
(:meth:`IpoptHorizonOracle.braking_start`, feasible from any state of ``V``); if that does
not succeed, from a neutral point (at rest at mid-range), then from it with the adaptive
barrier (:data:`ATTEMPTS`). Measured on the boundary and corner states of a 1000-state
campaign: median 27 ms per state against 42 ms from the neutral start alone (16 Ipopt
iterations per solve against 22 on stratified and near-limit states), and the one-point
interval at the boundary of ``Vc`` that stalled at "Solved_To_Acceptable_Level" from the
neutral start succeeds. (Warm starts from the previous state's solution took more iterations
and failed more often, as interior-point warm starts tend to.) Only "Solve_Succeeded" is a
value: "Solved_To_Acceptable_Level" is retried and, if it persists, reported as a failure.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

from verify.oracles.base import INFEASIBLE, OK, Tolerance
from verify.oracles.horizon_oracle import HorizonOracle
from verify.oracles.horizon_problem import (
    SIDES,
    VARIANTS,
    certificate,
    position_margins,
    recursion_residuals,
)
from verify.oracles.step_units import units_note

#: Ipopt settings: quiet, tight enough for :meth:`IpoptHorizonOracle.tolerance`, monotone
#: barrier (the adaptive one failed more often on these degenerate problems) and
#: infeasibility detection early (states outside ``V`` otherwise hit ``max_iter``).
#: Ipopt's unscaled constraint violation [rad] and complementarity tolerances.
CONSTR_VIOL_TOL = 1e-10
COMPL_INF_TOL = 1e-10
IPOPT_OPTIONS: dict[str, int | float | str] = {
    "print_level": 0,
    "sb": "yes",
    "tol": 1e-8,
    "constr_viol_tol": CONSTR_VIOL_TOL,
    "compl_inf_tol": COMPL_INF_TOL,
    "acceptable_iter": 0,
    "bound_relax_factor": 0.0,
    "mu_strategy": "monotone",
    "expect_infeasible_problem": "yes",
    "max_iter": 500,
}

#: Overrides of the later attempts: the adaptive barrier rescues some one-point intervals on
#: the boundary of ``Vc``, where the monotone one can stall at "Solved_To_Acceptable_Level";
#: a smaller initial barrier (``mu_init`` 1e-3 instead of 0.1) rescues the rarer ones that
#: stall from every start with both (1 of 4000 stratified Fig. 3 states, seed 0: a
#: one-point interval [10, 10] on the boundary of ``Vc``, whose inner max stalled three
#: times; the adaptive barrier from the braking start, and ``mu_init`` 1e-3 from either
#: start, solve it).
RETRY_OPTIONS: tuple[dict[str, Any], ...] = ({"mu_strategy": "adaptive"}, {"mu_init": 1e-3})

#: The attempts at one solve, in order, until one succeeds or proves infeasibility:
#: ``(options, start)`` with options an index into
#: :meth:`~verify.oracles.horizon_oracle.HorizonOracle.option_sets` (0: :data:`IPOPT_OPTIONS`,
#: 1 and 2: plus an entry of :data:`RETRY_OPTIONS`) and start ``"braking"`` (the state's
#: braking trajectory, :meth:`IpoptHorizonOracle.braking_start`) or ``"neutral"`` (at rest at
#: mid-range). Only a failed attempt is followed by the next, so they cost nothing where the
#: first succeeds; every retry is recorded in the status of a solve that still fails.
ATTEMPTS: tuple[tuple[int, str], ...] = (
    (0, "braking"),
    (0, "neutral"),
    (1, "neutral"),
    (1, "braking"),
    (2, "braking"),
    (2, "neutral"),
)

#: The senses of the optimisation of ``a_0`` and the value of ``s`` in ``p = (q0, dq0, s)``.
SENSES = {"max": 1.0, "min": -1.0}


def ipopt_nlpsol(name: str, nlp: dict, options: dict):
    """CasADi's Ipopt ``nlpsol`` for ``nlp`` with the Ipopt ``options``, quiet: no timing
    print, no exception on a failed solve (the status is read instead), no evaluation
    warnings (a NaN in a trial point is Ipopt's to reject)."""
    return ca.nlpsol(
        name,
        "ipopt",
        nlp,
        {
            "ipopt": options,
            "print_time": False,
            "error_on_fail": False,
            "show_eval_warnings": False,
        },
    )


class IpoptHorizonOracle(HorizonOracle):
    """Truncated (4) by Ipopt through CasADi (see the module docstring)."""

    name = "ipopt"
    DEFAULT_OPTIONS = IPOPT_OPTIONS
    RETRY_OPTIONS = RETRY_OPTIONS
    attempts = ATTEMPTS

    def build(self) -> None:
        self._solvers = {
            (variant, index): self._build(variant, options)
            for variant in VARIANTS
            for index, options in enumerate(self.option_sets())
        }
        n, mid = self.n_steps, 0.5 * float(self.program_limits.q_min[0])
        self._neutral = np.concatenate([np.zeros(n), np.full(n, mid), np.zeros(3 * n - 2)])
        self._state: tuple[float, float, tuple[float, float], np.ndarray] | None = None

    def _build(self, variant: str, options: dict):
        """The ``nlpsol`` of one variant and its variable and constraint bounds (frame, units
        of the programs)."""
        n, dt, limits = self.n_steps, self.program_dt, self.program_limits
        a, q, dq = (ca.SX.sym(name, n) for name in ("a", "q", "dq"))
        z = {side: ca.SX.sym(f"z_{side}", n - 1) for side in SIDES}
        p = ca.SX.sym("p", 3)
        q_all, dq_all = ca.vertcat(p[0], q), ca.vertcat(p[1], dq)
        rows = [(g, 0.0, 0.0) for g in recursion_residuals(q_all, dq_all, a, dt)]
        # Step 0 is the bound on a_0 set per solve (horizon.first_step_bounds); the
        # certificates cover the steps 1 .. N - 1.
        margins = position_margins(q[: n - 1], dq[: n - 1], a[1:], limits) if n > 1 else {}
        for side, (c0, c1, c2) in margins.items():
            mu = z[side] - dt * dt * c2
            x, y, _ = certificate(c0, c1, c2, mu, dt)
            cone = y + z[side] - (x * x + (y - z[side]) ** 2) / (y + z[side])
            rows += [(mu, 0.0, np.inf), (cone, 0.0, np.inf)]
        rows += self.extra_rows(a, q, dq, variant)
        nlp = {
            "x": ca.vertcat(a, q, dq, z["upper"], z["lower"]),
            "p": p,
            "f": -p[2] * a[0],
            "g": ca.vertcat(*(row[0] for row in rows)),
        }
        solver = ipopt_nlpsol(f"ipopt_{variant}", nlp, options)
        ddq_max, dq_max = float(limits.ddq_max[0]), float(limits.dq_max[0])
        dq_last = 0.0 if variant == "inner" else dq_max
        sizes = [n, n, n, n - 1, n - 1]
        bounds = {
            "lbx": np.repeat([-ddq_max, limits.q_min[0], -dq_max, 0.0, 0.0], sizes),
            "ubx": np.repeat([ddq_max, limits.q_max[0], dq_max, np.inf, np.inf], sizes),
            "lbg": np.concatenate([np.full(g.shape[0], lo) for g, lo, _ in rows]),
            "ubg": np.concatenate([np.full(g.shape[0], hi) for g, _, hi in rows]),
        }
        bounds["lbx"][3 * n - 1], bounds["ubx"][3 * n - 1] = -dq_last, dq_last
        return solver, bounds

    def extra_rows(self, a, q, dq, variant: str) -> list[tuple[Any, float, float]]:
        """Constraints ``(g, lower, upper)`` on the accelerations ``a`` and the samples'
        positions ``q`` and velocities ``dq`` (``k = 1 .. N``, frame, units of the programs)
        that a subclass adds to ``variant`` (the jerk limit of
        :mod:`verify.models.jerk_limited.ipopt`); none here."""
        return []

    def tolerance(self) -> Tolerance:
        ddq_max, h = self.params.ddq_max, self.params.dt
        eps = CONSTR_VIOL_TOL * self.units.position  # rad: the programs' units
        bound = 2.0 * eps / (h * h) + COMPL_INF_TOL * self.units.acceleration
        return Tolerance(
            1e-6 * ddq_max,
            f"{units_note(self.units)}"
            "Ipopt succeeds at an unscaled complementarity of 1e-10 (compl_inf_tol; for the "
            "active bound of a_0, multiplier x slack is the objective error in rad/s^2) and "
            f"an unscaled constraint violation eps = {eps:g} rad (recursion and certificates "
            "in position units), with no bound relaxation (|a|, |dq|, the positions and the "
            "exact step-0 interval of a_0 are variable bounds, met exactly). Step 0, where a "
            "margin binding at time t has the unbounded sensitivity 2 / t^2, is that exact "
            "bound; the certificates of the steps k >= 1 bind at t >= h, where a change "
            "delta of a_0 moves every position by at least delta h^2 / 2, so eps costs at "
            "most 2 eps / h^2 (e.g. the next state's braking condition dq_1^2 <= 2 ddq_max "
            "m_1: d a_0 / d m_1 = 2 ddq_max / (2 dq_1 h + ddq_max h^2) <= 2 / h^2). Bound "
            f"here: 2 eps / h^2 + 1e-10 = {bound:.2g} rad/s^2 (h = {h:g} s), within "
            f"1e-6 ddq_max = {1e-6 * ddq_max:.2g} for h >= "
            f"{math.sqrt(2.0 * eps / (1e-6 * ddq_max)):.2g} s. Measured: at most 1.3e-7 "
            "rad/s^2 over the default campaign, 1.2e-6 (8e-8 ddq_max) over a 1000-state one "
            "(seed 1; states 2e-9 dq_max from the boundary of Vc), 2.9e-9 over near-limit "
            "states 1e-12 .. 1e-2 rad from a limit at every approach speed.",
        )

    def braking_start(self, q: float, dq: float) -> np.ndarray:
        """The NLP variables of the braking trajectory from the frame state ``(q, dq)`` (in
        the units of the programs).

        ``a_k`` by :meth:`braking_command`, ``-sign(dq_k) min(ddq_max, |dq_k| / h)``: full
        braking, then rest. From a state of ``V`` it is feasible for both variants (it stops
        within ``N*`` steps under (11)), so Ipopt starts next to the feasible set instead of
        across it; each certificate term is that of the best multiplier
        ``mu = max(h c1 + 2 c0, 0)``, the maximiser of ``4 y z - x^2``. (Ipopt moves the start
        inside the variable bounds.)
        """
        n, h = self.n_steps, self.program_dt
        a, q_all, dq_all = np.zeros(n), np.full(n + 1, q), np.full(n + 1, dq)
        for k in range(n):
            a[k] = self.braking_command(dq_all[k], a[k - 1] if k else math.nan)
            q_all[k + 1] = q_all[k] + h * dq_all[k] + 0.5 * h * h * a[k]
            dq_all[k + 1] = dq_all[k] + h * a[k]
        margins = position_margins(q_all[1:n], dq_all[1:n], a[1:], self.program_limits)
        z = [
            h * h * c2 + np.maximum(h * c1 + 2.0 * c0, 0.0)
            for c0, c1, c2 in (margins[side] for side in SIDES)
        ]
        return np.concatenate([a, q_all[1:], dq_all[1:], *z])

    def braking_command(self, dq: float, previous: float) -> float:
        """The braking start's command at velocity ``dq`` after ``previous`` (``nan`` at
        step 0): ``-sign(dq) min(ddq_max, |dq| / h)``, whatever came before."""
        ddq_max = float(self.program_limits.ddq_max[0])
        return -math.copysign(min(ddq_max, abs(dq) / self.program_dt), dq)

    def neutral_start(self, variant: str) -> np.ndarray:
        """The start of the ``"neutral"`` attempts: at rest at mid-range, commands 0."""
        return self._neutral

    def prepare(self, q0: float, dq0: float, a0: tuple[float, float]) -> None:
        q0, dq0, a0 = self.in_program_units(q0, dq0, a0)
        self._state = (q0, dq0, a0, self.braking_start(q0, dq0))

    def attempt(self, variant: str, sense: str, attempt: tuple[int, str]) -> tuple[float, str]:
        """One of the :data:`ATTEMPTS` from the state set by :meth:`prepare`."""
        assert self._state is not None, "prepare() sets the state first"
        q0, dq0, a0, braking = self._state
        options, start = attempt
        solver, bounds = self._solvers[variant, options]
        lbx, ubx = bounds["lbx"].copy(), bounds["ubx"].copy()
        lbx[0], ubx[0] = a0
        try:
            sol = solver(
                p=[q0, dq0, SENSES[sense]],
                x0=braking if start == "braking" else self.neutral_start(variant),
                lbx=lbx,
                ubx=ubx,
                lbg=bounds["lbg"],
                ubg=bounds["ubg"],
            )
        except RuntimeError as error:  # CasADi raises on evaluation errors only
            return math.nan, str(error)
        status = solver.stats()["return_status"]
        if status == "Solve_Succeeded":
            return float(sol["x"][0]) * self.units.acceleration, OK
        if status == "Infeasible_Problem_Detected":
            return math.nan, INFEASIBLE
        return math.nan, status
