"""Horizon oracle: the truncated problem (4) as a second-order cone program (Clarabel).

The same truncated problem as :mod:`verify.oracles.ipopt`, in the same near-limit frame
(:mod:`verify.oracles.horizon_problem`: positions measured from the limit nearer to the initial
state), written as what it is, a convex conic program: the recursion (1), the
velocity and acceleration limits and the exact step-0 interval of ``a_0``
(:func:`~verify.oracles.horizon_problem.first_step_bounds`) are linear, and the certificate of each
later step and side is one rotated second-order cone ``||(x, y - z)||_2 <= y + z``
(:func:`verify.oracles.horizon_problem.certificate`). The frame state and the step-0 interval enter
as four ``cp.Parameter`` objects and every expression is affine in them, so each of the
four problems (inner/outer, max/min) is DPP: cvxpy canonicalises it once, and a solve only
substitutes the parameters and calls Clarabel (an interior-point method, so there is no warm
start to give it). Every solve builds a fresh Clarabel solver (``warm_start=False``):
cvxpy's default reuses the previous solver through Clarabel's ``update``, and a state's
result then depended on the states solved before it (one state went from "optimal" to
"optimal_inaccurate" with the order of a batch), so a resumed or differently chunked
campaign could not reproduce its rows. It costs ~0.8 ms (9 %) per state.

Tuning, measured on the stratified Fig. 3 / Fig. 4 states: Clarabel's default static
regularisation (1e-8) left near-limit solves crawling to "almost solved" (cvxpy's
``optimal_inaccurate``) with errors up to 0.4 rad/s^2; 1e-12 removes that. Gap and
feasibility tolerances of 1e-11 or 1e-12 buy accuracy on most states but turn a few percent
of the near-limit and boundary solves into ``optimal_inaccurate``. With 1e-10 about one solve
in 500 ends "almost solved" (mostly within 1e-5 rad of a limit, approached slowly, or a hair
from the boundary of ``Vc``); a retry with the regularisation 1e-11 solved 19 of the 19 such
solves among 9532 on near-limit and stratified states (shorter steps,
``max_step_fraction = 0.95``, solved 17), and both together the one left in a 1000-state
campaign (:data:`RETRY_OPTIONS`, tried in order).
"""

from __future__ import annotations

import itertools
import math
import warnings
from typing import Any

import cvxpy as cp

from verify.oracles.base import INFEASIBLE, OK, Tolerance
from verify.oracles.horizon_oracle import HorizonOracle
from verify.oracles.horizon_problem import (
    VARIANTS,
    certificate,
    position_margins,
    recursion_residuals,
)
from verify.oracles.step_units import units_note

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

#: A failed solve (neither optimal nor infeasible) is repeated with these settings, in
#: order: a little more regularisation, then also shorter interior-point steps, rescue the
#: rare solves that end "almost solved".
RETRY_OPTIONS: tuple[dict[str, Any], ...] = (
    {"static_regularization_constant": 1e-11},
    {"static_regularization_constant": 1e-11, "max_step_fraction": 0.95},
)

#: The senses of the optimisation of ``a_0``, one DPP problem each.
SENSES = {"max": cp.Maximize, "min": cp.Minimize}


