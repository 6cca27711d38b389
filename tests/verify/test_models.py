"""Every registered bounds model provides what the protocol names, and each built-in set is
of exactly the model its keys say (``docs/adding_a_model.md``)."""

from __future__ import annotations

import importlib
import inspect

import numpy as np
import pytest

from verify.models import MODELS, model_of
from verify.models.base import PROTOCOL, BoundsModel, ClosedForm, StateShare
from verify.oracles import HORIZON_ORACLES, ORACLES
from verify.sets.config_file import default_parameter_sets

SETS = default_parameter_sets()
#: One built-in set of each model (the first of the campaign's list).
EXAMPLES = {name: next((p for p in SETS if model_of(p).name == name), None) for name in MODELS}


def test_every_member_of_the_protocol_is_a_member_of_the_base_class():
    members = {n for n, _ in inspect.getmembers(BoundsModel)} | set(BoundsModel.__annotations__)
    assert set(PROTOCOL) <= members
    assert set(BoundsModel.__abstractmethods__) <= set(PROTOCOL)


@pytest.mark.parametrize("name", list(MODELS))
def test_a_registered_model_provides_the_protocol(name):
    model = MODELS[name]
    assert model.name == name
    for member in PROTOCOL:
        assert hasattr(model, member), member
    assert not inspect.isabstract(type(model))
    assert model.state_names[0] == "q" and model.state_names[1] in ("dq", "dq_prev")
    assert len(set(model.state_names)) == len(model.state_names)
    assert isinstance(model.share, StateShare) and model.horizon_factor >= 1
    # Each oracle of the model is a method the campaign knows, its class importable, and it
    # takes the model's state; each method it lacks has a one-line reason.
    assert set(model.oracles) <= set(ORACLES)
    for method, target in model.oracles.items():
        module, cls = target.split(":")
        oracle = getattr(importlib.import_module(module), cls)
        assert oracle.state_names == model.state_names, (method, target)
    for method in set(ORACLES) - set(model.oracles):
        assert "\n" not in model.not_applicable[method]


@pytest.mark.parametrize("name", list(MODELS))
def test_a_registered_model_samples_and_evaluates_its_built_in_set(name):
    params = EXAMPLES[name]
    assert params is not None, f"no built-in set of the model {name!r}"
    model = MODELS[name]
    sample = model.sample(params, 12, seed=1)
    assert tuple(sample.values) == model.state_names and len(sample) == 12
    cf = model.closed_form(params, sample.values)
    assert isinstance(cf, ClosedForm)
    for field in (cf.lb, cf.ub, cf.viable, cf.repaired, cf.margin):
        assert np.shape(field) == (12,)
    inside = cf.viable & ~cf.repaired
    assert np.all(cf.lb[inside] <= cf.ub[inside]) and np.isfinite(cf.margin).all()
    assert model.stopping_steps(params) >= 1 and isinstance(model.condition(params), bool)
    state = model.state_of(dict(zip(model.state_names, sample.state(0), strict=True)))
    assert state == sample.state(0)
    if model.settling:
        lb, ub = model.exact_interval(params, sample.values)
        assert lb.shape == ub.shape == (12, 1)
    else:
        assert model.exact_interval(params, sample.values) is None
    if any(o in HORIZON_ORACLES for o in model.oracles):
        assert model.horizon_scope(params) is None


def test_every_built_in_set_is_of_exactly_one_model():
    for params in SETS:
        found = [m.name for m in MODELS.values() if m.applies(params)]
        assert found == [params.model.name], params.name
