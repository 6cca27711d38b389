"""``python -m verify report``: the comparison report, ``DIR/index.html`` and ``DIR/report.md``.

Built from the outputs of certify, simulate and bench in ``--out``; each missing output is
produced first by running its command (with ``--quick`` when the report is ``--quick``),
unless ``--no-run``. Exits 1 when a section could not be built or an input could not be
produced, 0 otherwise.
"""

from __future__ import annotations

import sys


def add_arguments(parser) -> None:
    parser.add_argument(
        "--quick",
        action="store_true",
        help="smaller runs for smoke tests (also passed to the commands run for missing inputs)",
    )
    parser.add_argument(
        "--no-run",
        action="store_true",
        help="do not run the commands of missing inputs; their sections say they are missing",
    )


def run(args) -> int:
    from verify.report.build import build_report

    result = build_report(
        args.out,
        quick=args.quick,
        run_missing=not args.no_run,
        log=lambda message: print(message, file=sys.stderr, flush=True),
    )
    for run in result.runs:
        if run.action != "present":
            print(f"{run.file}: {run.describe()}")
    for name, error in result.errors.items():
        print(f"section {name!r} failed: {error}")
    print(
        f"wrote {result.html} and {result.markdown} ({len(result.figures)} figures) "
        f"in {result.seconds:.1f} s"
    )
    failed = [r for r in result.runs if r.action == "failed"]
    return 1 if result.errors or failed else 0
