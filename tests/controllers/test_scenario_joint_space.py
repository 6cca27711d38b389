"""Tests of controllers.scenarios.joint_space: the Fig. 4 outcome of every method."""

import numpy as np
import pytest

from controllers.registry import bounds_provider
from controllers.scenarios import joint_space
from controllers.scenarios.joint_space import METHODS, JointSpaceScenario, fig4_scenario
from controllers.scenarios.metrics import (
    AccelerationErrorMetrics,
    JointSpaceMetrics,
    MethodError,
    methods_from_dict,
)
from controllers.simulation import AccelerationErrors
from core import ErrorBounds
from tests.controllers.summary_table import assert_printed, rows_of

pytestmark = pytest.mark.slow

VIOLATIONS = ("max_position_violation", "max_velocity_violation", "max_acceleration_violation")


@pytest.fixture(scope="module")
def output():
    return joint_space.run(quick=True)


@pytest.fixture(scope="module")
def quick_run(output):
    return None, output.summary


def test_run_returns_every_method_and_its_trajectory(output):
    summary, arrays = output.summary, output.arrays
    assert summary["ok"] is True
    assert set(summary["methods"]) == set(METHODS)
    typed = methods_from_dict(summary["methods"], JointSpaceMetrics)
    assert {type(m) for m in typed.values()} == {JointSpaceMetrics}  # every field, no other
    errors = methods_from_dict(summary["acceleration_errors"]["methods"], AccelerationErrorMetrics)
    assert {type(m) for m in errors.values()} == {AccelerationErrorMetrics}
    assert summary["parameters"]["dt"] == 0.01 and summary["parameters"]["kp"] == 1000.0
    n_steps = summary["parameters"]["n_steps"]
    assert arrays["naive/q"].shape == (n_steps + 1, 7)
    assert arrays["viability_x20/lb"].shape == (n_steps, 7)


def test_a_method_that_raises_is_recorded_as_its_error(monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(JointSpaceScenario, "simulate", boom)
    summary = joint_space.run(quick=True).summary
    assert summary["ok"] is False
    assert summary["methods"] == {name: {"error": "RuntimeError: boom"} for name in METHODS}
    errors = methods_from_dict(summary["acceleration_errors"]["methods"], AccelerationErrorMetrics)
    assert set(errors.values()) == {MethodError("RuntimeError: boom")}
    assert f"{'naive':<18}ERROR RuntimeError: boom" in joint_space.format_summary(summary)


@pytest.mark.parametrize("method", ["naive", "naive_x2", "naive_x5", "naive_x20", "braking"])
def test_heuristics_violate_the_position_limit(quick_run, method):
    metrics = quick_run[1]["methods"][method]
    assert metrics["max_position_violation"] > 0.0
    assert metrics["impact_velocity"] > 0.0


def test_larger_dt_lowers_the_naive_impact_velocity(quick_run):
    methods = quick_run[1]["methods"]
    impact = [methods[name]["impact_velocity"] for name in METHODS[:4]]
    dq_max = quick_run[1]["parameters"]["limits"]["dq_max"][0]
    assert impact == sorted(impact, reverse=True) and impact[-1] > 0.0 and impact[0] <= dq_max


@pytest.mark.parametrize("method", ["viability_x2", "viability_x5", "viability_x20"])
def test_viability_with_larger_dt_never_violates(quick_run, method):
    metrics = quick_run[1]["methods"][method]
    assert all(metrics[key] == 0.0 for key in VIOLATIONS)
    assert metrics["steps_with_violation"] == 0 and metrics["solver_failures"] == 0


def test_viability_with_the_control_dt_violates_by_at_most_one_ulp(quick_run):
    # Braking along the boundary of the viability kernel at -ddq_max, rounding of eq. (1)
    # pushes the state one ulp outside V; no acceleration then keeps the apex below q_max,
    # and it is one ulp above (a finding recorded in the report, not a controller bug).
    metrics = quick_run[1]["methods"]["viability"]
    assert metrics["max_velocity_violation"] == metrics["max_acceleration_violation"] == 0.0
    assert metrics["max_position_violation"] <= np.spacing(2.0)
    assert metrics["solver_failures"] == 0


def test_summary_table_rows_hold_each_methods_numbers(quick_run):
    summary = quick_run[1]
    lines = joint_space.format_summary(summary).splitlines()
    assert lines[1].split()[:3] == ["method", "max", "pos"]
    rows = rows_of(lines[2:], summary["methods"])
    for name, m in summary["methods"].items():
        position, velocity, impact, repaired, failures, median = rows[name]
        assert_printed(position, m["max_position_violation"])
        assert_printed(velocity, m["max_velocity_violation"])
        assert_printed(impact, m["impact_velocity"])
        assert int(repaired) == m["repaired_bounds"] and int(failures) == m["solver_failures"]
        assert_printed(median, m["step_time_median_ms"], abs_=5e-4)


def test_settling_rows_hold_each_methods_numbers(quick_run):
    summary = quick_run[1]
    lines = joint_space.format_summary(summary).splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("settling, first joint"))
    rows = rows_of(lines[start + 2 :], summary["methods"])
    for name, m in summary["methods"].items():
        settling = m["settling"]
        jumps, rms, rest, gap, relative = rows[name]
        assert int(jumps) == settling["acceleration_jumps"] == m["acceleration_jumps"]
        assert_printed(rms, settling["acceleration_rms_after_contact"])
        if settling["rest_time"] is None:
            assert rest == "never"
        else:
            assert_printed(rest, settling["rest_time"])
        assert_printed(gap, settling["rest_gap"])
        assert_printed(relative, settling["rest_gap_relative"])
    assert rows["viability"][2] == "never" and rows["viability_settle"][2] != "never"


