"""The settling models: the settling bounds (``settle = True``), the commands from which the
joint can still come to rest inside its limits with a stop that ends at rest at a sample
without reversing (``docs/settling_oracles.md``).

Settling is a model of its own per base model, not an option: :class:`SettleModel` is the
nominal model with ``core.acc_bounds(..., settle=True)`` and the settle oracles,
:class:`JerkSettleModel` the jerk-limited one with ``core.jerk_acc_bounds(..., settle=True)``.
Each reads its states, sampler, horizon and condition from its base model; both name the
exact interval their bounds lie in (:meth:`exact_interval`, checked by
:mod:`verify.certificate.settle_check`).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import ClassVar

import numpy as np

import core
from verify.models.base import EndpointChecks
from verify.models.jerk_limited.keys import has_jerk, jerk_limits
from verify.models.jerk_limited.model import JerkModel
from verify.models.nominal.kernel import NominalKernel
from verify.models.nominal.model import NominalModel
from verify.models.settle import endpoint
from verify.models.settle.keys import SETTLE_KEY, settles
from verify.sets.definition import ParameterKey, ParameterSet


def _beyond(params: ParameterSet, state, e, mirrored: bool = False) -> str | None:
    q, dq = state
    return endpoint.beyond_upper_end(params, q, dq, e, mirrored=mirrored)


def _admissible(params: ParameterSet, state, e) -> str | None:
    q, dq = state
    return endpoint.admissible(params, q, dq, e)


class SettleKernel(NominalKernel):
    """``Vc``, as for the nominal sets, and the settling bounds."""

    def bounds_with_info(self, q, dq, params: ParameterSet) -> core.AccBounds:
        """``core.acc_bounds_with_info(..., settle=True)`` (the ``VIABILITY`` row the
        settling bound)."""
        return core.acc_bounds_with_info(q, dq, params.limits, params.dt, settle=True)


class SettleModel(NominalModel):
    """The settling bounds of the nominal model (a set with ``settle = true``)."""

    name = "settle"
    settling = True
    parameter_keys: ClassVar[tuple[ParameterKey, ...]] = (SETTLE_KEY,)
    kernel: ClassVar[NominalKernel] = SettleKernel()
    oracles: ClassVar[Mapping[str, str]] = {
        "ipopt": "verify.models.settle.ipopt:SettleIpoptHorizonOracle",
        "socp": "verify.models.settle.socp:SettleSocpHorizonOracle",
        "dense": "verify.models.settle.dense:SettleDenseTimeOracle",
    }
    definition: ClassVar[tuple[str, str] | None] = (
        "settle_sets",
        "sets with settle = true: closed form the settling bounds "
        "core.acc_bounds(..., settle=True) (jerk: core.jerk_acc_bounds(..., settle=True)), the "
        "settle variant of each oracle (a stop at rest at a sample without reversing), viable = "
        "Vc as for the nominal sets, and settle_check: every end proven exactly within its "
        "margin and the interval inside the exact one (verify.certificate.settle_check)",
    )

    def applies(self, params: ParameterSet) -> bool:
        return settles(params) and not has_jerk(params)

    def endpoint_checks(self) -> EndpointChecks | None:
        """The exact checks of the settling problem (:mod:`verify.models.settle.endpoint`)."""
        return EndpointChecks(_beyond, _admissible)

    def exact_interval(self, params: ParameterSet, values: Mapping[str, np.ndarray]):
        """Algorithm 3 (``settle=False``) at the states."""
        q, dq = (np.asarray(values[n], dtype=float)[:, None] for n in self.state_names)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", core.ConditionWarning)
            return core.acc_bounds(q, dq, params.limits, params.dt)


class JerkSettleModel(JerkModel):
    """The settling bounds of the jerk-limited model (``jerk_max`` and ``settle = true``).

    No dense oracle: greedy braking (:mod:`verify.models.jerk_limited.greedy`) bounds problem (4),
    not the settling problem, and no sampled one-step problem of a jerk settling set is
    written; no exact endpoint checks either, so its ends are judged by the oracles only.
    """

    name = "jerk settle"
    settling = True
    parameter_keys: ClassVar[tuple[ParameterKey, ...]] = (*JerkModel.parameter_keys, SETTLE_KEY)
    oracles: ClassVar[Mapping[str, str]] = {
        "ipopt": "verify.models.settle.ipopt:SettleJerkIpoptHorizonOracle",
        "socp": "verify.models.settle.socp:SettleJerkSocpHorizonOracle",
    }
    not_applicable: ClassVar[Mapping[str, str]] = {
        "dense": "no sampled problem of the jerk settling set (greedy braking bounds "
        "problem (4), not the settling problem)",
    }
    definition: ClassVar[tuple[str, str] | None] = None

    def applies(self, params: ParameterSet) -> bool:
        return settles(params) and has_jerk(params)

    def endpoint_checks(self) -> EndpointChecks | None:
        return None

    def exact_interval(self, params: ParameterSet, values: Mapping[str, np.ndarray]):
        """The jerk-limited bounds (``settle=False``) at the states."""
        q, dq, a = (np.asarray(values[n], dtype=float)[:, None] for n in self.state_names)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", core.ConditionWarning)
            return core.jerk_acc_bounds(q, dq, a, jerk_limits(params), params.dt)
