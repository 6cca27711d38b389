"""Robust horizon oracle: the scenario and tube programs of (4) as smooth convex NLPs (Ipopt).

The Ipopt twin of :mod:`verify.models.robust.socp`: the same programs
(:mod:`verify.models.robust.horizon`), written through :class:`CasadiBuilder`, with each
certified step and side in the concave, position-unit form of
:mod:`verify.oracles.ipopt` (``z`` a variable ``>= 0``, ``mu = z - h^2 c2 >= 0`` and
``y + z - (x^2 + (y - z)^2) / (y + z) >= 0``, where ``y = c0`` is a margin held ``>= 0`` by
variable bounds). The feedback program's coefficients are sums over many variables, which
it lifts into variables of their own (:meth:`CasadiBuilder.lift`): on them directly each
cone's Hessian would be dense in all of them. The tube programs' coefficients are a few
variables each and are not lifted (the measurements behind both choices:
``docs/results.md``, "Oracle settings").
The Ipopt settings and tolerance argument are the nominal
:class:`~verify.oracles.ipopt.IpoptHorizonOracle`'s, its retries with one more
(:data:`ROBUST_RETRY_OPTIONS`); the start is one neutral point per variant (commands 0,
states at mid-range and at rest), since the branches have no single braking trajectory
(:data:`ROBUST_ATTEMPTS`).
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

from verify.models.robust.horizon import RobustHorizonMixin
from verify.oracles.horizon_problem import certificate
from verify.oracles.ipopt import RETRY_OPTIONS, IpoptHorizonOracle

#: Retries over the settings, in order: the nominal adaptive barrier, then the adaptive
#: barrier from a start pushed only 1e-6 inside the variable bounds (Ipopt's default push is
#: 1e-2). The one Fig. 4 robust state of the default campaign that stalled at
#: "Solved_To_Acceptable_Level" (0.16 rad from a limit at 1.9 rad/s, a step-0 interval of
#: width 1.8e-6) sits where Ipopt's outcome changes with the 12th digit of the velocity. At
#: it and at 9 velocities 1e-12 .. 1e-4 rad/s away, the settings alone left 7 of the 10
#: states without an answer, with the adaptive retry 3, with this one too none.
ROBUST_RETRY_OPTIONS: tuple[dict[str, Any], ...] = (
    *RETRY_OPTIONS,
    {"bound_push": 1e-6, "bound_frac": 1e-6, "mu_strategy": "adaptive"},
)
#: The nominal attempts without the braking start: the settings, then each retry, all from
#: the neutral point.
ROBUST_ATTEMPTS = tuple((i, "neutral") for i in range(1 + len(ROBUST_RETRY_OPTIONS)))


class CasadiBuilder:
    """:class:`~verify.models.robust.horizon.Builder` collecting CasADi rows and bounds."""

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.x: list = []
        self.bounds: dict[str, list] = {"lbx": [], "ubx": [], "x0": []}
        self.rows: list = []

    def variables(self, n: int, name: str, lower: float, upper: float):
        v = ca.SX.sym(name, n)
        self.x.append(v)
        # The start: mid-range where both bounds are finite, just inside a lower bound alone
        # (no variable has an upper one alone), 0 for a free (lifted) variable.
        if math.isfinite(upper):
            start = 0.5 * (lower + upper)
        elif math.isfinite(lower):
            start = lower + 1e-2
        else:
            start = 0.0
        for key, value in zip(self.bounds, (lower, upper, start), strict=True):
            self.bounds[key].append(np.full(n, value))
        return v

    def equal(self, expr) -> None:
        self.rows.append((expr, 0.0, 0.0))

    def nonneg(self, expr) -> None:
        self.rows.append((expr, 0.0, np.inf))

    def stack(self, exprs: list):
        return ca.vertcat(*exprs)

    def lift(self, expr, lower: float):
        """Variables equal to ``expr`` (linear rows), bounded below by ``lower``."""
        lifted = self.variables(expr.shape[0], "lifted", lower, np.inf)
        self.equal(lifted - expr)
        return lifted

    def certificate(self, c0, c1, c2) -> None:
        z = self.variables(c0.shape[0], "z", 0.0, np.inf)
        mu = z - self.dt * self.dt * c2
        x, y, _ = certificate(c0, c1, c2, mu, self.dt)
        cone = y + z - (x * x + (y - z) ** 2) / (y + z)
        self.rows += [(mu, 0.0, np.inf), (cone, 0.0, np.inf)]


class RobustIpoptHorizonOracle(RobustHorizonMixin, IpoptHorizonOracle):
    """Robust truncated (4) by Ipopt: outer (scenarios) and inner (tubes), 4 solves.

    Arguments as :class:`~verify.models.robust.horizon.RobustHorizonMixin`.
    """

    name = "robust_ipopt"
    RETRY_OPTIONS = ROBUST_RETRY_OPTIONS
    attempts = ROBUST_ATTEMPTS

    def build(self) -> None:
        self._starts: dict[str, np.ndarray] = {}
        super().build()

    def _build(self, variant: str, options: dict):
        b = CasadiBuilder(self.program_dt)
        ddq_max = float(self.program_limits.ddq_max[0])
        a0 = b.variables(1, "a0", -ddq_max, ddq_max)  # variable 0: its bounds are set per solve
        p = ca.SX.sym("p", 3)
        getattr(self.program(), variant)(b, p[0], p[1], a0[0])
        nlp = {
            "x": ca.vertcat(*b.x),
            "p": p,
            "f": -p[2] * a0[0],
            "g": ca.vertcat(*(row[0] for row in b.rows)),
        }
        solver = ca.nlpsol(
            f"robust_ipopt_{variant}",
            "ipopt",
            nlp,
            {"ipopt": options, "print_time": False, "error_on_fail": False},
        )
        self._starts[variant] = np.concatenate(b.bounds["x0"])
        bounds = {key: np.concatenate(b.bounds[key]) for key in ("lbx", "ubx")}
        for key, index in (("lbg", 1), ("ubg", 2)):
            bounds[key] = np.concatenate([np.full(row[0].shape[0], row[index]) for row in b.rows])
        return solver, bounds

    def neutral_start(self, variant: str) -> np.ndarray:
        return self._starts[variant]

    def prepare(self, q0: float, dq0: float, a0: tuple[float, float]) -> None:
        q0, dq0, a0 = self.in_program_units(q0, dq0, a0)
        self._state = (q0, dq0, a0, self.neutral_start("outer"))  # no braking start