@pytest.fixture(scope="module")
def fig4():
    return fig4_scenario(quick=True)


def configured(fig4, **changes):
    fields = {"limits": fig4.limits, "q0": fig4.q0, "q_ref": fig4.q_ref, **changes}
    return JointSpaceScenario(**fields)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"methods": ("naive", "magic")}, "magic"),
        ({"methods": ("viability_x0",)}, "viability_x0"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -0.01}, "dt"),
        ({"q0": np.zeros(6)}, "q0"),
        ({"q_ref": np.zeros(8)}, "q_ref"),
        ({"q0": np.full(7, 5.0)}, "q0"),
        ({"duration": 0.001}, "duration"),
        ({"kp": -1.0}, "kp"),
    ],
)
def test_bad_configuration_is_refused(fig4, changes, message):
    with pytest.raises(ValueError, match=message):
        configured(fig4, **changes)


def test_fig4_configuration(fig4):
    assert fig4.limits.n_joints == 7
    assert (fig4.limits.q_max[0], fig4.limits.dq_max[0], fig4.limits.ddq_max[0]) == (2, 2, 12)
    assert fig4.q_ref[0] == pytest.approx(2.1) and (fig4.q_ref[1:] == fig4.q0[1:]).all()
    assert fig4.n_steps == 150 and fig4_scenario().n_steps == 400


def test_errors_run_nominal_violates_and_robust_does_not(output):
    """Fig. 4 with random errors |e(t)| <= 5 % of ddq_max, piecewise constant in each step."""
    summary, arrays = output.summary, output.arrays
    errors = summary["acceleration_errors"]
    assert errors["bound"] == pytest.approx([0.05 * 12.0] * 7)
    assert errors["pieces"] > 1
    methods = errors["methods"]
    assert methods["viability"]["max_position_violation"] > 0.0
    assert methods["viability"]["first_joint_gap"] < 0.0
    for name in ("robust_viability", "robust_viability_x2"):
        assert all(methods[name][key] == 0.0 for key in VIOLATIONS), name
        # it still gets to its limit: within 0.05 % of its 2 rad travel
        assert 0.0 <= methods[name]["first_joint_gap"] < 1e-3
    applied, command = (
        arrays["robust_viability@errors/ddq_sub"],
        arrays["robust_viability@errors/ddq"],
    )
    pieces = errors["pieces"]
    error = applied.reshape(command.shape[0], pieces, -1) - command[:, None, :]
    assert np.abs(error).max() <= 0.6 + 1e-12 and np.abs(error).max() > 0.5
    assert np.any(error[:, 0] != error[:, 1])  # time-varying within a step
    text = joint_space.format_summary(summary)
    assert "robust_viability_x2" in text and "acceleration errors" in text


def test_robust_bounds_without_errors_are_the_nominal_run():
    scenario = fig4_scenario(quick=True)
    robust, nominal = scenario.simulate("robust_viability"), scenario.simulate("viability")
    np.testing.assert_array_equal(robust.q, nominal.q)
    np.testing.assert_array_equal(robust.ddq, nominal.ddq)


@pytest.mark.parametrize(
    ("method", "informed"),
    [
        ("viability", False),
        ("viability_x2", False),
        ("tightened_viability", True),
        ("robust_viability", True),
        ("robust_viability_x2", True),
    ],
)
def test_under_errors_only_the_methods_with_an_error_model_are_told_the_bound(method, informed):
    """Every Fig. 4 loop with errors (the scenario's run and the survival study) is built by
    ``JointSpaceScenario.controller``: it hands the error bound to exactly the methods that
    take one, and nominal bounds to the others."""
    scenario = fig4_scenario(quick=True)
    errors = AccelerationErrors(0.05 * scenario.limits.ddq_max, 4, 0)
    q, dq = scenario.q0.copy(), np.zeros(scenario.limits.n_joints)
    q[0], dq[0] = scenario.limits.q_max[0] - 0.05, 1.4
    told = scenario.controller(method, errors).bounds.raw(q, dq)
    model = ErrorBounds(ddq=np.asarray(errors.bound)) if informed else None
    expected = bounds_provider(method, scenario.limits, scenario.dt, model).raw(q, dq)
    np.testing.assert_array_equal(told, expected)
    unaware = scenario.controller(method).bounds.raw(q, dq)
    assert unaware[1][0] < scenario.limits.ddq_max[0]  # the upper bound binds at joint 0
    assert bool(told[1][0] < unaware[1][0]) is informed
