"""The report: built from the artifacts of real (small) stages, and only from them.

The fixture runs every stage the way ``python -m verify all`` does, on a small campaign
(the Fig. 3 set and one set violating (11), SOCP oracle, 8 states) and a tiny horizon study,
then renders the report; the tests read the HTML back and compare its tables with the
artifacts.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from html import unescape
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from controllers.scenarios import ik as ik_scenario
from tests.verify.conftest import socp_factory
from verify.artifacts.certificate import Certificate
from verify.benchmarks import first_call, suite
from verify.claims import paper as paper_claims
from verify.commands import main
from verify.models.jerk_limited import claims as jerk_claims
from verify.report.browser import MAX_HEIGHT, tile_paths
from verify.report.build import build_report
from verify.sets.definition import ParameterSet
from verify.studies import conservativeness, horizon, robustness_cost, survival

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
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


def run_stages(out: Path, monkeypatch) -> None:
    """Every stage of ``all``, small: campaign, studies, scenarios, bench, claims."""
    from verify.campaign import CampaignConfig, run_campaign

    config = CampaignConfig(
        parameter_sets=(paper_claims.FIG3, VIOLATES), samples=8, oracles=("socp",)
    )
    run_campaign(config, out, progress=False, oracle_factory=socp_factory)
    monkeypatch.setattr(horizon, "STUDY_SETS", horizon.STUDY_SETS[:1])
    monkeypatch.setattr(horizon, "QUICK_HORIZONS", 3)
    monkeypatch.setattr(robustness_cost, "FRACTIONS", (0.0, 0.05))
    monkeypatch.setattr(survival, "METHODS", ("viability", "robust_viability"))
    monkeypatch.setattr(survival, "QUICK_GRID", (0.0, 0.05))
    monkeypatch.setattr(survival, "QUICK_SEEDS", (0,))
    monkeypatch.setattr(survival, "QUICK_BISECTION_STEPS", 0)
    monkeypatch.setattr(ik_scenario, "QUICK_STEPS", 100)
    # One first-call entry stands for the three (the same code, a calculator name apart): each
    # compiles its kernels in a new process, the slowest part of the bench.
    slow_entries = {first_call.robust_first_call, first_call.jerk_first_call}
    monkeypatch.setattr(suite, "ENTRIES", [e for e in suite.ENTRIES if e not in slow_entries])
    for argv in (
        ["study", "regions"],
        ["study", "horizon", "--quick"],
        ["study", "conservativeness", "--quick"],
        ["study", "outside-11"],
        ["study", "robustness-cost", "--quick"],
        ["study", "survival", "--quick"],
        ["simulate", "joint-space", "--quick"],
        ["simulate", "task-space", "--quick"],
        ["simulate", "joint-space-jerk", "--quick"],
        ["simulate", "fr3", "--quick"],
        ["simulate", "ik", "--quick"],
        ["bench", "--quick"],
        ["claims"],
    ):
        assert main([*argv, "--out", str(out)]) == 0, argv


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    with pytest.MonkeyPatch.context() as monkeypatch:
        monkeypatch.setenv("VIABILITY_BOUNDS_CACHE", str(out / "cache"))
        monkeypatch.setenv("MPLBACKEND", "Agg")
        run_stages(out, monkeypatch)
        messages: list[str] = []
        result = build_report(out, log=messages.append)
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


def section_of(out: Path, title: str) -> str:
    markdown = (out / "report.md").read_text(encoding="utf-8")
    return markdown.split(f"## {title}\n", 1)[1].split("\n## ", 1)[0]


def test_report_builds_from_every_artifact(built):
    _, result, messages = built
    assert result.errors == {} and result.problems == {}
    assert messages == []
    assert result.html.is_file() and result.markdown.is_file()


def test_every_referenced_image_exists(built):
    out, result, _ = built
    parser = html_of(out)
    assert len(parser.images) >= 10
    for src in parser.images:
        assert (out / src).is_file(), src
    markdown = (out / "report.md").read_text(encoding="utf-8")
    md_images = re.findall(r"!\[(?:\\.|[^\]\\])*\]\(([^)]+)\)", markdown)  # alt: escapes
    assert sorted(md_images) == sorted(parser.images)
    expected = {"fig1", "fig3", "fig4a", "fig4b", "fig4c", "fig4d", "fig5", "conservativeness"}
    expected |= {"robust_kernel", "fig4_errors", "fig5_robust", "robustness_cost"}
    expected |= {"jerk_trajectories", "jerk_phase", "fig4_jerk"}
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
    jerk = json.loads((out / "joint_space_jerk.json").read_text())
    rows = table_after(parser, ["method", "share of the exact interval admitted"])
    assert [r[0] for r in rows] == list(jerk["methods"])
    rows = table_after(parser, ["method", *jerk["parameters"]["joint_names"]])
    assert [r[0] for r in rows] == list(jerk["methods"])
    fr3 = json.loads((out / "fr3.json").read_text())
    rows = table_after(parser, ["method", "reference tracked", "max position violation [rad]"])
    assert [r[0] for r in rows] == list(fr3["methods"])
    errors = [", ".join(m["franka_errors"]) or "none" for m in fr3["methods"].values()]
    assert [r[11] for r in rows] == errors
    rows = table_after(parser, ["method", *fr3["parameters"]["joint_names"]])
    assert [r[0] for r in rows] == list(fr3["methods"])
    rows = table_after(parser, ["parameter set", "q range [rad]"])
    assert [r[0] for r in rows] == [p["name"] for p in certificate["parameter_sets"]]
    assert [r[-2:] for r in rows] == [
        ["yes" if p["exact"] else "no", str(p["exact_support"])]
        for p in certificate["parameter_sets"]
    ]
    rows = table_after(parser, ["parameter set", "condition", "oracle", "states", "compared"])
    assert [r[4] for r in rows] == [str(d["n_compared"]) for d in certificate["details"]]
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


def test_claims_table_is_the_claims_artifact(built):
    out, _, _ = built
    rows = table_after(html_of(out), ["where", "the paper"])
    claims = json.loads((out / "claims.json").read_text())["claims"]
    assert [[c["where"], c["claim"], c["paper"], c["ours"], c["verdict"]] for c in claims] == rows
    assert [r[0] for r in rows] == [c.where for c in (*paper_claims.CLAIMS, *jerk_claims.CLAIMS)]
    naive = next(r for r in rows if r[0].startswith("Fig. 4a"))
    assert naive[-1] == "reproduced"  # the naive bounds violate q_max even in the quick run
    # the jerk statements hold on the quick jerk run too; this campaign has no jerk set
    # outside the jerk condition to judge the last one on
    assert [r[-1] for r in rows[-len(jerk_claims.CLAIMS) :]] == ["reproduced"] * 4 + [
        "not measured"
    ]


def test_outside_11_section_shows_the_counterexamples_of_the_study(built):
    out = built[0]
    section = section_of(out, "The study outside (11)")
    study = json.loads((out / "outside_11.json").read_text())
    (violating,) = study["sets"]
    shown = violating["unsavable"][:5] + [
        c for c in violating["excess"][:5] if (c["excess"] or 0.0) > 0.0
    ]
    assert shown, "the small campaign finds no counterexample: nothing is checked"
    rows = table_after(html_of(out), ["oracle", "q [rad]", "dq [rad/s]"])
    assert [(r[0], float(r[1]), float(r[2])) for r in rows] == [
        (c["oracle"], pytest.approx(c["q"], rel=1e-5), pytest.approx(c["dq"], rel=1e-5))
        for c in shown
    ]
    if violating["unsavable"]:
        worst = violating["unsavable"][0]
        stated = re.search(r"state \(q, dq\) = \(([-\d.e+]+) rad, ([-\d.e+]+) rad/s\)", section)
        assert stated is not None
        assert float(stated[1]) == pytest.approx(worst["q"], rel=1e-5)
        assert float(stated[2]) == pytest.approx(worst["dq"], rel=1e-5)


def test_fig3_shares_are_the_region_grids_counts(built):
    out = built[0]
    grid = json.loads((out / "regions.json").read_text())["regions"]
    codes = np.array(grid["region"])
    counts = np.bincount(codes.ravel(), minlength=len(grid["kinds"]))
    rows = table_after(html_of(out), ["region", "share of the grid"])
    assert [r[0] for r in rows] == [
        k["label"] for k in sorted(grid["kinds"], key=lambda k: k["code"])
    ]
    shares = [float(r[1].removesuffix(" %")) for r in rows]
    np.testing.assert_allclose(shares, 100.0 * counts / codes.size, atol=0.05)
    assert sum(s > 0 for s in shares[2:]) == 4  # the four active-bound regions of the paper


def test_missing_artifacts_are_named_with_their_command(tmp_path):
    result = build_report(tmp_path, log=lambda m: None)
    assert result.errors == {}
    markdown = result.markdown.read_text(encoding="utf-8")
    for needed, command in (
        ("joint_space.json", "simulate joint-space"),
        ("task_space.json", "simulate task-space"),
        ("benchmarks.json", "bench"),
        ("certificate.json", "certify"),
        ("regions.json", "study regions"),
        ("horizon_study.json", "study horizon"),
        ("conservativeness.json", "study conservativeness"),
        ("robustness_cost.json", "study robustness-cost"),
        ("robust_survival.json", "study survival"),
        ("claims.json", "claims"),
    ):
        assert f"needs `{needed}`" in markdown
        assert f"`python -m verify {command}`" in markdown
    assert not (tmp_path / "certificate.json").exists()  # nothing was computed
    parser = html_of(tmp_path)
    assert parser.errors == []
    for src in parser.images:
        assert (tmp_path / src).is_file()


def test_an_artifact_of_another_schema_is_refused_by_name(built, tmp_path):
    out, _, _ = built
    data = json.loads((out / "certificate.json").read_text())
    data["schema_version"] = Certificate.SCHEMA_VERSION + 1
    (tmp_path / "certificate.json").write_text(json.dumps(data))
    (tmp_path / "joint_space.json").write_text("{not json")
    result = build_report(tmp_path, log=lambda m: None)
    assert result.errors == {}
    assert "rerun `python -m verify certify`" in result.problems["certificate.json"]
    assert "unreadable" in result.problems["joint_space.json"]


def test_a_failing_section_is_reported_not_fatal(tmp_path, monkeypatch):
    from verify.report import sections
    from verify.report.sections import performance

    def broken(ctx):
        raise RuntimeError("boom")

    broken.__module__ = performance.__name__
    replaced = tuple(broken if s is performance.section else s for s in sections.SECTIONS)
    monkeypatch.setattr(sections, "SECTIONS", replaced)
    result = build_report(tmp_path, log=lambda m: None)
    assert "performance" in result.errors
    assert "could not be built: RuntimeError: boom" in result.markdown.read_text()
    assert "sections that failed to build: performance" in result.markdown.read_text()


def test_the_report_loads_no_solver_and_no_command_line():
    code = (
        "import sys, verify.report.build, verify.report.sections; "
        "bad = [m for m in ('casadi', 'cvxpy', 'clarabel', 'distributed', 'verify.cli', "
        "'verify.commands', 'verify.campaign', 'verify.oracles') if m in sys.modules]; "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_cli_report(tmp_path):
    """One artifact is enough (the others are listed as missing); with none, exit 2."""
    from verify.artifacts.claims import ClaimsJudgement

    ClaimsJudgement(claims=[]).write(tmp_path)
    assert main(["report", "--no-browser", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "index.html").is_file()
    assert (tmp_path / "report.md").is_file()


def test_the_report_in_a_real_browser(built, tmp_path):
    """Headless Chromium loads ``index.html`` from disk: every image loads, the console shows
    no error, and the screenshot is a PNG of the page's width."""
    from verify.report.browser import check_in_browser

    out, result, _ = built
    check = check_in_browser(result.html, tmp_path / "report.png")
    assert set(check.images) == set(html_of(out).images)
    assert check.ok, check.describe()
    assert check.screenshots[0] == tmp_path / "report.png"
    heights = []
    for tile in check.screenshots:
        png = tile.read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        assert int.from_bytes(png[16:20], "big") == 1280  # IHDR width
        heights.append(int.from_bytes(png[20:24], "big"))
    # Every tile but the last is full; the last holds the rest of the page.
    assert all(h == MAX_HEIGHT for h in heights[:-1]) and 0 < heights[-1] <= MAX_HEIGHT


