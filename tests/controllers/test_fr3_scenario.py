"""Tests of the FR3 scenario on short runs: the envelope bounds keep every limit and the
envelope, the constant-limit bounds leave the envelope, the errors named, the artifact."""

import numpy as np
import pytest

from controllers.franka_limits import FR3_ENVELOPE
from controllers.jerk.admitted import sample_states
from controllers.scenarios import fr3
from controllers.scenarios.joint_space_jerk import JerkScenario, limits_run, random_run
from verify.artifacts.scenarios import FR3Results

pytestmark = pytest.mark.slow

TOLERANCE = 1e-9
STEPS = 400
CONSTANT = "jerk_viability_constant_velocity"


@pytest.fixture(scope="module")
def measured():
    base = fr3.fr3_scenario(quick=True)
    runs = (limits_run(base.limits, STEPS), random_run(base.limits, STEPS, base.dt, seed=3))
    scenario = JerkScenario(
        base.limits, base.dt, base.kp, base.kd, runs, ("jerk_viability", CONSTANT)
    )
    states = sample_states(scenario.limits, scenario.dt, 50, 0)
    arrays: dict = {}
    return {m: fr3.evaluate(scenario, m, states, arrays) for m in scenario.methods}, arrays


def test_the_envelope_bounds_keep_every_limit_and_the_envelope(measured):
    metrics = measured[0]["jerk_viability"]
    for run in metrics.runs.values():
        assert run.max_position_violation <= TOLERANCE
        assert run.max_acceleration_violation <= TOLERANCE
        assert run.max_jerk_violation <= TOLERANCE
    assert metrics.envelope.max_envelope_violation <= TOLERANCE
    assert metrics.envelope.steps_outside_envelope == 0
    assert metrics.unsafe_commands == 0
    assert metrics.franka_errors == []


def test_the_constant_limit_bounds_leave_the_envelope_and_would_abort(measured):
    metrics = measured[0][CONSTANT]
    # the constant limits are kept (the bounds' own model) ...
    assert metrics.max_position_violation <= TOLERANCE
    assert metrics.max_velocity_violation <= TOLERANCE
    # ... but joint 2 (the steepest envelope, decel 2.585) passes it by tenths of rad/s
    assert metrics.envelope.per_joint_envelope_violation[1] > 0.3
    assert metrics.envelope.steps_outside_envelope > 100
    assert metrics.franka_errors == [fr3.FRANKA_ERRORS["max_envelope_violation"]]


def test_the_stored_trajectories_stay_inside_the_envelope_for_the_envelope_bounds(measured):
    _, arrays = measured
    q, dq = arrays["limits/jerk_viability/q"][1:], arrays["limits/jerk_viability/dq"][1:]
    # libfranka's formula with the published numbers, independent of core.envelope
    e = FR3_ENVELOPE
    q_upper, q_lower = np.array(e.q_upper), np.array(e.q_lower)
    v_max, offset, decel = np.array(e.v_max), np.array(e.offset), np.array(e.decel)
    upper = np.minimum(v_max, np.maximum(0.0, -offset + np.sqrt(2 * decel * (q_upper - q))))
    lower = np.maximum(-v_max, np.minimum(0.0, offset - np.sqrt(2 * decel * (q - q_lower))))
    assert np.all(q < q_upper) and np.all(q > q_lower)
    assert np.all(dq <= upper - e.margin + TOLERANCE)
    assert np.all(dq >= lower + e.margin - TOLERANCE)


def test_the_artifact_holds_the_envelope_errors_and_trajectories():
    output = fr3.run(quick=True)
    summary = output.summary
    results = FR3Results.from_json({"schema_version": FR3Results.SCHEMA_VERSION, **summary})
    assert list(results.methods) == list(fr3.METHODS)
    assert results.ok
    assert set(results.velocity_envelope) == {
        "v_max",
        "offset",
        "decel",
        "q_upper",
        "q_lower",
        "margin",
    }
    assert results.franka_errors == fr3.FRANKA_ERRORS
    assert results.violation_tolerance == fr3.VIOLATION_TOLERANCE
    klimits = results.completed("klimits")
    assert klimits is not None and klimits.linear_plant is not None
    limit_rate = results.completed("franka_limit_rate")
    assert limit_rate is not None and limit_rate.reference != "as given"
    for key in ("envelope/q", "envelope/upper", "envelope/lower", "limits/ruckig/dq"):
        assert output.arrays[key].shape[1] == 7, key
    written = results.to_json()
    assert {"velocity_envelope", "franka_errors", "violation_tolerance"} <= set(written)
    entry = written["methods"]["jerk_viability"]
    assert {"envelope", "franka_errors", "linear_plant", "reference"} <= set(entry)
