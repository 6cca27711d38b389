"""The bounds models a campaign certifies, each a plug-in (:class:`verify.models.base.BoundsModel`).

:data:`MODELS` is the registry: one line per model. A parameter set is of exactly one model
(:func:`model_of`); the campaign, the store, the certificate and the report reach the
model's sampler, closed form, oracles, horizon and condition only through it. Settling is a
model per base model (``settle``, ``jerk settle``: :mod:`verify.models.settle.model`).
``docs/adding_a_model.md`` says what a new model needs.
"""

from __future__ import annotations

from verify.models.base import BoundsModel, ClosedForm, EndpointChecks, StateShare
from verify.models.jerk_limited.model import JerkModel
from verify.models.nominal.model import NominalModel
from verify.models.robust.model import RobustModel
from verify.models.settle.model import JerkSettleModel, SettleModel
from verify.sets.definition import ParameterSet

#: Every registered model, by name, in the order the certificate and the report list them.
MODELS: dict[str, BoundsModel] = {
    m.name: m
    for m in (NominalModel(), RobustModel(), JerkModel(), SettleModel(), JerkSettleModel())
}


def model_of(params: ParameterSet) -> BoundsModel:
    """The one registered model that applies to ``params``.

    Raises:
        ValueError: no model, or more than one, applies (a registry error).
    """
    found = [m for m in MODELS.values() if m.applies(params)]
    if len(found) != 1:
        names = [m.name for m in found]
        raise ValueError(f"parameter set {params.name!r}: {len(found)} models apply: {names}")
    return found[0]


__all__ = ["MODELS", "BoundsModel", "ClosedForm", "EndpointChecks", "StateShare", "model_of"]
