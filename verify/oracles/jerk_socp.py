"""Jerk horizon oracle: the jerk-limited truncated problem as an SOCP (Clarabel).

The DPP problems of :class:`~verify.oracles.socp.SocpHorizonOracle` (same frame, cones,
settings, retries and tolerance argument) with the linear constraints of
:mod:`verify.oracles.jerk_horizon`: ``|a_k - a_{k-1}| <= J dt`` for ``k >= 1`` and, in the
inner variant, ``|a_{N-1}| <= J dt`` (with ``dq_N = 0``). The jerk window of ``a_0`` enters
through the step-0 parameters ``a0_lo, a0_hi``, so the problems stay DPP.

Settings (:data:`JERK_CLARABEL_OPTIONS`): the nominal static regularisation 1e-12 ended 19
of 39 feasible random Fig. 4 jerk states "almost solved" (``optimal_inaccurate``), even with
the nominal retries; 1e-10 with 200 iterations solved all 39 (as did 1e-8), within 2e-10
rad/s^2 of the greedy oracle. Retries: 1e-8, then also shorter steps.
"""

from __future__ import annotations

import cvxpy as cp

from verify.oracles.jerk_horizon import JerkHorizonMixin, jerk_residuals
from verify.oracles.socp import CLARABEL_OPTIONS, SocpHorizonOracle

#: Over the nominal settings: more regularisation and iterations (module docstring).
JERK_CLARABEL_OPTIONS = {
    **CLARABEL_OPTIONS,
    "static_regularization_constant": 1e-10,
    "max_iter": 200,
}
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
