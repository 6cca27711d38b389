"""What makes the report readable: wide tables in a scrolling box with their caption as text
above it, numbers that never wrap, a performance section that says when its run was quick or
loaded, and one sign for the distance beyond a limit in a table and in its plot."""

from __future__ import annotations

import math
import re
from html.parser import HTMLParser

import matplotlib.pyplot as plt
import numpy as np
import pytest

from tests.controllers.metrics_examples import error_metrics
from verify.artifacts import registry
from verify.artifacts.bench import BenchResults, MachineLoad
from verify.artifacts.scenarios import AccelerationErrorRun, JointSpaceResults
from verify.benchmarks import timing
from verify.formatting import ABSENT
from verify.report import trajectories
from verify.report.document import Section, Table, to_html
from verify.report.inputs import ReportInputs
from verify.report.sections import performance, robustness
from verify.report.sections.context import Context

NUMBERS = ["6.89e-05", "-4.54e-04", "1.23 ms", "12.5 %", "0", "17", ABSENT, "inf", ">= 5 %"]
PROSE = ["viability_x2_jerk_clip", "error: RuntimeError: boom", "slower than the baseline"]
CAPTION = "Per method, worst over every run and joint; " + "a long caption that must wrap " * 12


class Page(HTMLParser):
    """The page's CSS rules, and per table cell its text and classes, with the chain of
    elements (tag and classes) it sits in."""

    def __init__(self):
        super().__init__()
        self.css = ""
        self.cells: list[tuple[str, set[str], list[tuple[str, set[str]]]]] = []
        self.captions: list[tuple[str, list[tuple[str, set[str]]]]] = []
        self._open: list[tuple[str, set[str]]] = []
        self._text: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        if tag in ("wbr", "meta", "img", "br"):
            return
        self._open.append((tag, set((dict(attrs).get("class") or "").split())))
        if tag in ("td", "figcaption", "caption", "style"):
            self._text = []

    def handle_endtag(self, tag):
        if tag in ("wbr", "meta", "img", "br"):
            return
        name, classes = self._open.pop()
        assert name == tag
        if self._text is None:
            return
        text, self._text = "".join(self._text), None
        if tag == "style":
            self.css = text
        elif tag == "td":
            self.cells.append((text, classes, list(self._open)))
        else:
            self.captions.append((text, [*self._open, (name, classes)]))

    def handle_data(self, data):
        if self._text is not None:
            self._text.append(data)

    def rules(self) -> dict[str, str]:
        """``selector -> declarations`` of the page's CSS."""
        return {
            selector.strip(): body
            for selectors, body in re.findall(r"([^{}]+)\{([^}]*)\}", self.css)
            for selector in selectors.split(",")
        }


def parse(sections: list[Section]) -> Page:
    page = Page()
    page.feed(to_html("report", sections))
    page.close()
    return page


def wide_table() -> Table:
    header = ["method", *(f"max_{i}_violation_of_the_limit [rad]" for i in range(len(NUMBERS)))]
    rows = [[name, *NUMBERS] for name in PROSE]
    return Table(header, rows, CAPTION)


def test_numeric_cells_never_wrap_and_prose_cells_may():
    page = parse([Section("s", [wide_table()])])
    nowrap = [s for s, body in page.rules().items() if re.search(r"white-space:\s*nowrap", body)]
    assert nowrap, "no rule keeps a cell on one line"
    classes = {text: cls for text, cls, _ in page.cells}
    for number in NUMBERS:
        assert any(f"td.{c}" in nowrap for c in classes[number]), number
    for prose in PROSE:  # prose cells wrap (a long name at its underscores)
        assert not any(f"td.{c}" in nowrap for c in classes[prose]), prose


def test_every_table_sits_in_a_horizontally_scrolling_box():
    page = parse([Section("s", [wide_table(), Table(["a"], [["1"]])])])
    scrolling = {
        s.lstrip(".") for s, b in page.rules().items() if re.search(r"overflow-x:\s*auto", b)
    }
    for _, _, chain in page.cells:
        tables = [i for i, (tag, _) in enumerate(chain) if tag == "table"]
        assert tables, "a cell outside a table"
        boxes = chain[: tables[-1]]
        assert any(tag == "div" and classes & scrolling for tag, classes in boxes)


