"""``python -m verify report``: render the artifacts in ``--out`` as ``index.html`` and
``report.md`` (with the figures in ``figures/``).

The report reads the artifacts the stages wrote and computes nothing a stage computes; a
section whose artifact is missing names the command that makes it. Exits 1 when a section
could not be built, 0 otherwise (missing artifacts are listed, not fatal).
"""

from __future__ import annotations

import sys


def add_arguments(parser) -> None:
    pass


def run(args) -> int:
    from verify.report.build import build_report

    result = build_report(args.out, log=lambda message: print(message, file=sys.stderr))
    for file, problem in result.problems.items():
        print(f"{file}: {problem}")
    for name, error in result.errors.items():
        print(f"section {name!r} failed: {error}")
    print(
        f"wrote {result.html} and {result.markdown} ({len(result.figures)} figures) "
        f"in {result.seconds:.1f} s"
    )
    return 1 if result.errors else 0
