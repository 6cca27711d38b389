"""Build the report: ``DIR/index.html``, ``DIR/report.md`` and the figures in ``DIR/figures``.

:func:`build_report` reads the artifacts in ``DIR`` (:mod:`verify.report.inputs`) and renders
each section (:mod:`verify.report.sections`); it computes nothing that a stage computes. A
section that raises is replaced by one that shows the error, so one broken artifact never
costs the rest of the report; the failure is reported in the result. It writes only regular
files of its own inside ``DIR``, never through a symlink, and deletes only what its previous
run wrote (:mod:`verify.report.files`).
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

from verify.artifacts import registry
from verify.output import check_target, write_file

from . import files
from .document import Figure, Section, to_html, to_markdown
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
    #: The files of ``problems`` that are there but malformed.
    malformed: list[str] = field(default_factory=list)


def build_report(out: Path, log: Callable[[str], None] = print) -> ReportResult:
    """Build the report from the artifacts in ``out`` (see the module docstring)."""
    matplotlib.use("Agg")
    from . import sections

    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    inputs = load_inputs(out)
    html = out / registry.REPORT_HTML.file
    markdown = out / registry.REPORT_MARKDOWN.file
    for path in (html, markdown):  # refused before anything is written or deleted
        check_target(path)
    fig_dir = files.figure_dir(out)
    files.remove_previous(out)
    ctx = sections.Context(inputs=inputs, fig_dir=fig_dir, log=log)
    errors: dict[str, str] = {}
    built = [_safely(builder, ctx, errors, log) for builder in sections.SECTIONS]
    ctx.failed = list(errors)
    built.insert(0, _safely(sections.OVERVIEW, ctx, errors, log))
    write_file(html, to_html(TITLE, built))
    write_file(markdown, to_markdown(TITLE, built))
    figures = sorted({fig_dir / Path(b.path).name for b in _figures(built)})
    files.record(out, [html, markdown, *figures])
    return ReportResult(
        html=html,
        markdown=markdown,
        figures=[f for f in figures if f.is_file()],
        problems=dict(inputs.problems),
        errors=errors,
        seconds=time.perf_counter() - start,
        malformed=list(inputs.malformed),
    )


def _figures(sections: list[Section]) -> list[Figure]:
    return [b for s in sections for b in s.blocks if isinstance(b, Figure)]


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
