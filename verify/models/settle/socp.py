"""Settle horizon oracle: the truncated settling problem as an SOCP (Clarabel).

The DPP problems of :class:`~verify.oracles.socp.SocpHorizonOracle` (same frame, cones,
retries and tolerance): the settling programs *toward* and *away*
(:mod:`verify.models.settle.horizon`) are its inner problems with the linear constraints
``dq_k >= 0`` (``<= 0``) on the velocities ``dq_1 .. dq_N``, so they stay DPP. The jerk
variant adds the jerk rows of :mod:`verify.models.jerk_limited.socp`.
"""

from __future__ import annotations

import itertools

import cvxpy as cp

from verify.models.jerk_limited.horizon import JERK_STATE_NAMES
from verify.models.jerk_limited.socp import JerkSocpHorizonOracle
from verify.models.settle.horizon import DIRECTIONS, SettleHorizonMixin
from verify.oracles.socp import SENSES, SocpHorizonOracle


class SettleSocpMixin(SettleHorizonMixin):
    """The settling programs on an SOCP horizon oracle (put first among the bases)."""

    _problems: dict

    def build(self) -> None:
        super().build()  # type: ignore[misc]
        for direction, sense in itertools.product(DIRECTIONS, SENSES):
            inner = self._build("inner", SENSES[sense])  # type: ignore[attr-defined]
            dq = next(v for v in inner.variables() if v.name() == "dq")
            signed = dq >= 0 if direction == "toward" else dq <= 0
            problem = cp.Problem(inner.objective, [*inner.constraints, signed])
            assert problem.is_dcp(dpp=True), "the settling problem must be DPP"  # type: ignore[call-arg]
            self._problems[direction, sense] = problem


class SettleSocpHorizonOracle(SettleSocpMixin, SocpHorizonOracle):
    """The truncated settling problem by Clarabel (see the module docstring)."""

    name = "settle_socp"


class SettleJerkSocpHorizonOracle(SettleSocpMixin, JerkSocpHorizonOracle):
    """The jerk-limited truncated settling problem by Clarabel."""

    name = "settle_jerk_socp"
    state_names = JERK_STATE_NAMES
