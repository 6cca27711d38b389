"""``python -m verify bench``: performance figures, each beside a baseline timed in the same run.

The jerk-limited bounds are timed beside klimits, and the differential-IK step in pink
(Clarabel through qpsolvers): optional peers, without which the command exits 2 at once,
naming the extra that installs them (:mod:`controllers.peers`).
"""

from __future__ import annotations

from verify.commands.options import add_qp_argument

#: The optional peers timed (:mod:`controllers.peers`): klimits beside the jerk-limited bounds,
#: pink and qpsolvers for the IK step.
PEERS = ("klimits", "pink", "qpsolvers")
#: No store to keep consistent: a signal ends the command at once (:mod:`verify.interrupt`).
STOPS_AT_ONCE = True


def add_arguments(parser) -> None:
    parser.add_argument("--quick", action="store_true", help="small sizes, for smoke tests")
    add_qp_argument(parser)


def run(args) -> int:
    from controllers import peers
    from controllers.qp import qp_path
    from verify.artifacts.bench import BenchResults
    from verify.benchmarks.suite import format_table, run_benchmarks

    peers.require(PEERS)  # before anything is timed

    with qp_path(args.qp):
        results = run_benchmarks(quick=args.quick)
    path = BenchResults.from_json({"schema_version": BenchResults.SCHEMA_VERSION, **results}).write(
        args.out
    )
    print(format_table(results))
    print(f"wrote {path}")
    return 0
