"""The comparison report (verify.report, ``python -m verify report``).

The main fixture builds one report from real outputs: a two-set certification campaign run
with the real SOCP oracle (the oracle registry may not be complete, so the oracle is passed
to the campaign directly), and the joint-space scenario, the task-space scenario and
``bench --quick``, all three run *by the report itself* because their outputs are missing.
Only the horizon study is shrunk (fewer horizons), to keep the test fast.
"""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from verify.parameters import ParameterSet
from verify.report import claims, conservativeness, horizon
from verify.report.build import build_report
from verify.report.document import Table
from verify.report.formatting import num
from verify.report.inputs import PRODUCERS, ensure_outputs

FIG3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)
VIOLATES = ParameterSet("violates_11", -0.05, 0.05, 0.5, 10.0, 0.1)

VOID = {"meta", "img", "br", "hr", "link", "input", "source", "col", "wbr"}


class StrictParser(HTMLParser):
    """Checks that every non-void element is closed in order; collects img sources."""

    def __init__(self):
        super().__init__()
        self.stack: list[str] = []
        self.images: list[str] = []
        self.tables: list[list[list[str]]] = []
        self._cell: list[str] | None = None
        self.errors: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        if tag == "table":
            self.tables.append([])
        if tag == "tr" and self.tables:
            self.tables[-1].append([])
        if tag in ("td", "th"):
            self._cell = []
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"unexpected </{tag}> with open {self.stack[-3:]}")
            return
        self.stack.pop()
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def socp_factory(name, params, **options):
    from verify.oracles.socp import SocpHorizonOracle

    assert name == "socp"
    return SocpHorizonOracle(params, **options)


def run_small_campaign(out: Path) -> None:
    from verify.campaign import CampaignConfig, run_campaign

    config = CampaignConfig(parameter_sets=(FIG3, VIOLATES), samples=8, oracles=("socp",))
    run_campaign(config, out, progress=False, oracle_factory=socp_factory)


def tiny_study(monkeypatch) -> None:
    """Shrink the horizon study: the Fig. 3 set only, four horizons."""
    monkeypatch.setattr(horizon, "STUDY_SETS", horizon.STUDY_SETS[:1])
    monkeypatch.setattr(horizon, "QUICK_HORIZONS", 3)


def no_study(monkeypatch) -> None:
    """Skip the horizon study (its section then says it is unavailable)."""

    def unavailable(*args, **kwargs):
        raise ImportError("stubbed out by the test")

    monkeypatch.setattr(horizon, "load_or_run", unavailable)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    with pytest.MonkeyPatch.context() as monkeypatch:
        monkeypatch.setenv("VIABILITY_BOUNDS_CACHE", str(out / "cache"))
        monkeypatch.setenv("MPLBACKEND", "Agg")
        tiny_study(monkeypatch)
        run_small_campaign(out)
        messages: list[str] = []
        result = build_report(out, quick=True, log=messages.append)
    return out, result, messages


def html_of(out: Path) -> StrictParser:
    parser = StrictParser()
    parser.feed((out / "index.html").read_text(encoding="utf-8"))
    parser.close()
    return parser


def table_after(parser: StrictParser, header_start: list[str]) -> list[list[str]]:
    """Rows (without the header) of the first table whose header starts with the given cells."""
    for table in parser.tables:
        if table and table[0][: len(header_start)] == header_start:
            return table[1:]
    raise AssertionError(f"no table with header {header_start}")


def test_report_runs_missing_producers_and_builds(built):
    out, result, messages = built
    assert result.errors == {}
    actions = {run.file: run.action for run in result.runs}
    assert actions == {
        "certificate.json": "present",
        "joint_space.json": "ran",
        "task_space.json": "ran",
        "benchmarks.json": "ran",
    }
    for name in ("joint_space.json", "task_space.json", "benchmarks.json"):
        assert json.loads((out / name).read_text())["quick"] is True
    assert any("joint_space.json missing" in m for m in messages)
    assert result.html.is_file() and result.markdown.is_file()


