"""The scenario artifacts read their methods into typed metrics, write the same JSON back,
and the report renders a failed method as such and refuses a metric that does not exist."""

from __future__ import annotations

import json

import pytest

from controllers.scenarios.metrics import (
    Fig4JerkMetrics,
    JerkScenarioMetrics,
    JointSpaceMetrics,
    MethodError,
    RobustTaskSpaceMetrics,
    TaskSpaceMetrics,
    UnknownMetricError,
)
from tests.controllers.metrics_examples import (
    FIG4_JERK,
    JERK_SCENARIO,
    JERK_TRAJECTORY,
    JOINT_SPACE,
    ROBUST,
    TASK_SPACE,
)
from verify.artifacts.base import ArtifactError
from verify.artifacts.scenarios import JointSpaceJerkResults, JointSpaceResults, TaskSpaceResults
from verify.formatting import ABSENT
from verify.report.document import Table
from verify.report.inputs import ReportInputs
from verify.report.sections import fig4, jerk
from verify.report.sections.context import Context
from verify.report.sections.methods import method_table

NAIVE = {**JOINT_SPACE, "max_position_violation": 0.16, "impact_velocity": 1.96}
JOINT_SPACE_JSON = {
    "schema_version": JointSpaceResults.SCHEMA_VERSION,
    "scenario": "joint-space acceleration control, Fig. 4",
    "quick": True,
    "ok": False,
    "methods": {"naive": NAIVE, "braking": {"error": "RuntimeError: boom"}},
    "parameters": {"dt": 0.01},
    "acceleration_errors": {
        "bound": [0.6],
        "pieces": 4,
        "seed": 0,
        "methods": {"viability": {**JOINT_SPACE, "first_joint_gap": -4.5e-4}},
    },
}
TASK_SPACE_JSON = {
    "schema_version": TaskSpaceResults.SCHEMA_VERSION,
    "scenario": "task-space torque control, Fig. 5",
    "quick": True,
    "ok": True,
    "methods": {"viability_x2": TASK_SPACE, "robust_viability": {**TASK_SPACE, **ROBUST}},
    "parameters": {},
    "algorithm4": {},
    "acceleration_hold": {"note": "held", "methods": {"viability_x2": TASK_SPACE}},
}
JERK_JSON = {
    "schema_version": JointSpaceJerkResults.SCHEMA_VERSION,
    "scenario": "joint-space acceleration control of a jerk-limited Panda at 1 kHz",
    "quick": True,
    "ok": False,
    "methods": {
        "viability_jerk_clip": JERK_SCENARIO,
        "ruckig": JERK_TRAJECTORY,
        "klimits": {"error": "RuntimeError: boom"},
    },
    "parameters": {"dt": 0.001, "joint_names": ["panda_joint1", "panda_joint2"]},
    "fig4_jerk": {
        "dddq_max": 500.0,
        "dt": 0.01,
        "limits": {"q_max": [1.7]},
        "methods": {
            "viability": FIG4_JERK,
            "jerk_viability": {**FIG4_JERK, "acceleration_jumps": 0},
        },
    },
}


@pytest.mark.parametrize(
    ("cls", "document"),
    [
        (JointSpaceResults, JOINT_SPACE_JSON),
        (TaskSpaceResults, TASK_SPACE_JSON),
        (JointSpaceJerkResults, JERK_JSON),
    ],
)
def test_the_artifact_writes_back_the_json_it_read(cls, document, tmp_path):
    results = cls.from_json(document)
    assert json.dumps(results.to_json()) == json.dumps(document)
    results.write(tmp_path)
    assert cls.read(tmp_path) == results


def test_the_methods_are_typed():
    results = JointSpaceResults.from_json(JOINT_SPACE_JSON)
    assert results.methods["naive"] == JointSpaceMetrics(**NAIVE)
    assert results.methods["braking"] == MethodError("RuntimeError: boom")
    assert results.metric("naive", "impact_velocity") == 1.96
    assert results.metric("braking", "impact_velocity") is None  # failed
    assert results.metric("viability", "impact_velocity") is None  # not run
    with pytest.raises(UnknownMetricError):
        results.metric("naive", "impact_speed")
    with pytest.raises(UnknownMetricError):  # even where no method could answer
        results.metric("viability", "impact_speed")
    assert results.acceleration_errors is not None
    assert results.acceleration_errors.methods["viability"].value("first_joint_gap") == -4.5e-4


