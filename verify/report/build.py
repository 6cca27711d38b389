"""Build the report: ``DIR/index.html``, ``DIR/report.md`` and the figures in ``DIR/figures``.

:func:`build_report` first runs the command of every missing input (``--quick`` when the
report is quick; see :func:`verify.report.inputs.ensure_outputs`), then builds each section
from what is there. A section that raises is replaced by one that shows the error, so one
broken input never costs the rest of the report; the failure is reported in the result.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

from .document import Section, Table, to_html, to_markdown
from .inputs import ProducerRun, ensure_outputs, load_inputs

TITLE = "Exact joint acceleration bounds (Del Prete, RA-L 2018): comparison report"
FIGURE_DIR = "figures"


@dataclass
class ReportResult:
    """Where the report went and what went wrong."""

    html: Path
    markdown: Path
    figures: list[Path]
    runs: list[ProducerRun]
    errors: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0


def _section_title(builder) -> str:
    return builder.__name__.replace("_", " ")


def build_report(
    out: Path,
    quick: bool = False,
    run_missing: bool = True,
    log: Callable[[str], None] = print,
) -> ReportResult:
    """Build the report in ``out`` (see the module docstring)."""
    matplotlib.use("Agg")
    from . import sections

    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runs = ensure_outputs(out, quick, run_missing, log)
    inputs = load_inputs(out, runs)
    fig_dir = out / FIGURE_DIR
    fig_dir.mkdir(exist_ok=True)
    for stale in fig_dir.glob("*.png"):
        stale.unlink()
    ctx = sections.Context(inputs=inputs, fig_dir=fig_dir, quick=quick, log=log)
    built: list[Section] = []
    errors: dict[str, str] = {}
    for builder in sections.SECTIONS:
        built.append(_safely(builder, ctx, errors, log))
    ctx.notes["errors"] = list(errors)
    built.insert(0, _safely(sections.overview, ctx, errors, log))
    html = out / "index.html"
    markdown = out / "report.md"
    html.write_text(to_html(TITLE, built), encoding="utf-8")
    markdown.write_text(to_markdown(TITLE, _markdown_safe(built)), encoding="utf-8")
    return ReportResult(
        html=html,
        markdown=markdown,
        figures=sorted(fig_dir.glob("*.png")),
        runs=runs,
        errors=errors,
        seconds=time.perf_counter() - start,
    )


def _markdown_safe(sections: list[Section]) -> list[Section]:
    """Copies of ``sections`` whose table cells escape ``|`` (a cell separator in Markdown)."""

    def escape(cell: str) -> str:
        return cell.replace("|", "\\|")

    def block(b):
        if isinstance(b, Table):
            return Table(
                [escape(h) for h in b.header], [[escape(c) for c in r] for r in b.rows], b.caption
            )
        return b

    return [Section(s.title, [block(b) for b in s.blocks]) for s in sections]


def _safely(builder, ctx, errors: dict[str, str], log) -> Section:
    try:
        return builder(ctx)
    except Exception as error:  # shown in the report and in the result, not hidden
        name = _section_title(builder)
        errors[name] = f"{type(error).__name__}: {error}"
        log(f"report: section {name!r} failed: {errors[name]}")
        detail = traceback.format_exc(limit=3).strip().splitlines()[-1]
        return Section(f"{name} (failed)").add(
            f"This section could not be built: {errors[name]} ({detail})."
        )
