"""Robust horizon oracle: the scenario and tube programs of (4) as SOCPs (Clarabel).

The programs are those of :mod:`verify.models.robust.horizon`, written through
:class:`CvxpyBuilder`: recursion (1), bounds and box containment are linear, each certified
step and side is one rotated cone (:func:`verify.oracles.horizon_problem.certificate`). Everything
else is the nominal :class:`~verify.oracles.socp.SocpHorizonOracle`: the DPP parameters
(frame state and step-0 interval of ``a_0``), the solves and retries of
:class:`~verify.oracles.horizon_oracle.HorizonOracle`, the tolerance argument (step 0
exact, every cone of a later step or branch binds at ``t >= h`` from the start) and the
mapping back from the near-limit frame. Only the Clarabel settings differ
(:data:`ROBUST_CLARABEL_OPTIONS`, :data:`ROBUST_RETRY_OPTIONS`), as the base's per-subclass
``DEFAULT_OPTIONS`` and ``RETRY_OPTIONS``.
"""

from __future__ import annotations

import math
import warnings

import cvxpy as cp

from verify.models.robust.horizon import RobustHorizonMixin
from verify.oracles.horizon_problem import certificate
from verify.oracles.socp import CLARABEL_OPTIONS, SocpHorizonOracle

#: Over the nominal settings: Clarabel's default static regularisation, and twice the
#: iterations. The nominal 1e-12 ended the tube programs, with their many redundant and free
#: directions (commands of corners that never bind), in "InsufficientProgress" (the dual
#: residual jumps from 1e-7 to 1e-4 in one step); the default solved the same programs to
#: "optimal". The nominal 100 iterations stopped 2 of the 800 Fig. 4 robust states of the
#: default campaign (20 % of ddq_max, 0.002 rad from a limit) "almost solved" at every
#: retry; they need 101 and 106 and then agree with the closed form to 1e-6 rad/s^2.
ROBUST_CLARABEL_OPTIONS = {
    **CLARABEL_OPTIONS,
    "static_regularization_constant": 1e-8,
    "max_iter": 200,
}

#: Retries of a failed solve, in order. Measured on 160 solves 1e-6 .. 2 rad from a limit
#: (Fig. 4 limits, E = 0, 0.6, 2.4 and with state noise): 3 ended "almost solved" with the
#: settings above, and shorter interior-point steps solved all 3; the nominal retries (1e-11)
#: failed them.
ROBUST_RETRY_OPTIONS = (
    {"max_step_fraction": 0.95},
    {"static_regularization_constant": 1e-9},
    {"static_regularization_constant": 1e-9, "max_step_fraction": 0.9},
)


class CvxpyBuilder:
    """:class:`~verify.models.robust.horizon.Builder` collecting cvxpy constraints."""

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.constraints: list = []

    def variables(self, n: int, name: str, lower: float, upper: float):
        v = cp.Variable(n, name=name)
        self.constraints += [v >= lower] if math.isfinite(lower) else []
        self.constraints += [v <= upper] if math.isfinite(upper) else []
        return v

    def equal(self, expr) -> None:
        self.constraints.append(expr == 0)

    def nonneg(self, expr) -> None:
        self.constraints.append(expr >= 0)

    def stack(self, exprs: list):
        return cp.hstack(exprs)

    def lift(self, expr, lower: float):
        """``expr`` itself (cvxpy's canonicalisation adds what Clarabel needs), ``>= lower``."""
        if math.isfinite(lower):
            self.nonneg(expr - lower)
        return expr

    def certificate(self, c0, c1, c2) -> None:
        mu = cp.Variable(c0.shape, nonneg=True)
        x, y, z = certificate(c0, c1, c2, mu, self.dt)
        self.constraints.append(cp.SOC(y + z, cp.vstack([x, y - z]), axis=0))


class RobustSocpHorizonOracle(RobustHorizonMixin, SocpHorizonOracle):
    """Robust truncated (4) by Clarabel: outer (scenarios) and inner (tubes), 4 solves.

    Arguments as :class:`~verify.models.robust.horizon.RobustHorizonMixin`.
    """

    name = "robust_socp"
    DEFAULT_OPTIONS = ROBUST_CLARABEL_OPTIONS
    RETRY_OPTIONS = ROBUST_RETRY_OPTIONS

    def _build(self, variant: str, sense) -> cp.Problem:
        builder = CvxpyBuilder(self.program_dt)
        a0 = cp.Variable(name="a0")
        builder.constraints += [a0 >= self.a0_lo, a0 <= self.a0_hi]
        getattr(self.program(), variant)(builder, self.q0, self.dq0, a0)
        with warnings.catch_warnings():
            # The feedback program's scalar sums make cvxpy warn "too many subexpressions":
            # its canonicalisation then takes ~25 s, once per process and problem. A cost,
            # measured in docs/robust_oracles.md, not a fault of the program.
            warnings.filterwarnings("ignore", "Constraint #", UserWarning)
            problem = cp.Problem(sense(a0), builder.constraints)
        assert problem.is_dcp(dpp=True), "the robust truncated (4) must be DPP"  # type: ignore[call-arg]
        return problem
