"""Numerical oracles for problem (4) and (12); see :mod:`verify.oracles.base`.

:data:`ORACLES` maps each oracle's name to ``"module:Class"``; :func:`build_oracle` imports
the module on first use, so that ``import verify.oracles`` does not load CasADi or cvxpy.
"""

from __future__ import annotations

import importlib

from verify.oracles.base import INFEASIBLE, OK, Oracle, OracleResult, Tolerance
from verify.parameters import ParameterSet

#: Oracle name -> ``"module:Class"`` (imported lazily by :func:`build_oracle`).
ORACLES = {
    "ipopt": "verify.oracles.ipopt:IpoptHorizonOracle",
    "socp": "verify.oracles.socp:SocpHorizonOracle",
    "dense": "verify.oracles.dense_time:DenseTimeOracle",
}
#: The oracles that solve the truncated problem (4) (subclasses of
#: :class:`verify.oracles.horizon_base.HorizonOracle`): they take the horizon ``n_steps`` and
#: return inner and outer values.
HORIZON_ORACLES = ("ipopt", "socp")


def oracle_class(name: str) -> type[Oracle]:
    """The class registered as ``name``; unknown names raise ``KeyError`` listing the known."""
    try:
        module, cls = ORACLES[name].split(":")
    except KeyError:
        raise KeyError(f"unknown oracle {name!r}; known: {sorted(ORACLES)}") from None
    return getattr(importlib.import_module(module), cls)


def build_oracle(name: str, params: ParameterSet, **options) -> Oracle:
    """The oracle ``name`` for one parameter set; ``options`` go to its constructor."""
    return oracle_class(name)(params, **options)


__all__ = [
    "HORIZON_ORACLES",
    "INFEASIBLE",
    "OK",
    "ORACLES",
    "Oracle",
    "OracleResult",
    "Tolerance",
    "build_oracle",
    "oracle_class",
]
