"""controllers.scenarios.metrics: the typed per-method metrics and their JSON form."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest

import controllers
from controllers.scenarios.metrics import (
    AccelerationErrorMetrics,
    AccelerationErrorRun,
    AdmittedShare,
    Fig4JerkMetrics,
    JerkJointMetrics,
    JerkMetrics,
    JerkScenarioMetrics,
    JointSpaceMetrics,
    MethodError,
    MetricsFormatError,
    PlantMetrics,
    RobustTaskSpaceMetrics,
    SettlingJointMetrics,
    SettlingMetrics,
    TaskSpaceMetrics,
    UnknownMetricError,
    all_ran,
    check_field,
    completed_run,
    method_from_dict,
    methods_from_dict,
    methods_to_dict,
    none_failed,
)
from tests.controllers.metrics_examples import (
    ADMITTED,
    FIG4_JERK,
    JERK,
    JERK_PER_JOINT,
    JERK_SCENARIO,
    JERK_TRAJECTORY,
    JOINT_SPACE,
    LINEAR_PLANT,
    ROBUST,
    SETTLING,
    TASK_SPACE,
    error_metrics,
    joint_space_metrics,
    robust_task_space_metrics,
    task_space_metrics,
)

ROOT = Path(__file__).resolve().parents[2]

#: A ``methods`` object as the scenarios write it: one of each kind, one failed method.
TASK_SPACE_METHODS = {
    "viability_x2": {**TASK_SPACE, "elbow_impact_velocity": 0.055, "elbow_contact_time": 0.7},
    "robust_viability": {**TASK_SPACE, **ROBUST},
    "braking": {"error": "ValueError: q0 outside the limits"},
}


def test_the_json_entries_read_back_to_the_same_json():
    typed = methods_from_dict(TASK_SPACE_METHODS, TaskSpaceMetrics, RobustTaskSpaceMetrics)
    assert type(typed["viability_x2"]) is TaskSpaceMetrics
    assert type(typed["robust_viability"]) is RobustTaskSpaceMetrics
    assert typed["braking"] == MethodError("ValueError: q0 outside the limits")
    assert methods_to_dict(typed) == TASK_SPACE_METHODS
    assert json.loads(json.dumps(methods_to_dict(typed))) == TASK_SPACE_METHODS
    assert typed["viability_x2"].elbow_impact_velocity == 0.055


@pytest.mark.parametrize(
    ("metrics", "expected"),
    [
        (joint_space_metrics(), JOINT_SPACE),
        (error_metrics(first_joint_gap=-2e-5), {**JOINT_SPACE, "first_joint_gap": -2e-5}),
        (task_space_metrics(), TASK_SPACE),
        (robust_task_space_metrics(), {**TASK_SPACE, **ROBUST}),
    ],
)
def test_to_dict_writes_every_field_under_its_json_key(metrics, expected):
    assert metrics.to_dict() == expected
    assert list(metrics.to_dict()) == [f.name for f in dataclasses.fields(metrics)]
    assert type(metrics).from_dict(expected) == metrics


def test_a_renamed_key_is_refused_with_what_is_missing_and_unknown():
    renamed = dict(JOINT_SPACE)
    renamed["impact_speed"] = renamed.pop("impact_velocity")
    with pytest.raises(MetricsFormatError) as caught:
        method_from_dict(renamed, JointSpaceMetrics)
    assert caught.value.missing == ("impact_velocity",)
    assert caught.value.unknown == ("impact_speed",)
    with pytest.raises(MetricsFormatError):
        JointSpaceMetrics.from_dict(renamed)


def test_the_entry_picks_the_type_with_exactly_its_keys():
    with_gap = {**JOINT_SPACE, "first_joint_gap": 1e-6}
    both = (JointSpaceMetrics, AccelerationErrorMetrics)
    assert type(method_from_dict(with_gap, *both)) is AccelerationErrorMetrics
    assert type(method_from_dict(JOINT_SPACE, *both)) is JointSpaceMetrics
    partial = {k: v for k, v in ROBUST.items() if k != "elbow_margin"}
    with pytest.raises(MetricsFormatError) as caught:
        method_from_dict({**TASK_SPACE, **partial}, TaskSpaceMetrics, RobustTaskSpaceMetrics)
    assert caught.value.missing == ("elbow_margin",)


def test_a_metric_asked_for_by_an_unknown_name_fails_loudly():
    metrics = task_space_metrics(final_ee_error=0.25)
    assert metrics.value("final_ee_error") == 0.25
    with pytest.raises(UnknownMetricError) as caught:
        metrics.value("final_error")
    assert caught.value.name == "final_error" and "final_ee_error" in str(caught.value)
    with pytest.raises(UnknownMetricError):
        check_field("drift_bound_max", TaskSpaceMetrics)
    check_field("drift_bound_max", TaskSpaceMetrics, RobustTaskSpaceMetrics)


def test_failed_and_absent_methods():
    methods = {"naive": joint_space_metrics(), "braking": MethodError("RuntimeError: boom")}
    assert completed_run(methods, "naive") is methods["naive"]
    assert completed_run(methods, "braking") is None
    assert completed_run(methods, "viability") is None
    assert all_ran(methods, ["naive"]) and not all_ran(methods, ["naive", "braking"])
    assert not all_ran(methods, ["naive", "viability"])
    assert none_failed({"naive": methods["naive"]}) and not none_failed({}, methods)
    assert MethodError.from_exception(ValueError("bad q0")).to_dict() == {
        "error": "ValueError: bad q0"
    }


def test_the_errors_run_reads_its_json_entries():
    json_form = {
        "bound": [0.6, 0.6],
        "pieces": 4,
        "seed": 0,
        "methods": {
            "viability": {**JOINT_SPACE, "first_joint_gap": -4.5e-4},
            "robust_viability": {"error": "ValueError: no robust kernel"},
        },
    }
    run = AccelerationErrorRun(**json_form)
    viability = run.methods["viability"]
    assert isinstance(viability, AccelerationErrorMetrics)
    assert viability.first_joint_gap == -4.5e-4
    assert run.methods["robust_viability"] == MethodError("ValueError: no robust kernel")
    assert run.to_dict() == json_form


def test_the_metrics_load_no_solver_and_the_package_exports_resolve():
    code = (
        "import sys, controllers.scenarios.metrics; "
        "bad = [m for m in ('cvxpy', 'clarabel', 'pinocchio', 'core') if m in sys.modules]; "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
    for name in controllers.__all__:
        assert getattr(controllers, name).__name__ == name
    with pytest.raises(AttributeError):
        _ = controllers.no_such_export


def test_a_jerk_entry_reads_into_nested_metrics_and_writes_the_same_json():
    methods = {"viability_x2_jerk_clip": JERK_SCENARIO, "ruckig": JERK_TRAJECTORY}
    typed = methods_from_dict(methods, JerkScenarioMetrics)
    clip, ruckig = typed["viability_x2_jerk_clip"], typed["ruckig"]
    assert isinstance(clip, JerkScenarioMetrics) and isinstance(ruckig, JerkScenarioMetrics)
    assert type(clip.per_joint) is JerkJointMetrics
    assert clip.per_joint.impact_velocity == [None, 0.29]
    assert type(clip.admitted) is AdmittedShare and clip.admitted.states == 200
    assert {name: type(run) for name, run in clip.runs.items()} == {
        "limits": JerkMetrics,
        "random_0": JerkMetrics,
    }
    assert clip.runs["random_0"].unsafe_commands == 0
    assert ruckig.admitted is None and ruckig.value("admitted_share") is None
    assert json.loads(json.dumps(methods_to_dict(typed))) == methods
    assert list(clip.to_dict()) == list(JERK_SCENARIO)


def test_extending_the_pooled_jerk_metrics_gives_the_scenario_entry():
    pooled = JerkMetrics.from_dict(JERK)
    runs = {"limits": pooled, "random_0": JerkMetrics.from_dict(JERK_SCENARIO["runs"]["random_0"])}
    entry = JerkScenarioMetrics.extend(
        pooled,
        bounds_dt=0.002,
        admitted_share=0.998,
        unsafe_share=0.0,
        admitted=AdmittedShare.from_dict(ADMITTED),
        runs=runs,
        settling=SettlingMetrics.from_dict(SETTLING),
        reference="as given",
        bounds_time_median_ms=0.05,
        linear_plant=PlantMetrics.from_dict(LINEAR_PLANT),
    )
    assert entry == JerkScenarioMetrics.from_dict(JERK_SCENARIO)
    assert type(entry.linear_plant) is PlantMetrics
    fig4 = Fig4JerkMetrics.extend(pooled, acceleration_jumps=25, settling=SETTLING)
    assert fig4.to_dict() == FIG4_JERK
    assert type(fig4.settling) is SettlingMetrics
    assert type(fig4.settling.per_joint) is SettlingJointMetrics


def test_a_renamed_nested_jerk_metric_is_refused():
    per_joint = dict(JERK_PER_JOINT)
    per_joint["impact_speed"] = per_joint.pop("impact_velocity")
    with pytest.raises(MetricsFormatError) as caught:
        method_from_dict({**JERK_SCENARIO, "per_joint": per_joint}, JerkScenarioMetrics)
    assert caught.value.missing == ("impact_velocity",)
    assert caught.value.unknown == ("impact_speed",)
    runs = {"limits": {k: v for k, v in JERK.items() if k != "unsafe_commands"}}
    with pytest.raises(MetricsFormatError) as caught:
        method_from_dict({**JERK_SCENARIO, "runs": runs}, JerkScenarioMetrics)
    assert caught.value.missing == ("unsafe_commands",)


def test_a_fig4_jerk_entry_is_not_a_scenario_entry():
    assert type(method_from_dict(FIG4_JERK, Fig4JerkMetrics)) is Fig4JerkMetrics
    assert method_from_dict(FIG4_JERK, Fig4JerkMetrics).value("acceleration_jumps") == 25
    with pytest.raises(MetricsFormatError) as caught:
        method_from_dict(FIG4_JERK, JerkScenarioMetrics)
    assert caught.value.unknown == ("acceleration_jumps",)
