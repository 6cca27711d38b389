"""Jerk horizon oracle: the jerk-limited truncated problem by Ipopt through CasADi.

The program of :class:`~verify.oracles.ipopt.IpoptHorizonOracle` (same frame, certificates,
settings, attempts and tolerance argument) with the rows of
:mod:`verify.oracles.jerk_horizon`: ``|a_k - a_{k-1}| <= J dt`` for the steps ``k >= 1`` and,
in the inner variant, ``|a_{N-1}| <= J dt`` (with ``dq_N = 0``: at rest, ``a_N = 0``
admissible). Linear rows in rad/s^2, met to Ipopt's constraint violation; the jerk window of
``a_0`` is part of its variable bounds. The braking start is the nominal one (it breaks the
jerk rows; Ipopt starts from it all the same and, failing that, from the neutral point).
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from verify.oracles.ipopt import IpoptHorizonOracle
from verify.oracles.jerk_horizon import JerkHorizonMixin, jerk_residuals


class JerkIpoptHorizonOracle(JerkHorizonMixin, IpoptHorizonOracle):
    """Jerk-limited truncated problem by Ipopt (see the module docstring)."""

    name = "jerk_ipopt"

    def extra_rows(self, a, variant: str) -> list[tuple[Any, float, float]]:
        step = self.params.jerk_step
        rows = [(ca.vertcat(jerk_residuals(a)), -step, step)] if self.n_steps > 1 else []
        if variant == "inner":
            rows.append((a[self.n_steps - 1], -step, step))
        return rows
