"""Build the report: ``DIR/index.html``, ``DIR/report.md`` and the figures in ``DIR/figures``.

:func:`build_report` reads the artifacts in ``DIR`` (:mod:`verify.report.inputs`) and renders
each section (:mod:`verify.report.sections`); it computes nothing that a stage computes. A
section that raises is replaced by one that shows the error, so one broken artifact never
costs the rest of the report; the failure is reported in the result.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

from verify.artifacts import registry

from .document import Section, Table, to_html, to_markdown
from .inputs import load_inputs

TITLE = "Exact joint acceleration bounds (Del Prete, RA-L 2018): comparison report"


@dataclass
class ReportResult:
    """Where the report went, what it could not read and which sections failed."""

    html: Path
    markdown: Path
    figures: list[Path]
    problems: dict[str, str]
    errors: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0


def build_report(out: Path, log: Callable[[str], None] = print) -> ReportResult:
    """Build the report from the artifacts in ``out`` (see the module docstring)."""
    matplotlib.use("Agg")
    from . import sections

    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    inputs = load_inputs(out)
    fig_dir = out / registry.FIGURE_DIR
    fig_dir.mkdir(exist_ok=True)
    for stale in fig_dir.glob("*.png"):
        stale.unlink()
    ctx = sections.Context(inputs=inputs, fig_dir=fig_dir, log=log)
    errors: dict[str, str] = {}
    built = [_safely(builder, ctx, errors, log) for builder in sections.SECTIONS]
    ctx.failed = list(errors)
    built.insert(0, _safely(sections.OVERVIEW, ctx, errors, log))
    html = out / registry.REPORT_HTML.file
    markdown = out / registry.REPORT_MARKDOWN.file
    html.write_text(to_html(TITLE, built), encoding="utf-8")
    markdown.write_text(to_markdown(TITLE, _markdown_safe(built)), encoding="utf-8")
    return ReportResult(
        html=html,
        markdown=markdown,
        figures=sorted(fig_dir.glob("*.png")),
        problems=dict(inputs.problems),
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
        name = builder.__module__.rpartition(".")[2].replace("_", " ")
        errors[name] = f"{type(error).__name__}: {error}"
        log(f"report: section {name!r} failed: {errors[name]}")
        detail = traceback.format_exc(limit=3).strip().splitlines()[-1]
        return Section(f"{name} (failed)").add(
            f"This section could not be built: {errors[name]} ({detail})."
        )
