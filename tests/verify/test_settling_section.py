"""The report's settling paragraph and columns are the metrics' numbers, not written-in ones."""

import pytest

from tests.controllers.metrics_examples import SETTLING, SETTLING_PER_JOINT, joint_space_metrics
from verify.artifacts.scenarios import JointSpaceResults
from verify.report.inputs import ReportInputs
from verify.report.sections import fig4, settling
from verify.report.sections.context import Context


def _settling(jumps: int, rms: float, rest: float | None, gap: float | None) -> dict:
    relative = None if gap is None else gap / 4.0
    per_joint = {
        **SETTLING_PER_JOINT,
        "acceleration_rms_after_contact": [rms, None],
        "acceleration_jumps": [jumps, 0],
        "rest_time": [rest, 0.0],
        "rest_gap": [gap, 1.5],
        "rest_gap_relative": [relative, 0.4],
    }
    summary = {"acceleration_rms_after_contact": rms, "acceleration_jumps": jumps}
    summary |= {"rest_time": rest, "rest_gap": gap, "rest_gap_relative": relative}
    return {**SETTLING, **summary, "per_joint": per_joint}


def _results(exact_rest: float | None) -> JointSpaceResults:
    methods = {
        "viability": joint_space_metrics(settling=_settling(217, 9.87, exact_rest, 0.0)),
        "viability_settle": joint_space_metrics(settling=_settling(0, 0.432, 1.234, 0.0)),
        "viability_x2": joint_space_metrics(settling=_settling(3, 1.61, 2.71, 3e-16)),
        "viability_x20": joint_space_metrics(settling=_settling(0, 0.321, 3.456, 4e-3)),
    }
    params = {"n_steps": 400, "limits": {}}
    return JointSpaceResults("fig4", False, True, methods, params)


def _text(tmp_path, results) -> str:
    ctx = Context(ReportInputs(out=tmp_path, joint_space=results), tmp_path, log=lambda m: None)
    section = settling.section(ctx)
    return " ".join(b for b in section.blocks if isinstance(b, str))


def test_the_paragraph_quotes_each_methods_metrics(tmp_path):
    text = _text(tmp_path, _results(None))
    assert '"the system never reached the steady state (q_max, 0)"' in text
    assert "`viability`: 217 acceleration jumps in 400 steps" in text
    assert "RMS acceleration 9.87 rad/s^2 after the first contact, never at rest" in text
    assert "`viability_settle`: 0 acceleration jumps" in text and "at rest from 1.23 s" in text
    assert "at rest from 3.46 s, 0.004 rad inside the limit (0.001 of the range)" in text
    assert "never comes to rest, as the paper says" in text
    assert "away from the limit (within 0.001 of the range), after 2.71 s, 3.46 s" in text
    assert "Panda" not in text.split("Contact:")[0]  # no jerk artifact: not described


def test_the_verdict_follows_the_measurement(tmp_path):
    text = _text(tmp_path, _results(2.5))
    assert "comes to rest at 2.5 s, unlike the paper" in text


def test_the_fig4_table_shows_never_for_a_joint_that_does_not_rest(tmp_path):
    ctx = Context(ReportInputs(out=tmp_path, joint_space=_results(None)), tmp_path, log=print)
    (table,) = [b for b in fig4.section(ctx).blocks if hasattr(b, "header")]
    rest = table.header.index("time to rest [s]")
    cells = {row[0]: row[rest] for row in table.rows}
    assert cells == {
        "viability": "never",
        "viability_settle": "1.23",
        "viability_x2": "2.71",
        "viability_x20": "3.46",
    }
    rms = table.header.index("RMS acceleration after contact [rad/s^2]")
    assert float(table.rows[0][rms]) == pytest.approx(9.87)
