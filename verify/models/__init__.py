"""The bounds models a campaign certifies, each a plug-in (:class:`verify.models.base.BoundsModel`).

:data:`MODELS` is the registry: one line per model. A parameter set is of exactly one model
(:func:`model_of`); the campaign, the store, the certificate and the report reach the
model's sampler, closed form, oracles, horizon and condition only through it. Settling is a
model per base model (``settle``, ``jerk settle``: :mod:`verify.models.settle.model`).
``docs/adding_a_model.md`` says what a new model needs.
"""

from __future__ import annotations

from verify.models.base import BoundsModel, ClosedForm, EndpointChecks, StateShare
from verify.models.envelope.model import JerkEnvelopeModel
from verify.models.jerk_limited.model import JerkModel
from verify.models.nominal.model import NominalModel
from verify.models.robust.model import RobustModel
from verify.models.settle.model import JerkSettleModel, SettleModel
from verify.models.velocity.model import VelocityModel
from verify.sets.definition import ParameterKey, ParameterSet

#: Every registered model, by name, in the order the certificate and the report list them.
MODELS: dict[str, BoundsModel] = {
    m.name: m
    for m in (
        NominalModel(),
        RobustModel(),
        JerkModel(),
        SettleModel(),
        JerkSettleModel(),
        VelocityModel(),
        JerkEnvelopeModel(),
    )
}


#: Every key a registered model declares, by name, in the order of :data:`MODELS` (the order
#: of a set's :meth:`~verify.sets.definition.ParameterSet.to_dict` and certificate entry).
KEYS: dict[str, ParameterKey] = {
    key.name: key for model in MODELS.values() for key in model.parameter_keys
}


def parameter_keys() -> dict[str, ParameterKey]:
    """:data:`KEYS`: the optional ``[[parameter_sets]]`` keys of the registered models."""
    return KEYS


def model_of(params: ParameterSet) -> BoundsModel:
    """The one registered model that applies to ``params``.

    Raises:
        ValueError: no model, or more than one, applies (a registry error).
    """
    found = [m for m in MODELS.values() if m.applies(params)]
    if len(found) != 1:
        names = [m.name for m in found]
        raise ValueError(
            f"parameter set {params.name!r}: {len(found)} models apply to the keys "
            f"{sorted(params.options)}: {names}"
        )
    return found[0]


__all__ = [
    "KEYS",
    "MODELS",
    "BoundsModel",
    "ClosedForm",
    "EndpointChecks",
    "StateShare",
    "model_of",
    "parameter_keys",
]