class SocpHorizonOracle(HorizonOracle):
    """Truncated (4) by Clarabel through cvxpy (see the module docstring)."""

    name = "socp"
    DEFAULT_OPTIONS = CLARABEL_OPTIONS
    RETRY_OPTIONS = RETRY_OPTIONS

    def build(self) -> None:
        self.q0 = cp.Parameter(name="q0")
        self.dq0 = cp.Parameter(name="dq0")
        self.a0_lo = cp.Parameter(name="a0_lo")
        self.a0_hi = cp.Parameter(name="a0_hi")
        self._problems = {
            (variant, sense): self._build(variant, SENSES[sense])
            for variant, sense in itertools.product(VARIANTS, SENSES)
        }

    def _build(self, variant: str, sense) -> cp.Problem:
        """One DPP problem: ``sense(a_0)`` over the truncated (4) of ``variant``, in the frame
        and in step units."""
        n, dt, limits = self.n_steps, self.program_dt, self.program_limits
        a, q, dq = (cp.Variable(n, name=name) for name in ("a", "q", "dq"))
        q_all, dq_all = cp.hstack([self.q0, q]), cp.hstack([self.dq0, dq])
        constraints = [residual == 0 for residual in recursion_residuals(q_all, dq_all, a, dt)]
        # a_0: the exact step-0 interval within |a_0| <= ddq_max (horizon.first_step_bounds).
        constraints += [a[0] >= self.a0_lo, a[0] <= self.a0_hi, cp.abs(dq) <= limits.dq_max[0]]
        if variant == "inner":
            constraints.append(dq[n - 1] == 0)
        if n > 1:  # steps 1 .. N - 1: one certificate cone per step and side
            constraints.append(cp.abs(a[1:]) <= limits.ddq_max[0])
            margins = position_margins(q[: n - 1], dq[: n - 1], a[1:], limits)
            for side, (c0, c1, c2) in margins.items():
                mu = cp.Variable(n - 1, nonneg=True, name=f"mu_{side}")
                x, y, z = certificate(c0, c1, c2, mu, dt)
                constraints.append(cp.SOC(y + z, cp.vstack([x, y - z]), axis=0))
        problem = cp.Problem(sense(a[0]), constraints)
        assert problem.is_dcp(dpp=True), "the truncated (4) must be DPP"  # type: ignore[call-arg]
        return problem

    def tolerance(self) -> Tolerance:
        ddq_max, h = self.params.ddq_max, self.params.dt
        # Clarabel's 1e-10, relative to data and iterate norms up to ~10, in the programs' units
        eps = 1e-9 * self.units.position
        bound = 2.0 * eps / (h * h)
        return Tolerance(
            2e-6 * ddq_max,
            f"{units_note(self.units)}"
            "Clarabel stops at duality-gap and feasibility residuals of 1e-10, relative to "
            "the norms of the (equilibrated) data and iterate, which hold positions, "
            "velocities and accelerations (up to ~10): position residuals eps <= ~1e-9 rad. "
            "Step 0, where a margin binding at time t has the "
            "unbounded sensitivity 2 / t^2, is imposed as its exact interval of a_0 (linear "
            "bounds, residual in rad/s^2); the cones of the steps k >= 1 bind at t >= h, "
            "where a change delta of a_0 moves every position by at least delta h^2 / 2, "
            "so eps costs at most 2 eps / h^2 (e.g. the next state's braking condition "
            "dq_1^2 <= 2 ddq_max m_1: d a_0 / d m_1 = 2 ddq_max / (2 dq_1 h + ddq_max h^2) "
            f"<= 2 / h^2). Bound here: 2 eps / h^2 = {bound:.2g} rad/s^2 (h = {h:g} s), "
            f"within 2e-6 ddq_max = {2e-6 * ddq_max:.2g} for h >= "
            f"{math.sqrt(2.0 * eps / (2e-6 * ddq_max)):.2g} s. Measured: at most 1.3e-7 "
            "rad/s^2 over the default campaign, 1.3e-6 (1.1e-7 ddq_max) over a 1000-state "
            "one (seed 1), 2e-6 over near-limit states 1e-12 .. 1e-2 rad from a limit at "
            "every approach speed (a next state 1e-10 rad from the limit: eps = 1e-10 rad "
            "through 2 / h^2).",
        )

    def prepare(self, q0: float, dq0: float, a0: tuple[float, float]) -> None:
        """The DPP parameters, in the units of the programs."""
        q0, dq0, (lo, hi) = self.in_program_units(q0, dq0, a0)
        self.q0.value, self.dq0.value, self.a0_lo.value, self.a0_hi.value = q0, dq0, lo, hi

    def attempt(self, variant: str, sense: str, attempt: dict) -> tuple[float, str]:
        """One solve with the Clarabel settings ``attempt`` at the prepared parameters."""
        problem = self._problems[variant, sense]
        try:
            with warnings.catch_warnings():  # "solution may be inaccurate": in the status
                warnings.simplefilter("ignore", UserWarning)
                problem.solve(solver=cp.CLARABEL, warm_start=False, **attempt)
        except cp.SolverError as error:
            return math.nan, str(error)
        if problem.status == cp.OPTIMAL:
            return float(problem.value) * self.units.acceleration, OK
        if problem.status == cp.INFEASIBLE:
            return math.nan, INFEASIBLE
        return math.nan, str(problem.status)