def test_every_referenced_image_exists(built):
    out, result, _ = built
    parser = html_of(out)
    assert len(parser.images) >= 10
    for src in parser.images:
        assert (out / src).is_file(), src
    markdown = (out / "report.md").read_text(encoding="utf-8")
    md_images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown)
    assert sorted(md_images) == sorted(parser.images)
    expected = {"fig1", "fig3", "fig4a", "fig4b", "fig4c", "fig4d", "fig5", "conservativeness"}
    assert expected <= {Path(src).stem for src in parser.images}
    assert {p.name for p in result.figures} == {Path(src).name for src in parser.images}


def test_html_is_well_formed(built):
    parser = html_of(built[0])
    assert parser.errors == []
    assert parser.stack == []
    for table in parser.tables:
        widths = {len(row) for row in table}
        assert len(widths) == 1, table[0]


def test_tables_hold_one_row_per_method_and_parameter_set(built):
    out, _, _ = built
    parser = html_of(out)
    joint_space = json.loads((out / "joint_space.json").read_text())
    task_space = json.loads((out / "task_space.json").read_text())
    certificate = json.loads((out / "certificate.json").read_text())
    bench = json.loads((out / "benchmarks.json").read_text())

    rows = table_after(parser, ["method", "bounds dt [s]", "max position violation [rad]"])
    assert [r[0] for r in rows] == list(joint_space["methods"])
    rows = table_after(parser, ["method", "bounds dt [s]", "elbow impact velocity [rad/s]"])
    assert [r[0] for r in rows] == list(task_space["methods"])
    rows = table_after(parser, ["parameter set", "q range [rad]"])
    assert [r[0] for r in rows] == [p["name"] for p in certificate["parameter_sets"]]
    assert [r[-1] for r in rows] == [
        "yes" if p["exact"] else "no" for p in certificate["parameter_sets"]
    ]
    rows = table_after(parser, ["parameter set", "(11)", "oracle"])
    assert len(rows) == len(certificate["details"])
    rows = table_after(parser, ["oracle", "sets"])
    assert [r[0] for r in rows] == list(certificate["oracles"])
    rows = table_after(parser, ["stratum", "states", "share"])
    assert {r[0]: int(r[1]) for r in rows} == certificate["regions"]
    rows = table_after(parser, ["entry", "what"])
    assert [r[0] for r in rows] == list(bench["entries"])
    rows = table_after(parser, ["joint"])
    assert [r[0] for r in rows] == task_space["parameters"]["joint_names"]
    baselines = table_after(parser, ["method", "Fig. 4 position violation [rad]"])
    assert {r[0] for r in baselines} == set(joint_space["methods"]) | set(task_space["methods"])
    conservative = table_after(parser, ["set", "method", "bounds dt [s]"])
    assert len(conservative) == len(conservativeness.SETS) * len(conservativeness.METHODS)
    study = table_after(parser, ["set", "active bound"])
    assert len(study) == 4  # one state per Fig. 3 region, Fig. 3 set only (tiny study)


def test_claims_table_covers_the_paper(built):
    out, _, _ = built
    rows = table_after(html_of(out), ["where", "the paper"])
    where = " ".join(r[0] for r in rows)
    for place in ("Fig. 4a", "Fig. 4b", "Fig. 5a", "Fig. 5b", "Fig. 3", "III-A2", "Abstract"):
        assert place in where
    paper_values = {r[2] for r in rows}
    assert {"1.4 rad/s", "0.3 rad/s", "0 rad/s", "about 300 s"} <= paper_values
    verdicts = {r[-1] for r in rows}
    assert "reproduced" in verdicts
    naive = next(r for r in rows if r[0].startswith("Fig. 4a"))
    assert naive[-1] == "reproduced"  # the naive bounds violate q_max even in the quick run


def test_outside_11_study_shows_a_counterexample(built):
    out, _, _ = built
    markdown = (out / "report.md").read_text(encoding="utf-8")
    section = markdown.split("The study outside (11):", 1)[1].split("## ", 1)[0]
    assert "violates_11" in section
    assert "Worst counterexample" in section or "admits more" in section


