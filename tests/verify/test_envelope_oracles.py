"""The envelope oracles (verify.models.envelope) against the independent greedy reference and
core's bounds with the envelope, on FR3 states; the sandwich's bracket; the config keys."""

import dataclasses

import numpy as np
import pytest

import core
from tests.verify import certificate_rows
from verify.certificate.rules import in_bracket
from verify.models.envelope.greedy import EnvelopeGreedyOracle, envelope_joint
from verify.models.envelope.ipopt import EnvelopeIpoptHorizonOracle
from verify.models.envelope.keys import envelope_limits
from verify.models.envelope.sets import envelope_parameter_sets
from verify.models.envelope.socp import EnvelopeSocpHorizonOracle
from verify.models.jerk_limited.envelope_greedy import greedy_envelope_interval
from verify.sets.config_file import load_parameter_sets, parameter_sets_to_toml
from verify.sets.definition import ConfigError, ParameterSet

pytestmark = pytest.mark.slow

SETS = {p.name: p for p in envelope_parameter_sets()}
#: FR3 joint 2 states: riding the envelope away from the layer, toward the lower limit,
#: inside the layer moving away, and on the envelope 0.05 rad from the limit too fast.
STATES = [
    (1.73732, 0.3297, -8.372),
    (-1.77100, -0.1194, -0.977),
    (1.77899, 0.0372, 2.820),
    (-1.07347, 0.4719, -8.521),
    (1.74, 0.5, 0.0),
]
LAYER_STATE = (-1.78547, -0.0012, -0.615)


def _core(params, states):
    q, dq, a = (np.array([[s[i]] for s in states]) for i in range(3))
    info = core.jerk_acc_bounds_with_info(q, dq, a, envelope_limits(params), params.dt)
    return info.lb[:, 0], info.ub[:, 0], info.repaired[:, 0]


def test_greedy_oracle_matches_the_reference_and_core():
    params = SETS["fr3_joint2_envelope"]
    tol = 1e-6 * 2.0 * params.ddq_max
    oracle = EnvelopeGreedyOracle(params)
    q, dq, a = (np.array([s[i] for s in [*STATES, LAYER_STATE]]) for i in range(3))
    lower, upper, saveable = greedy_envelope_interval(
        q, dq, a, envelope_joint(params, q.size), params.dt
    )
    lb, ub, repaired = _core(params, [*STATES, LAYER_STATE])
    assert not saveable[-2] and repaired[-2], "too fast on the envelope: unsaveable"
    for i, state in enumerate([*STATES, LAYER_STATE]):
        result = oracle.solve(*state)
        assert result.ok == bool(saveable[i]) == (not repaired[i])
        if result.ok:
            assert abs(result.lb - lower[i]) <= tol and abs(result.ub - upper[i]) <= tol
            assert abs(result.lb - lb[i]) <= tol and abs(result.ub - ub[i]) <= tol


def test_socp_inner_equals_core():
    params = SETS["fr3_joint2_envelope"]
    tol = 1e-6 * 2.0 * params.ddq_max
    oracle = EnvelopeSocpHorizonOracle(params)
    lb, ub, repaired = _core(params, STATES)
    compared = 0
    for i, state in enumerate(STATES):
        result = oracle.solve(*state)
        if repaired[i]:
            assert result.status == "infeasible"
            continue
        if "optimal_inaccurate" in result.status:  # a solver failure: the twin answers it
            continue
        assert result.ok, result.status
        compared += 1
        assert abs(result.lb - lb[i]) <= tol and abs(result.ub - ub[i]) <= tol
        # the relaxation differs from the restriction on rooms below the tangent point
        # r_t = 4 h (0.031 rad) only: from twice that, the sandwich closes
        room = min(params.q_max - state[0], state[0] - params.q_min)
        if room > 0.062:
            assert (
                abs(result.lb_outer - result.lb) <= tol and abs(result.ub_outer - result.ub) <= tol
            )
    assert compared >= 3


def test_ipopt_agrees_with_core_and_brackets_the_layer():
    params = SETS["fr3_joint2_envelope"]
    tol = 1e-6 * 2.0 * params.ddq_max
    oracle = EnvelopeIpoptHorizonOracle(params)
    states = [STATES[0], STATES[3], LAYER_STATE]
    lb, ub, _ = _core(params, states)
    for i, state in enumerate(states[:2]):
        result = oracle.solve(*state)
        assert result.ok, result.status
        assert abs(result.lb - lb[i]) <= tol and abs(result.ub - ub[i]) <= tol
    layer = oracle.solve(*LAYER_STATE)
    assert layer.status == "infeasible"
    assert layer.lb_outer - tol <= lb[2] and ub[2] <= layer.ub_outer + tol


def test_the_bracket_contains_the_bounds_in_the_layer():
    params = SETS["fr3_joint2_envelope"]
    result = EnvelopeSocpHorizonOracle(params).solve(*LAYER_STATE)
    lb, ub, repaired = _core(params, [LAYER_STATE])
    assert not repaired[0]
    # the restriction (branch only) cannot keep v <= branch inside the layer
    assert result.status == "infeasible"
    row = dataclasses.replace(
        certificate_rows.row(0, status="infeasible", cf=(float(lb[0]), float(ub[0]))),
        lb_outer=result.lb_outer,
        ub_outer=result.ub_outer,
    )
    assert result.lb_outer < lb[0] and ub[0] <= result.ub_outer + 1e-5
    assert in_bracket(row, 1e-5 * params.ddq_max)


def test_config_round_trip_and_refusals(tmp_path):
    path = tmp_path / "fr3.toml"
    path.write_text(parameter_sets_to_toml(list(SETS.values())))
    back = load_parameter_sets(path)
    assert back == list(SETS.values())
    entry = back[0].certificate_keys()
    assert entry["envelope_decel"] == 6.0 and entry["envelope_margin"] == 1e-3
    base = SETS["fr3_joint1_envelope"]
    with pytest.raises(ConfigError, match="needs"):
        base.replace(envelope_decel=None)
    with pytest.raises(ConfigError, match="jerk limit"):
        ParameterSet(
            "x",
            -1.0,
            1.0,
            2.0,
            10.0,
            0.001,
            **{k: v for k, v in base.options.items() if k.startswith("envelope_")},
        )
    with pytest.raises(ConfigError, match="decel"):
        base.replace(envelope_decel=-1.0)