def test_a_caption_is_page_text_above_the_box_never_inside_the_table():
    page = parse([Section("s", [wide_table()])])
    ((text, chain),) = page.captions
    assert text == CAPTION  # whole, as text
    tags = [tag for tag, _ in chain]
    assert tags[-1] == "figcaption" and "table" not in tags and "div" not in tags
    assert not re.search(r"(^|[\s,}])figcaption[^{]*\{[^}]*white-space:\s*nowrap", page.css)


# -- the performance section: quick and loaded runs -------------------------------------------


def entry(ratio: float) -> dict:
    per_item = 1e-6
    baseline = {"name": "numpy", "seconds_per_item": ratio * per_item, "timing": {"spread": 0.3}}
    return {
        "description": "d",
        "seconds_per_item": per_item,
        "unit": "state",
        "spread": 0.1,
        "baseline": baseline,
        "ratio": ratio,
    }


def bench(quick: bool, load: MachineLoad | None) -> BenchResults:
    entries = {"faster": entry(4.0), "slower": entry(0.8)}
    return BenchResults(machine={}, quick=quick, entries=entries, curves={}, load=load)


IDLE = MachineLoad(2, [0.3, 0.3, 0.3], [1.2, 0.6, 0.4], 0.05)  # 0.15 per core before
BUSY_BEFORE = MachineLoad(2, [1.4, 1.0, 0.8], [2.2, 1.4, 1.0], 0.05)  # 0.7 per core before
BUSY_DURING = MachineLoad(2, [0.3, 0.3, 0.3], [2.5, 1.2, 0.6], 0.75)  # others: 3/4 of the cores


def performance_section(results: BenchResults, tmp_path) -> Section:
    ctx = Context(ReportInputs(out=tmp_path, benchmarks=results), tmp_path, log=lambda m: None)
    return performance.section(ctx)


@pytest.mark.parametrize(
    ("quick", "load", "warned"),
    [
        (False, IDLE, set()),
        (False, None, set()),
        (True, IDLE, {"quick"}),
        (False, BUSY_BEFORE, {"loaded"}),
        (False, BUSY_DURING, {"loaded"}),
        (True, BUSY_DURING, {"quick", "loaded"}),
    ],
)
def test_the_section_warns_exactly_when_the_run_was_quick_or_loaded(quick, load, warned, tmp_path):
    section = performance_section(bench(quick, load), tmp_path)
    paragraphs = [b for b in section.blocks if isinstance(b, str)]
    cautions = [p for p in paragraphs if p.startswith("Caution")]
    assert len(cautions) == (1 if warned else 0)
    text = cautions[0] if cautions else ""
    assert ("quick run (`--quick`" in text) == ("quick" in warned)
    assert ("the machine was loaded" in text) == ("loaded" in warned)
    if load is BUSY_DURING:
        assert "75 % of its 2 cores" in text and "0.15 per core before" in text
    recorded = [p for p in paragraphs if "Machine load:" in p or "load was not recorded" in p]
    assert len(recorded) == 1 and ("not recorded" in recorded[0]) == (load is None)


def test_a_ratio_below_one_reads_slower_than_the_baseline(tmp_path):
    results = bench(False, IDLE)
    results.entries.update(even=entry(0.9996), unmeasured=entry(math.nan))
    (table,) = [b for b in performance_section(results, tmp_path).blocks if isinstance(b, Table)]
    reading = {row[0]: row[table.header.index("reading")] for row in table.rows}
    slower = "slower than the baseline in this run"
    assert reading == {"faster": "", "slower": slower, "even": "", "unmeasured": ""}
    ratio = {row[0]: row[table.header.index("ratio")] for row in table.rows}
    assert ratio["even"] == "1" and ratio["slower"] == "0.8"  # 0.9996 prints as 1: not slower
    spread = {row[0]: row[table.header.index("baseline spread")] for row in table.rows}
    assert set(spread.values()) == {"30.0 %"}


def test_the_load_survives_the_artifact_and_old_files_have_none(tmp_path):
    bench(True, BUSY_DURING).write(tmp_path)
    assert BenchResults.read(tmp_path).load == BUSY_DURING
    old = BenchResults(machine={}, quick=False, entries={}, curves={})
    assert "load" not in old.to_json()
    old.write(tmp_path)
    assert BenchResults.read(tmp_path).load is None


