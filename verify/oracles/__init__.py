"""Numerical oracles for problem (4) and (12); see :mod:`verify.oracles.base`.

An oracle name is a method (``ipopt``, ``socp``, ``dense``), not a model: each bounds model
(:data:`verify.models.MODELS`) maps the names to its own variant (``"module:Class"``,
:attr:`verify.models.base.BoundsModel.oracles`), so ``--oracles ipopt,socp,dense`` checks
every set with the three methods, and the certificate reports each method once over all
sets. :func:`build_oracle` imports the class on first use, so that ``import verify.oracles``
does not load CasADi or cvxpy.

A name the set's model does not map does not apply to that set (:func:`not_applicable`,
with the model's reason): a campaign runs the others on it and its certificate lists the
missing one with the reason.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import TYPE_CHECKING

from verify.oracles.base import INFEASIBLE, METHODS, OK, Oracle, OracleResult, Tolerance
from verify.sets.definition import ParameterSet

if TYPE_CHECKING:
    from verify.models.base import BoundsModel

#: The oracle names (methods) a campaign may ask for, each with its nominal variant.
ORACLES = METHODS
#: The oracles that solve the truncated problem (4) (subclasses of
#: :class:`verify.oracles.horizon_oracle.HorizonOracle`): they take the horizon ``n_steps`` and
#: return inner and outer values.
HORIZON_ORACLES = ("ipopt", "socp")
#: Name of the horizon-length argument of the horizon oracles.
HORIZON_OPTION = "n_steps"
#: Each horizon oracle's twin: the other back end of the same program (the same truncated
#: (4), written once per model: :mod:`verify.oracles.horizon_problem`,
#: :mod:`verify.models.robust.horizon`, ...), solved by another solver. Where one fails to
#: answer at a state, the twin's answer at the same state is an answer of the same program
#: (:mod:`verify.certificate.rules`).
HORIZON_TWINS = {"ipopt": "socp", "socp": "ipopt"}


def _reason(name: str, model: BoundsModel) -> str:
    return model.not_applicable.get(name, f"no variant for {model.name} sets")


def not_applicable(name: str, params: ParameterSet) -> str | None:
    """Why the oracle ``name`` does not apply to ``params`` (one line), ``None`` when it
    does: it applies when the set's model maps it.

    A name no model knows (a test double built by a campaign's own factory) is not refused
    here (``None``); :func:`oracle_class` refuses it."""
    model = params.model
    if name not in ORACLES or name in model.oracles:
        return None
    return _reason(name, model)


def split_applicable(
    names: Sequence[str], params: ParameterSet
) -> tuple[list[str], dict[str, str]]:
    """``names`` split into those that apply to ``params`` (in order) and those that do not,
    each with its reason (:func:`not_applicable`)."""
    reasons = {name: not_applicable(name, params) for name in names}
    skipped = {name: why for name, why in reasons.items() if why is not None}
    return [name for name in names if name not in skipped], skipped


def oracle_class(name: str, model: str | BoundsModel = "nominal") -> type[Oracle]:
    """The class of the model's variant of the oracle ``name`` (``model``: a name of
    :data:`verify.models.MODELS` or the model); an unknown name raises ``KeyError`` listing
    the known, a name the model has no variant of ``KeyError`` saying why."""
    if name not in ORACLES:
        raise KeyError(f"unknown oracle {name!r}; known: {sorted(ORACLES)}")
    found = model if not isinstance(model, str) else _registered(model)
    if name not in found.oracles:
        raise KeyError(
            f"oracle {name!r} does not apply to {found.name} sets: {_reason(name, found)}"
        )
    module, cls = found.oracles[name].split(":")
    return getattr(importlib.import_module(module), cls)


def _registered(name: str) -> BoundsModel:
    """The registered model ``name`` (:data:`verify.models.MODELS`)."""
    from verify.models import MODELS

    return MODELS[name]


def build_oracle(name: str, params: ParameterSet, **options) -> Oracle:
    """The oracle ``name`` of the set's model for one parameter set; ``options`` go to its
    constructor."""
    return oracle_class(name, params.model)(params, **options)


__all__ = [
    "HORIZON_OPTION",
    "HORIZON_ORACLES",
    "HORIZON_TWINS",
    "INFEASIBLE",
    "OK",
    "ORACLES",
    "Oracle",
    "OracleResult",
    "Tolerance",
    "build_oracle",
    "not_applicable",
    "oracle_class",
    "split_applicable",
]
