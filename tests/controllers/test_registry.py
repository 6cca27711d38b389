"""Tests of controllers.registry: the one parser of method names and the table of families."""

import re

import numpy as np
import pytest

from controllers.jerk.providers import JerkMethod
from controllers.panda import panda_limits
from controllers.registry import (
    FAMILIES,
    JERK_STATE,
    JOINT_STATE,
    bounds_provider,
    families,
    jerk_method,
    parse_method,
    takes_error_model,
)
from controllers.scenarios import (
    fr3,
    joint_space,
    joint_space_errors,
    joint_space_jerk,
    task_space,
)
from core import JointLimits

LIMITS = JointLimits([-2.0, -1.0], [2.0, 1.5], [2.0, 1.0], [12.0, 8.0])
DT = 0.01
JERK_LIMITS = panda_limits()
JERK_DT = 1e-3

#: Every method name a scenario runs, with the state its controller is at.
SCENARIO_NAMES = sorted(
    {
        *((name, JOINT_STATE) for name in joint_space.METHODS),
        *((name, JOINT_STATE) for name in joint_space_errors.ERROR_METHODS),
        *((name, JOINT_STATE) for name in task_space.METHODS),
        *((name, JOINT_STATE) for name in task_space.ACCELERATION_HOLD_METHODS),
        *((name, JERK_STATE) for name in joint_space_jerk.METHODS),
        *((name, JERK_STATE) for name in joint_space_jerk.FIG4_METHODS),
        *((name, JERK_STATE) for name in fr3.METHODS),
    }
)


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("naive", ("naive", 1)),
        ("naive_x20", ("naive", 20)),
        ("viability_x5", ("viability", 5)),
        ("viability_settle", ("viability_settle", 1)),
        ("viability_settle_x2", ("viability_settle", 2)),
        ("braking", ("braking", 1)),
        ("braking_x3", ("braking", 3)),
        ("robust_viability_x2", ("robust_viability", 2)),
        ("viability_jerk_clip", ("viability_jerk_clip", 1)),
        ("viability_x5_jerk_clip", ("viability_jerk_clip", 5)),
        ("viability_jerk_clip_x2", ("viability_jerk_clip", 2)),
        ("jerk_viability_x2", ("jerk_viability", 2)),
        ("jerk_viability_settle", ("jerk_viability_settle", 1)),
        ("ruckig_x1", ("ruckig", 1)),
        ("naive_x01", ("naive", 1)),
    ],
)
def test_parse_method_splits_family_and_multiple(name, expected):
    assert parse_method(name) == expected


@pytest.mark.parametrize(
    "name",
    [
        "",
        "foo",
        "naive_x0",
        "naive_x",
        "naive_2",
        "Naive",
        "viability_x-2",
        "x20",
        None,
        "viability_x2_settle",
        "naive_x2_jerk_clip",
        "ruckig_x2",
        "jerk_viability_settle_x2",
        "viability_x0_jerk_clip",
        "robust_x2",
    ],
)
def test_parse_method_rejects_bad_names(name):
    with pytest.raises(ValueError, match=re.escape(repr(name))):
        parse_method(name)


@pytest.mark.parametrize(("name", "state"), SCENARIO_NAMES)
def test_every_name_of_the_scenarios_builds_its_provider_with_its_time_step(name, state):
    multiple = int(re.search(r"_x([0-9]+)", name)[1]) if "_x" in name else 1
    if state == JOINT_STATE:
        provider = bounds_provider(name, LIMITS, DT)
        assert (provider.name, provider.dt) == (name, pytest.approx(multiple * DT))
        lb, ub = provider(np.zeros(2), np.zeros(2))
        assert np.all(lb <= 0.0) and np.all(ub >= 0.0)  # at rest inside: stopping is allowed
    else:
        method = jerk_method(name, JERK_LIMITS, JERK_DT)
        assert isinstance(method, JerkMethod)
        assert (method.name, method.bounds_dt) == (name, pytest.approx(multiple * JERK_DT))


def test_the_robust_methods_of_the_scenarios_take_an_error_model_and_no_other():
    names = {name for name, _ in SCENARIO_NAMES}
    robust = {name for name in names if takes_error_model(name)}
    assert robust == {"robust_viability", "robust_viability_x2"}


@pytest.mark.parametrize(
    ("build", "state"),
    [
        (lambda name: bounds_provider(name, LIMITS, DT), JOINT_STATE),
        (lambda name: jerk_method(name, JERK_LIMITS, JERK_DT), JERK_STATE),
    ],
)
@pytest.mark.parametrize("name", ["magic", "magic_x2", "viability_x2_magic"])
def test_an_unknown_name_is_refused_listing_the_known_families(build, state, name):
    with pytest.raises(ValueError, match=re.escape(repr(name))) as caught:
        build(name)
    message = str(caught.value)
    assert all(re.search(rf"\b{family}\b", message) for family in families(state)), message


def test_a_family_of_the_other_state_is_refused_naming_the_state():
    with pytest.raises(ValueError, match=r"\(q, dq\)") as caught:
        bounds_provider("jerk_viability", LIMITS, DT)
    assert "naive" in str(caught.value) and "ruckig" not in str(caught.value)
    with pytest.raises(ValueError, match=r"\(q, dq, ddq_prev\)") as caught:
        jerk_method("naive", JERK_LIMITS, JERK_DT)
    assert "ruckig" in str(caught.value) and "braking" not in str(caught.value)


def test_every_family_has_a_provider_at_a_known_state_and_a_suffix_it_ends_with():
    for name, family in FAMILIES.items():
        assert family.name == name and family.providers
        assert set(family.providers) <= {JOINT_STATE, JERK_STATE}
        assert all(callable(factory) for factory in family.providers.values())
        assert name.endswith(family.suffix)
    assert set(families(JOINT_STATE)) | set(families(JERK_STATE)) == set(FAMILIES)