def test_the_load_meter_counts_the_other_processes_only(monkeypatch):
    """Hand-made clocks: over 2 s of wall time on 2 cores the machine was busy 4 CPU-s, this
    process 1 of them, so the others kept (4 - 1) / (2 x 2) = 3/4 of the cores busy."""
    clocks = {"wall": 10.0, "busy": 100.0, "own": 5.0}
    monkeypatch.setattr(timing.time, "perf_counter", lambda: clocks["wall"])
    monkeypatch.setattr(timing, "_busy_cpu_seconds", lambda: clocks["busy"])
    monkeypatch.setattr(timing, "_own_cpu_seconds", lambda: clocks["own"])
    monkeypatch.setattr(timing.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(timing.os, "getloadavg", lambda: (0.4, 0.3, 0.2))
    meter = timing.LoadMeter()
    clocks.update(wall=12.0, busy=104.0, own=6.0)
    busy = MachineLoad(**meter.result())
    assert busy.others_cpu_share == pytest.approx(0.75) and busy.cores == 2
    assert busy.before_per_core == pytest.approx(0.2) and busy.loaded
    clocks.update(busy=102.0)  # (2 - 1) / 4: a quarter of the cores, and 0.2 per core before
    quiet = MachineLoad(**meter.result())
    assert quiet.others_cpu_share == pytest.approx(0.25) and not quiet.loaded


# -- one sign for the distance beyond q_max ---------------------------------------------------

Q_MAX = 1.0
OVERSHOOT = 4.5e-4  # the nominal bounds end 0.45 mrad beyond q_max
SAFE = 2.0e-3  # the robust ones stay 2 mrad inside


def errors_run(tmp_path):
    """A Fig. 4 errors run of two methods whose first joint rises to q_max + OVERSHOOT and
    q_max - SAFE; their first_joint_gap is q_max - max q, as the scenario computes it."""
    t = np.linspace(0.0, 1.0, 11)
    arrays, methods = {}, {}
    for method, peak in (("viability", Q_MAX + OVERSHOOT), ("robust_viability", Q_MAX - SAFE)):
        q = np.minimum(np.linspace(Q_MAX - 0.1, peak + 0.05, 41), peak)[:, None]
        arrays |= {
            f"{method}@errors/q_sub": q,
            f"{method}@errors/dq_sub": 0 * q,
            f"{method}@errors/ddq_sub": 0 * q[:-1],
            f"{method}@errors/t": t,
        }
        methods[method] = error_metrics(first_joint_gap=float(Q_MAX - q.max()))
    np.savez(tmp_path / registry.JOINT_SPACE_TRAJECTORIES.file, **arrays)
    run = AccelerationErrorRun([0.6], 4, 0, methods)
    params = {"limits": {"q_max": [Q_MAX]}}
    return JointSpaceResults("fig4", True, True, {}, params, acceleration_errors=run)


def test_the_table_and_the_plot_give_the_distance_beyond_q_max_the_same_sign(tmp_path, monkeypatch):
    drawn = []
    monkeypatch.setattr(trajectories, "save", lambda fig, path: drawn.append(fig))
    section = robustness.section(
        Context(
            ReportInputs(out=tmp_path, joint_space=errors_run(tmp_path)),
            tmp_path,
            log=lambda m: None,
        )
    )
    (table,) = [b for b in section.blocks if isinstance(b, Table) and "bounds dt [s]" in b.header]
    (column,) = [h for h in table.header if "q - q_max" in h]
    cell = {row[0]: row[table.header.index(column)] for row in table.rows}
    assert float(cell["viability"]) == pytest.approx(OVERSHOOT, rel=1e-2)  # violated: above 0
    assert float(cell["robust_viability"]) == pytest.approx(-SAFE, rel=1e-2)
    (fig,) = drawn
    whole, near = fig.axes
    assert trajectories.VIOLATED in column and trajectories.VIOLATED in near.get_ylabel()
    assert "q - q_max" in near.get_ylabel()
    peaks = [line.get_ydata().max() for line in near.get_lines() if len(line.get_ydata()) > 2]
    assert sorted(peaks) == pytest.approx([-1e3 * SAFE, 1e3 * OVERSHOOT])  # mrad, same sign
    legend = [t.get_text() for t in whole.get_legend().get_texts()]
    for method, value in cell.items():  # the legend quotes the table's number
        assert f"{method}: max(q - q_max) = {value} rad" in legend
    plt.close(fig)
