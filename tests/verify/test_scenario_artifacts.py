"""The scenario artifacts read their methods into typed metrics, write the same JSON back,
and the report renders a failed method as such and refuses a metric that does not exist."""

from __future__ import annotations

import json

import pytest

from controllers.scenarios.metrics import (
    JointSpaceMetrics,
    MethodError,
    RobustTaskSpaceMetrics,
    TaskSpaceMetrics,
    UnknownMetricError,
)
from tests.controllers.metrics_examples import JOINT_SPACE, ROBUST, TASK_SPACE
from verify.artifacts.base import ArtifactError
from verify.artifacts.scenarios import JointSpaceResults, TaskSpaceResults
from verify.report.document import Table
from verify.report.inputs import ReportInputs
from verify.report.sections import fig4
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


@pytest.mark.parametrize(
    ("cls", "document"),
    [(JointSpaceResults, JOINT_SPACE_JSON), (TaskSpaceResults, TASK_SPACE_JSON)],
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