def test_report_reuses_outputs_and_cached_study(built, monkeypatch):
    out, _, _ = built
    tiny_study(monkeypatch)

    def refuse(*args, **kwargs):
        raise AssertionError("the cached horizon study must be reused")

    monkeypatch.setattr(horizon, "run_study", refuse)
    result = build_report(out, quick=True, log=lambda m: None)
    assert result.errors == {}
    assert {run.action for run in result.runs} == {"present"}
    assert "read from `horizon_study.json`" in result.markdown.read_text(encoding="utf-8")


def test_missing_inputs_degrade_with_a_message(tmp_path, monkeypatch):
    no_study(monkeypatch)
    result = build_report(tmp_path, quick=True, run_missing=False, log=lambda m: None)
    assert result.errors == {}
    markdown = result.markdown.read_text(encoding="utf-8")
    for needed in ("joint_space.json", "task_space.json", "benchmarks.json", "certificate.json"):
        assert f"needs `{needed}`" in markdown
    assert "python -m verify simulate joint-space" in markdown
    assert "Horizon study not available" in markdown
    parser = html_of(tmp_path)
    assert parser.errors == []
    for src in parser.images:
        assert (tmp_path / src).is_file()


def test_absent_fields_degrade(tmp_path, monkeypatch):
    """Outputs with fields missing: the sections still build and show what is absent."""
    no_study(monkeypatch)
    (tmp_path / "joint_space.json").write_text(json.dumps({"methods": {"naive": {}}}))
    (tmp_path / "task_space.json").write_text(json.dumps({"methods": {}, "algorithm4": {}}))
    (tmp_path / "benchmarks.json").write_text(json.dumps({"entries": {"x": {}}, "curves": {}}))
    (tmp_path / "certificate.json").write_text(json.dumps({"certified": False}))
    result = build_report(tmp_path, quick=True, run_missing=False, log=lambda m: None)
    assert result.errors == {}
    assert html_of(tmp_path).errors == []


def test_a_failing_section_is_reported_not_fatal(tmp_path, monkeypatch):
    from verify.report import sections

    no_study(monkeypatch)

    def broken(ctx):
        raise RuntimeError("boom")

    broken.__name__ = "performance"
    monkeypatch.setattr(
        sections,
        "SECTIONS",
        tuple(broken if s is sections.performance else s for s in sections.SECTIONS),
    )
    result = build_report(tmp_path, quick=True, run_missing=False, log=lambda m: None)
    assert "performance" in result.errors
    assert "could not be built: RuntimeError: boom" in result.markdown.read_text()


def test_ensure_outputs_passes_quick_and_out(tmp_path, monkeypatch):
    calls = []

    def fake_main(argv):
        calls.append(argv)
        out = Path(argv[argv.index("--out") + 1])
        for name, command in PRODUCERS.items():
            if argv[: len(command)] == command and command != ["bench"]:
                (out / name).write_text("{}")
        return 1 if argv[0] == "certify" else 0

    import verify.cli

    monkeypatch.setattr(verify.cli, "main", fake_main)
    runs = ensure_outputs(tmp_path, quick=True, log=lambda m: None)
    assert all("--quick" in argv and str(tmp_path) in argv for argv in calls)
    assert [argv[:2] for argv in calls] == [
        ["certify", "--out"],
        ["simulate", "joint-space"],
        ["simulate", "task-space"],
        ["bench", "--out"],
    ]
    actions = {run.file: run.action for run in runs}
    # certify exits 1 (not certified) but wrote its certificate: that counts as ran.
    assert actions["certificate.json"] == "ran"
    assert actions["benchmarks.json"] == "failed"
    calls.clear()
    ensure_outputs(tmp_path, quick=False, log=lambda m: None)
    assert calls == [["bench", "--out", str(tmp_path)]]