#: Measures the laid-out page and writes it into ``<pre id="layout">`` for ``--dump-dom``:
#: per table box, whether it is wider than the page, scrolls, its caption fits, and which
#: numeric cells take more than one line.
LAYOUT_SCRIPT = """<script>window.addEventListener('load', () => {
  const page = document.documentElement.clientWidth, tables = [];
  for (const fig of document.querySelectorAll('figure.table')) {
    const cap = fig.querySelector('figcaption'), box = fig.querySelector('.scroll');
    const wrapped = Array.from(fig.querySelectorAll('td.num')).filter(td => {
      const r = document.createRange(); r.selectNodeContents(td);
      return new Set(Array.from(r.getClientRects()).map(x => Math.round(x.top))).size > 1;
    }).map(td => td.textContent);
    tables.push({caption: cap ? cap.textContent : '', wrapped: wrapped,
      numbers: fig.querySelectorAll('td.num').length,
      box_right: box.getBoundingClientRect().right,
      caption_right: cap ? cap.getBoundingClientRect().right : 0,
      caption_cut: cap ? cap.scrollWidth > cap.clientWidth : false,
      scrolls: box.scrollWidth > box.clientWidth, overflow: getComputedStyle(box).overflowX});
  }
  const pre = document.createElement('pre'); pre.id = 'layout';
  pre.textContent = JSON.stringify({page: page, width: document.documentElement.scrollWidth,
                                    tables: tables});
  document.body.appendChild(pre);
});</script>"""


