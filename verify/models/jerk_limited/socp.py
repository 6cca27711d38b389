"""Jerk horizon oracle: the jerk-limited truncated problem as an SOCP (Clarabel).

The DPP problems of :class:`~verify.oracles.socp.SocpHorizonOracle` (same frame, cones,
retries and tolerance argument) with the linear constraints of
:mod:`verify.models.jerk_limited.horizon`: ``|a_k - a_{k-1}| <= J dt`` for ``k >= 1`` and, in the
inner variant, ``|a_{N-1}| <= J dt`` (with ``dq_N = 0``). The jerk window of ``a_0`` enters
through the step-0 parameters ``a0_lo, a0_hi``, so the problems stay DPP.

**Step units** (:class:`verify.oracles.step_units.StepUnits`: time ``dt``, position
``ddq_max dt^2``, powers of two, so the change is exact). In SI units a 1 kHz program mixes
accelerations of ~10 rad/s^2 with near-limit positions of ~1e-5 rad, and Clarabel's
residuals, relative to the largest entries, left position rows off by ~1.2e-11 rad: through
the sensitivity ``2 / dt^2 = 2e6`` of a cone binding at ``t = dt`` that is an error of
3.66e-5 rad/s^2 (Panda joint 5, seed 11), 6.97e-5 (Panda joint 4) and 7.30e-5 (FR3 joint
5, seed 3) on the lower end of one-point intervals at the kernel's boundary, beyond
tolerances of 3e-5, 2.5e-5 and 2e-5. In step units ``dt = 1`` and accelerations are within
a factor 2 of 1: the same states are solved to 2e-11 .. 8e-10 rad/s^2. The jerk rows are
written in those units (``J dt / acceleration unit``, exact).

Settings (:data:`JERK_CLARABEL_OPTIONS`), measured on the campaign states of the 15
certified jerk sets (seeds 0, 3, 11, 12, 13 at ``--samples 40``, seed 3 at 20, seeds 1 and
2 at 100: 325 states): gap and feasibility tolerances of 1e-11, static regularisation 1e-10
and 200 iterations solved all of them (no "almost solved") to at most 1.6e-8 rad/s^2
(8e-4 of the tolerance); with 1e-12 three boundary states ended "almost solved". Retries:
regularisation 1e-8, then also shorter steps.
"""

from __future__ import annotations

import cvxpy as cp

from verify.models.jerk_limited.horizon import JerkHorizonMixin, horizon_tolerance, jerk_residuals
from verify.models.jerk_limited.keys import jerk_step
from verify.oracles.base import Tolerance
from verify.oracles.socp import CLARABEL_OPTIONS, SocpHorizonOracle
from verify.oracles.step_units import StepUnits

#: Over the nominal settings: tighter tolerances, more regularisation and iterations
#: (module docstring).
JERK_CLARABEL_OPTIONS = {
    **CLARABEL_OPTIONS,
    "tol_gap_abs": 1e-11,
    "tol_gap_rel": 1e-11,
    "tol_feas": 1e-11,
    "static_regularization_constant": 1e-10,
    "max_iter": 200,
}
#: Residuals of the recursion rows at those settings, with a margin: measured at most
#: 1.3e-15 rad (positions) and 4e-12 rad/s (velocities) on the campaign states of seeds 11
#: and 12 at ``--samples 40`` and seed 3 at 20, against 2.3e-10 rad in SI units.
JERK_POSITION_RESIDUAL = 1e-13
JERK_VELOCITY_RESIDUAL = 1e-11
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

    def program_units(self) -> StepUnits:
        """Step units, whatever the magnitudes (module docstring)."""
        return StepUnits.of(self.params.dt, self.params.ddq_max)

    def _build(self, variant: str, sense) -> cp.Problem:
        nominal = super()._build(variant, sense)
        a = next(v for v in nominal.variables() if v.name() == "a")
        step = jerk_step(self.params) / self.units.acceleration  # exact: a power of two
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
            JERK_VELOCITY_RESIDUAL / self.params.dt,
            f"Clarabel in step units (time {self.units.time:g} s, position "
            f"{self.units.position:g} rad) at gap and feasibility tolerances of 1e-11: the "
            "recursion rows were met to at most 1.3e-15 rad and 4e-12 rad/s on sampled "
            f"1 kHz states; bound used eps = {JERK_POSITION_RESIDUAL:g} rad, and a velocity "
            f"residual of {JERK_VELOCITY_RESIDUAL:g} rad/s, which moves a_0 by at most "
            "that over dt",
        )
