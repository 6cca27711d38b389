"""Jerk horizon oracle: the jerk-limited truncated problem by Ipopt through CasADi.

The program of :class:`~verify.oracles.ipopt.IpoptHorizonOracle` (same frame, certificates,
settings, attempts and tolerance argument) with the rows of
:mod:`verify.models.jerk_limited.horizon`: ``|a_k - a_{k-1}| <= J dt`` for the steps ``k >= 1`` and,
in the inner variant, ``|a_{N-1}| <= J dt`` (with ``dq_N = 0``: at rest, ``a_N = 0``
admissible). Linear rows in rad/s^2, met to Ipopt's constraint violation; the jerk window of
``a_0`` is part of its variable bounds. The constraint violation tolerance is 1e-12 rad
(:data:`JERK_IPOPT_OPTIONS`), so that ``2 eps / dt^2`` stays at 2e-6 rad/s^2 at 1 kHz; on
sampled Fig. 4, Panda and FR3 jerk states it changed no status and no value against the
nominal 1e-10 (Ipopt's final iterates met it already). The braking start is greedy braking
(:meth:`JerkIpoptHorizonOracle.braking_command`: the nominal braking command moved at most
``J dt`` per step), which meets the jerk rows, unlike the nominal start (its measured
effect: ``docs/results.md``, "Oracle settings").
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca

from verify.models.jerk_limited.horizon import JerkHorizonMixin, horizon_tolerance, jerk_residuals
from verify.models.jerk_limited.keys import jerk_step
from verify.oracles.base import Tolerance
from verify.oracles.ipopt import COMPL_INF_TOL, IPOPT_OPTIONS, IpoptHorizonOracle

#: Ipopt position residual of the jerk programs [rad] (module docstring).
JERK_CONSTR_VIOL_TOL = 1e-12
#: The nominal settings with that constraint violation tolerance.
JERK_IPOPT_OPTIONS = {**IPOPT_OPTIONS, "constr_viol_tol": JERK_CONSTR_VIOL_TOL}


class JerkIpoptHorizonOracle(JerkHorizonMixin, IpoptHorizonOracle):
    """Jerk-limited truncated problem by Ipopt (see the module docstring)."""

    name = "jerk_ipopt"
    DEFAULT_OPTIONS = JERK_IPOPT_OPTIONS

    def extra_rows(self, a, q, dq, variant: str) -> list[tuple[Any, float, float]]:
        step = jerk_step(self.params)
        rows = [(ca.vertcat(jerk_residuals(a)), -step, step)] if self.n_steps > 1 else []
        if variant == "inner":
            rows.append((a[self.n_steps - 1], -step, step))
        return rows

    def tolerance(self) -> Tolerance:
        return horizon_tolerance(
            self.params,
            JERK_CONSTR_VIOL_TOL,
            1e-6,
            COMPL_INF_TOL,
            "Ipopt at an unscaled constraint violation of 1e-12 rad and complementarity "
            "1e-10 (the objective error of an active bound of a_0, added)",
        )

    def braking_command(self, dq: float, previous: float) -> float:
        """The nominal braking command, moved at most ``J dt`` from the previous one (from
        the frame's ``a_prev`` at step 0): greedy braking, feasible for the jerk rows."""
        target = super().braking_command(dq, previous)
        last = self._frame_ddq_prev if math.isnan(previous) else previous
        step = jerk_step(self.params)
        return min(max(target, last - step), last + step)
