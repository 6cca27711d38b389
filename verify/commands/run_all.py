"""``python -m verify all``: the main job, every stage in order, then the report.

Each stage writes one artifact into ``--out``; the report reads them. ``--quick`` passes
``--quick`` to each stage that takes it: smaller runs, same code paths. Every stage runs even
when an earlier one fails (a later stage whose input is missing says so); the exit code is
non-zero if any failed. An interrupted stage (exit 130) ends the job with 130. ``all`` is the
main job and replaces its own previous outputs in ``--out`` (``certify --force``): running it
twice into ``reports/`` works.
"""

from __future__ import annotations

import time

from verify.artifacts.registry import main_job

#: The stages, in data-flow order (the producers of the registered artifacts): (argv after
#: ``python -m verify``, takes --quick).
STAGES = main_job()
#: The main job replaces its own previous outputs: ``certify`` gets ``--force`` (the other
#: stages rewrite their artifact anyway), so ``all`` runs on a fresh or a previous ``--out``.
REPLACING: dict[tuple[str, ...], tuple[str, ...]] = {("certify",): ("--force",)}


def add_arguments(parser) -> None:
    parser.add_argument("--quick", action="store_true", help="smaller runs, for smoke tests")


def run(args) -> int:
    from verify.commands import main
    from verify.commands.options import INTERRUPTED

    failed = []
    for stage, takes_quick in STAGES:
        argv = [*stage, "--out", str(args.out), *REPLACING.get(stage, ())] + (
            ["--quick"] if args.quick and takes_quick else []
        )
        print(f"== python -m verify {' '.join(argv)}", flush=True)
        start = time.perf_counter()
        code = main(argv)
        elapsed = time.perf_counter() - start
        print(f"== {' '.join(stage)}: exit {code} in {elapsed:.1f} s", flush=True)
        if code == INTERRUPTED:  # Ctrl-C or SIGTERM ends the job, not only the stage
            return INTERRUPTED
        if code:
            failed.append(" ".join(stage))
    if failed:
        print(f"failed: {', '.join(failed)}")
    return 1 if failed else 0