def laid_out(html_file: Path, width: int, profile: Path) -> dict:
    """What :data:`LAYOUT_SCRIPT` measures of ``html_file`` in headless Chromium ``width``
    px wide."""
    from verify.report.browser import find_chromium

    chromium = find_chromium()
    assert chromium, "no chromium on PATH"
    dom = subprocess.run(
        [
            chromium,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            f"--user-data-dir={profile}",
            f"--window-size={width},2000",
            "--dump-dom",
            html_file.resolve().as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    ).stdout
    found = re.search(r'<pre id="layout">(.*?)</pre>', dom, re.S)
    assert found, "the layout script did not run"
    return json.loads(unescape(found.group(1)))


@pytest.mark.parametrize("width", [1280, 800])
def test_tables_fit_or_scroll_and_their_numbers_and_captions_stay_whole(built, tmp_path, width):
    """In a browser window 1280 and 800 px wide, the page never scrolls sideways: every
    table's box ends inside it (a wider table scrolls within its box), every caption wraps
    inside the page, and no number takes two lines."""
    out, _, _ = built
    page = tmp_path / "layout.html"
    text = (out / "index.html").read_text(encoding="utf-8")
    page.write_text(text.replace("</body>", LAYOUT_SCRIPT + "</body>"), encoding="utf-8")
    layout = laid_out(page, width, tmp_path / "profile")
    assert layout["width"] <= layout["page"]
    tables = layout["tables"]
    assert len(tables) == len(html_of(out).tables) and sum(t["numbers"] for t in tables) > 100
    for table in tables:
        where = table["caption"][:60]
        assert table["wrapped"] == [], where
        assert table["box_right"] <= layout["page"] and table["caption_right"] <= layout["page"]
        assert not table["caption_cut"], where
        assert not table["scrolls"] or table["overflow"] in ("auto", "scroll"), where


def test_screenshot_tiles_are_named_after_the_first():
    first = Path("out") / "report.png"
    assert tile_paths(first, 1) == tile_paths(first, MAX_HEIGHT) == [first]
    assert tile_paths(first, 2 * MAX_HEIGHT + 1) == [
        first,
        Path("out") / "report-2.png",
        Path("out") / "report-3.png",
    ]


def test_the_browser_check_sees_a_missing_image(built, tmp_path):
    out, _, _ = built
    from verify.report.browser import check_in_browser

    shutil.copy(out / "index.html", tmp_path / "index.html")
    shutil.copytree(out / "figures", tmp_path / "figures")
    (tmp_path / "figures" / "fig1.png").unlink()
    check = check_in_browser(tmp_path / "index.html", tmp_path / "report.png")
    assert check.images["figures/fig1.png"] is False
    assert not check.ok
    assert sum(check.images.values()) == len(check.images) - 1


def test_robustness_section_shows_the_studies_and_no_robust_sets(built):
    out, _, _ = built
    section = section_of(out, "Robustness: bounds under acceleration and state errors")
    assert "no robust sets in this certificate" in section
    assert "docs/robust_bounds.md" in section and "docs/robust_oracles.md" in section
    parser = html_of(out)
    cost = json.loads((out / "robustness_cost.json").read_text())
    rows = table_after(parser, ["E / ddq_max", "E [rad/s^2]"])
    assert [r[0] for r in rows] == [f"{100 * e['fraction']:.0f} %" for e in cost["errors"]]
    survived = json.loads((out / "robust_survival.json").read_text())
    rows = table_after(parser, ["method", "survives E up to (of ddq_max)"])
    assert [r[0] for r in rows] == list(survived["methods"])
    task_space = json.loads((out / "task_space.json").read_text())
    rows = table_after(parser, ["per joint [rad/s^2]"])
    kernel_row = next(row for row in rows if row[0] == "kernel exists for offline E")
    assert kernel_row[1:] == [
        "yes" if exists else "no"
        for exists in task_space["drift"]["offline_kernel_exists"].values()
    ]
