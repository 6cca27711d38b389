"""``python -m verify bench``: performance figures, each beside a baseline timed in the same run."""

from __future__ import annotations

import json


def add_arguments(parser) -> None:
    parser.add_argument("--quick", action="store_true", help="small sizes, for smoke tests")


def run(args) -> int:
    from verify.benchmarks.suite import format_table, run_benchmarks

    results = run_benchmarks(quick=args.quick)
    path = args.out / "benchmarks.json"
    path.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    print(format_table(results))
    print(f"wrote {path}")
    return 0
