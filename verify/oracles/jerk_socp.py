"""Jerk horizon oracle: the jerk-limited truncated problem as an SOCP (Clarabel).

The DPP problems of :class:`~verify.oracles.socp.SocpHorizonOracle` (same frame, cones,
settings, retries and tolerance argument) with the linear constraints of
:mod:`verify.oracles.jerk_horizon`: ``|a_k - a_{k-1}| <= J dt`` for ``k >= 1`` and, in the
inner variant, ``|a_{N-1}| <= J dt`` (with ``dq_N = 0``). The jerk window of ``a_0`` enters
through the step-0 parameters ``a0_lo, a0_hi``, so the problems stay DPP.

Settings (:data:`JERK_CLARABEL_OPTIONS`), measured on sampled jerk states: the nominal
static regularisation 1e-12 ended 19 of 39 feasible random Fig. 4 jerk states "almost
solved" (``optimal_inaccurate``), even with the nominal retries; 1e-10 with 200 iterations
solved them all. The nominal gap and feasibility tolerances (1e-10) are too loose at 1 kHz:
a residual of ~1e-9 rad moves ``a_0`` by up to ``2 eps / dt^2 = 2e-3`` rad/s^2, and on
one-point intervals at the kernel's boundary (Panda joints 2 and 4, FR3 joint 1) the error
was 1.8e-3, 4.2e-5 and 1.1e-4 rad/s^2; with 1e-12 it was 3e-9, 5e-8 and 4e-8. Retries:
regularisation 1e-8, then also shorter steps.
"""

from __future__ import annotations

import cvxpy as cp

from verify.oracles.base import Tolerance
from verify.oracles.jerk_horizon import JerkHorizonMixin, horizon_tolerance, jerk_residuals
from verify.oracles.socp import CLARABEL_OPTIONS, SocpHorizonOracle

#: Over the nominal settings: more regularisation and iterations (module docstring).
JERK_CLARABEL_OPTIONS = {
    **CLARABEL_OPTIONS,
    "tol_gap_abs": 1e-12,
    "tol_gap_rel": 1e-12,
    "tol_feas": 1e-12,
    "static_regularization_constant": 1e-10,
    "max_iter": 200,
}
#: Position residual at those settings [rad]: 1e-12 relative to norms up to ~10.
JERK_POSITION_RESIDUAL = 1e-11
#: Retries of a failed solve, in order.
JERK_RETRY_OPTIONS = (
    {"static_regularization_constant": 1e-8},
    {"static_regularization_constant": 1e-8, "max_step_fraction": 0.95},
)


class JerkSocpHorizonOracle(JerkHorizonMixin, SocpHorizonOracle):
    """Jerk-limited truncated problem by Clarabel (see the module docstring)."""

    name = "jerk_socp"
    DEFAULT_OPTIONS = JERK_CLARABEL_OPTIONS
    RETRY_OPTIONS = JERK_RETRY_OPTIONS

    def _build(self, variant: str, sense) -> cp.Problem:
        nominal = super()._build(variant, sense)
        a = next(v for v in nominal.variables() if v.name() == "a")
        step = self.params.jerk_step
        constraints = [cp.abs(jerk_residuals(a)) <= step] if self.n_steps > 1 else []
        if variant == "inner":
            constraints.append(cp.abs(a[self.n_steps - 1]) <= step)
        problem = cp.Problem(nominal.objective, [*nominal.constraints, *constraints])
        assert problem.is_dcp(dpp=True), "the jerk truncated problem must be DPP"  # type: ignore[call-arg]
        return problem

    def tolerance(self) -> Tolerance:
        return horizon_tolerance(
            self.params,
            JERK_POSITION_RESIDUAL,
            2e-6,
            0.0,
            "Clarabel at gap and feasibility tolerances of 1e-12, relative to data and "
            "iterate norms up to ~10",
        )