def test_cli_report_no_run(tmp_path, monkeypatch):
    from verify.cli import main

    no_study(monkeypatch)
    assert main(["report", "--quick", "--no-run", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "index.html").is_file()
    assert (tmp_path / "report.md").is_file()


# -- the pieces --------------------------------------------------------------------------


def test_horizon_study_brackets_the_closed_form(tmp_path, monkeypatch):
    tiny_study(monkeypatch)
    study, cached = horizon.load_or_run(tmp_path, quick=True, log=lambda m: None)
    assert not cached
    (s,) = study["sets"]
    assert s["n_star"] == FIG3.stopping_steps == 4
    assert s["horizons"] == [1, 4, 5, 8]
    assert len(s["states"]) == 4
    tol = s["tolerance"]
    for state in s["states"]:
        for entry in state["by_n"]:
            if entry["status"] != "ok":
                continue
            # inner <= true ub <= outer, and the inner value is exact from N* on (under (11))
            assert entry["ub_inner"] <= state["core_ub"] + tol
            assert entry["ub_outer"] >= state["core_ub"] - tol
            if entry["n"] >= s["n_star"]:
                assert entry["ub_inner"] == pytest.approx(state["core_ub"], abs=tol)
    again, cached = horizon.load_or_run(tmp_path, quick=True, log=lambda m: None)
    assert cached and again == study


def test_horizon_helpers():
    assert horizon.horizons(4, quick=True) == list(range(1, 9))
    quick = horizon.horizons(19, quick=True)
    assert 19 in quick and quick[0] == 1 and quick[-1] == 38 and len(quick) <= 13
    assert horizon.horizons(19, quick=False) == list(range(1, 39))
    by_n = [
        {"n": 1, "status": "infeasible", "ub_inner": None},
        {"n": 2, "status": "ok", "ub_inner": 1.0},
        {"n": 3, "status": "error", "ub_inner": None},
        {"n": 4, "status": "ok", "ub_inner": 1.0},
    ]
    assert horizon.first_converged(by_n, "ub_inner", 1.0, 1e-9) == 2
    assert horizon._ranges([1, 2, 3, 7, 9, 10]) == "1-3, 7, 9-10"


def test_interval_overlap():
    o = conservativeness.interval_overlap(
        np.array([0.0, 0.0, 1.0, 0.0]),
        np.array([2.0, 2.0, 1.0, 2.0]),
        np.array([-1.0, 1.0, 0.0, 3.0]),
        np.array([3.0, 5.0, 2.0, 1.0]),
        tol=1e-12,
    )
    np.testing.assert_allclose(o["admitted"], [1.0, 0.5, 1.0, 0.0])
    np.testing.assert_allclose(o["outside"], [2.0, 3.0, 2.0, 0.0])
    np.testing.assert_array_equal(o["empty"], [False, False, False, True])


def test_conservativeness_of_the_exact_method_and_naive():
    from core import JointLimits, acc_bounds

    limits = JointLimits(-0.5, 0.5, 2.0, 10.0)
    q, dq = conservativeness.sample_viable(limits, 2000)
    assert conservativeness.compare(limits, 0.1, q, dq)["naive"]["unsafe"] > 0.0
    lb, ub = acc_bounds(q[:, None], dq[:, None], limits, 0.1)
    o = conservativeness.interval_overlap(lb[:, 0], ub[:, 0], lb[:, 0], ub[:, 0], 1e-9)
    assert o["admitted"].min() == 1.0 and o["outside"].max() == 0.0


def test_claims_without_inputs_are_not_measured(tmp_path):
    from verify.report.inputs import load_inputs

    table = claims.claims_table(load_inputs(tmp_path))
    assert isinstance(table, Table)
    assert {row[-1] for row in table.rows} == {"not measured"}


def test_num_formatting():
    assert num(1000.0) == "1000"
    assert num(0.5) == "0.5"
    assert num(1.23456e-9) == "1.23e-09"
    assert num(None) == num(float("nan")) == "–"
    assert num(3) == "3"
    assert num(True) == "true"
