"""``python -m verify all``: the main job, every command with its defaults, into one directory.

Runs certify, both simulations, bench and report in that order (the report reads the
others' outputs). ``--quick`` passes ``--quick`` to each: smaller runs, same code paths.
Every step runs even when an earlier one fails; the exit code is non-zero if any failed.
"""

from __future__ import annotations

import time

STEPS = (
    ["certify"],
    ["simulate", "joint-space"],
    ["simulate", "task-space"],
    ["bench"],
    ["report"],
)


def add_arguments(parser) -> None:
    parser.add_argument("--quick", action="store_true", help="smaller runs, for smoke tests")


def run(args) -> int:
    from verify.cli import main

    failed = []
    for step in STEPS:
        argv = [*step, "--out", str(args.out)] + (["--quick"] if args.quick else [])
        print(f"== python -m verify {' '.join(argv)}", flush=True)
        start = time.perf_counter()
        code = main(argv)
        print(
            f"== {' '.join(step)}: exit {code} in {time.perf_counter() - start:.1f} s", flush=True
        )
        if code:
            failed.append(" ".join(step))
    if failed:
        print(f"failed: {', '.join(failed)}")
    return 1 if failed else 0