def test_the_robust_methods_carry_their_drift_measurements():
    results = TaskSpaceResults.from_json(TASK_SPACE_JSON)
    robust = results.robust_drift("robust_viability")
    assert isinstance(robust, RobustTaskSpaceMetrics)
    assert robust.lowered_joints == ["right_e0"]
    assert results.robust_drift("viability_x2") is None
    assert results.metric("robust_viability", "elbow_margin") == ROBUST["elbow_margin"]
    assert results.metric("viability_x2", "elbow_margin") is None  # not a field of its type
    held = results.acceleration_hold
    assert held is not None and type(held.methods["viability_x2"]) is TaskSpaceMetrics


def test_a_renamed_metric_in_the_file_names_the_file_and_the_command(tmp_path):
    renamed = dict(NAIVE)
    renamed["impact_speed"] = renamed.pop("impact_velocity")
    document = {**JOINT_SPACE_JSON, "methods": {"naive": renamed}}
    (tmp_path / "joint_space.json").write_text(json.dumps(document))
    with pytest.raises(ArtifactError, match="impact_speed") as caught:
        JointSpaceResults.read(tmp_path)
    assert "joint_space.json" in str(caught.value)
    assert "simulate joint-space" in str(caught.value)


def _tables(section) -> list[Table]:
    return [block for block in section.blocks if isinstance(block, Table)]


def test_the_report_shows_a_failed_method_as_its_error(tmp_path):
    results = JointSpaceResults.from_json(JOINT_SPACE_JSON)
    ctx = Context(ReportInputs(out=tmp_path, joint_space=results), tmp_path, log=lambda m: None)
    (table,) = _tables(fig4.section(ctx))
    naive, braking = table.rows
    assert naive[0] == "naive" and braking[0] == "braking"
    columns = [key for _, key in fig4.JOINT_SPACE_COLUMNS]
    assert float(naive[1 + columns.index("max_position_violation")]) == 0.16
    assert braking[1] == "error: RuntimeError: boom"
    assert len(braking) == len(naive)


def test_the_report_refuses_a_column_the_metrics_do_not_have():
    methods = JointSpaceResults.from_json(JOINT_SPACE_JSON).methods
    with pytest.raises(UnknownMetricError, match="impact_speed"):
        method_table(methods, [("impact [rad/s]", "impact_speed")], "caption")


def test_the_jerk_methods_are_typed():
    results = JointSpaceJerkResults.from_json(JERK_JSON)
    clip = results.completed("viability_jerk_clip")
    assert isinstance(clip, JerkScenarioMetrics) and list(clip.runs) == ["limits", "random_0"]
    assert results.metric("viability_jerk_clip", "max_position_violation") == 0.002
    assert results.metric("klimits", "max_position_violation") is None  # failed
    assert results.methods["klimits"] == MethodError("RuntimeError: boom")
    with pytest.raises(UnknownMetricError):
        results.metric("ruckig", "acceleration_jumps")  # a Fig. 4 metric only
    assert results.fig4_jerk is not None
    fig4_methods = results.fig4_jerk.methods
    assert {type(m) for m in fig4_methods.values()} == {Fig4JerkMetrics}
    assert fig4_methods["jerk_viability"].value("acceleration_jumps") == 0


def test_the_jerk_section_shows_a_failed_method_and_leaves_it_out_of_the_shares(tmp_path):
    results = JointSpaceJerkResults.from_json(JERK_JSON)
    inputs = ReportInputs(out=tmp_path, joint_space_jerk=results)
    tables = _tables(jerk.section(Context(inputs, tmp_path, log=lambda m: None)))
    methods, shares, per_joint, plants, fig4_table = tables
    assert [row[0] for row in methods.rows] == ["viability_jerk_clip", "ruckig", "klimits"]
    assert methods.rows[2][1] == "error: RuntimeError: boom"
    assert [row[0] for row in shares.rows] == ["viability_jerk_clip", "ruckig"]
    assert shares.rows[0][1] == "99.8 %" and shares.rows[1][1] == ABSENT
    assert per_joint.rows[0] == ["viability_jerk_clip", "0", "0.002"]
    # the method measured on the linear-interpolation plant too shows both plants
    assert [row[:2] for row in plants.rows] == [
        ["viability_jerk_clip", jerk.HELD],
        ["viability_jerk_clip", "linear acceleration within a step (klimits' model)"],
    ]
    assert [row[5] for row in plants.rows] == ["0", "1.50e-06"]
    columns = [key for _, key in jerk.FIG4_COLUMNS]
    jumps = {row[0]: row[1 + columns.index("acceleration_jumps")] for row in fig4_table.rows}
    assert jumps == {"viability": "25", "jerk_viability": "0"}
