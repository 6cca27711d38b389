"""Settle horizon oracle: the truncated settling problem by Ipopt through CasADi.

The programs of :class:`~verify.oracles.ipopt.IpoptHorizonOracle` (same frame, certificates,
settings, attempts and tolerance): the settling programs *toward* and *away*
(:mod:`verify.models.settle.horizon`) are its inner ``nlpsol`` with the velocity variables
``dq_1 .. dq_N`` bounded to one sign, variable bounds that Ipopt meets exactly
(``bound_relax_factor`` 0), so no new solver is compiled and the tolerance argument is
unchanged. The jerk variant adds the jerk rows of :mod:`verify.models.jerk_limited.ipopt`.
"""

from __future__ import annotations

import numpy as np

from verify.models.jerk_limited.horizon import JERK_STATE_NAMES
from verify.models.jerk_limited.ipopt import JerkIpoptHorizonOracle
from verify.models.settle.horizon import DIRECTIONS, SettleHorizonMixin
from verify.oracles.ipopt import IpoptHorizonOracle


class SettleIpoptMixin(SettleHorizonMixin):
    """The settling programs on an Ipopt horizon oracle (put first among the bases)."""

    n_steps: int
    _solvers: dict

    def build(self) -> None:
        super().build()  # type: ignore[misc]
        n = self.n_steps
        velocities = slice(2 * n, 3 * n)  # x = (a, q, dq, z_upper, z_lower)
        for (variant, index), (solver, bounds) in list(self._solvers.items()):
            if variant != "inner":
                continue
            for direction, (low, high) in DIRECTIONS.items():
                signed = {key: value.copy() for key, value in bounds.items()}
                signed["lbx"][velocities] = np.maximum(signed["lbx"][velocities], low)
                signed["ubx"][velocities] = np.minimum(signed["ubx"][velocities], high)
                self._solvers[direction, index] = (solver, signed)


class SettleIpoptHorizonOracle(SettleIpoptMixin, IpoptHorizonOracle):
    """The truncated settling problem by Ipopt (see the module docstring)."""

    name = "settle_ipopt"


class SettleJerkIpoptHorizonOracle(SettleIpoptMixin, JerkIpoptHorizonOracle):
    """The jerk-limited truncated settling problem by Ipopt (inner: at rest with
    ``|a_{N-1}| <= J dt``, velocities of one sign)."""

    name = "settle_jerk_ipopt"
    state_names = JERK_STATE_NAMES
