"""Numerical oracles for problem (4) and (12); see :mod:`verify.oracles.base`.

:data:`ORACLES` maps each oracle's name to ``"module:Class"``; :func:`build_oracle` imports
the module on first use, so that ``import verify.oracles`` does not load CasADi or cvxpy.

An oracle name is a method (``ipopt``, ``socp``, ``dense``), not a model: for a robust
parameter set (:attr:`verify.parameter_set.ParameterSet.robust`) the same name builds the
robust variant of :data:`ROBUST_ORACLES` (the robust programs of
:mod:`verify.oracles.robust_horizon` and :mod:`verify.oracles.robust_dense`, which read the
set's errors), so ``--oracles ipopt,socp,dense`` checks every set, nominal or robust, with
the three methods, and the certificate reports each method once over all sets. A jerk set
(:attr:`verify.parameter_set.ParameterSet.jerk`) likewise builds the variants of
:data:`JERK_ORACLES`, whose ``solve`` takes the state ``(q, dq, ddq_prev)``. A settle set
(:attr:`verify.parameter_set.ParameterSet.settle`) builds those of :data:`SETTLE_ORACLES`
(jerk: :data:`JERK_SETTLE_ORACLES`), the programs of the settling problem
(``docs/settling_oracles.md``).

A name missing from the registry of a set's kind does not apply to that set
(:func:`not_applicable`, with the reason of :data:`NOT_APPLICABLE`): a campaign runs the
others on it and its certificate lists the missing one with the reason.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence

from verify.oracles.base import INFEASIBLE, OK, Oracle, OracleResult, Tolerance
from verify.parameter_set import ParameterSet

#: Oracle name -> ``"module:Class"`` (imported lazily by :func:`build_oracle`).
ORACLES = {
    "ipopt": "verify.oracles.ipopt:IpoptHorizonOracle",
    "socp": "verify.oracles.socp:SocpHorizonOracle",
    "dense": "verify.oracles.dense_time:DenseTimeOracle",
}
#: Oracle name -> the robust variant used on robust parameter sets.
ROBUST_ORACLES = {
    "ipopt": "verify.oracles.robust_ipopt:RobustIpoptHorizonOracle",
    "socp": "verify.oracles.robust_socp:RobustSocpHorizonOracle",
    "dense": "verify.oracles.robust_dense:RobustDenseTimeOracle",
}
#: Oracle name -> the jerk variant used on jerk sets (``docs/jerk_oracles.md``).
JERK_ORACLES = {
    "ipopt": "verify.oracles.jerk_ipopt:JerkIpoptHorizonOracle",
    "socp": "verify.oracles.jerk_socp:JerkSocpHorizonOracle",
    "dense": "verify.oracles.jerk_greedy:GreedyBrakingOracle",
}
#: Oracle name -> the settle variant used on settle sets (``docs/settling_oracles.md``).
SETTLE_ORACLES = {
    "ipopt": "verify.oracles.settle_ipopt:SettleIpoptHorizonOracle",
    "socp": "verify.oracles.settle_socp:SettleSocpHorizonOracle",
    "dense": "verify.oracles.settle_dense:SettleDenseTimeOracle",
}
#: Oracle name -> the variant used on jerk settle sets. No dense one: greedy braking
#: (:mod:`verify.oracles.jerk_greedy`) bounds problem (4), not the settling problem, and no
#: sampled one-step problem of a jerk settling set is written (``docs/settling_oracles.md``).
JERK_SETTLE_ORACLES = {
    "ipopt": "verify.oracles.settle_ipopt:SettleJerkIpoptHorizonOracle",
    "socp": "verify.oracles.settle_socp:SettleJerkSocpHorizonOracle",
}
#: Kind of parameter set -> its registry (:func:`set_kind`).
REGISTRIES = {
    "nominal": ORACLES,
    "robust": ROBUST_ORACLES,
    "jerk": JERK_ORACLES,
    "settle": SETTLE_ORACLES,
    "jerk settle": JERK_SETTLE_ORACLES,
}
#: Kind of set -> oracle name -> why the registry of that kind has no such oracle: the
#: one-line reason the certificate gives for a (set, oracle) pair it does not run.
NOT_APPLICABLE = {
    "jerk settle": {
        "dense": "no sampled problem of the jerk settling set (greedy braking bounds "
        "problem (4), not the settling problem)",
    },
}
#: The oracles that solve the truncated problem (4) (subclasses of
#: :class:`verify.oracles.horizon_oracle.HorizonOracle`): they take the horizon ``n_steps`` and
#: return inner and outer values.
HORIZON_ORACLES = ("ipopt", "socp")
#: Name of the horizon-length argument of the horizon oracles.
HORIZON_OPTION = "n_steps"
#: Each horizon oracle's twin: the other back end of the same program (the same truncated
#: (4), written once in :mod:`verify.oracles.horizon_problem` and
#: :mod:`verify.oracles.robust_horizon`),
#: solved by another solver. Where one fails to answer at a state, the twin's answer at the
#: same state is an answer of the same program (:mod:`verify.certificate.rules`).
HORIZON_TWINS = {"ipopt": "socp", "socp": "ipopt"}


def _kind(robust: bool, jerk: bool, settle: bool) -> str:
    if settle:
        return "jerk settle" if jerk else "settle"
    return "jerk" if jerk else "robust" if robust else "nominal"


def set_kind(params: ParameterSet) -> str:
    """The kind of ``params``, a key of :data:`REGISTRIES` (whose registry its oracles come
    from): ``jerk settle``, ``settle``, ``jerk``, ``robust`` or ``nominal``."""
    return _kind(params.robust, params.jerk, params.settle)


def _reason(name: str, kind: str) -> str:
    return NOT_APPLICABLE.get(kind, {}).get(name, f"no variant for {kind} sets")


def not_applicable(name: str, params: ParameterSet) -> str | None:
    """Why the oracle ``name`` does not apply to ``params`` (one line), ``None`` when it
    does: it applies when the registry of the set's kind (:data:`REGISTRIES`) has it.

    A name no registry knows (a test double built by a campaign's own factory) is not
    refused here (``None``); :func:`oracle_class` refuses it."""
    kind = set_kind(params)
    if name not in ORACLES or name in REGISTRIES[kind]:
        return None
    return _reason(name, kind)


def split_applicable(
    names: Sequence[str], params: ParameterSet
) -> tuple[list[str], dict[str, str]]:
    """``names`` split into those that apply to ``params`` (in order) and those that do not,
    each with its reason (:func:`not_applicable`)."""
    reasons = {name: not_applicable(name, params) for name in names}
    skipped = {name: why for name, why in reasons.items() if why is not None}
    return [name for name in names if name not in skipped], skipped


def oracle_class(
    name: str, robust: bool = False, jerk: bool = False, settle: bool = False
) -> type[Oracle]:
    """The class registered as ``name`` (its robust variant if ``robust``, its jerk variant
    if ``jerk``, its settle variant if ``settle``); unknown names raise ``KeyError`` listing
    the known, a name without a variant for the kind of set ``KeyError`` saying why."""
    if name not in ORACLES:
        raise KeyError(f"unknown oracle {name!r}; known: {sorted(ORACLES)}")
    kind = _kind(robust, jerk, settle)
    registry = REGISTRIES[kind]
    if name not in registry:
        raise KeyError(f"oracle {name!r} does not apply to {kind} sets: {_reason(name, kind)}")
    module, cls = registry[name].split(":")
    return getattr(importlib.import_module(module), cls)


def build_oracle(name: str, params: ParameterSet, **options) -> Oracle:
    """The oracle ``name`` for one parameter set (the robust variant for a robust set, the
    jerk variant for a jerk set, the settle variant for a settle set); ``options`` go to
    its constructor."""
    return oracle_class(name, params.robust, params.jerk, params.settle)(params, **options)


__all__ = [
    "HORIZON_OPTION",
    "HORIZON_ORACLES",
    "HORIZON_TWINS",
    "INFEASIBLE",
    "JERK_ORACLES",
    "JERK_SETTLE_ORACLES",
    "NOT_APPLICABLE",
    "OK",
    "ORACLES",
    "REGISTRIES",
    "ROBUST_ORACLES",
    "SETTLE_ORACLES",
    "Oracle",
    "OracleResult",
    "Tolerance",
    "build_oracle",
    "not_applicable",
    "oracle_class",
    "set_kind",
    "split_applicable",
]
