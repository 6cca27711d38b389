"""The benchmark suite: every entry, the scaling curves, and the printed table."""

from __future__ import annotations

from collections.abc import Callable

from tqdm import tqdm

from . import (
    controller_bench,
    core_bench,
    first_call,
    ik_bench,
    jerk_bench,
    oracle_bench,
    robust_bench,
    settle_bench,
    torque_bench,
    velocity_bench,
)
from .entries import Entry
from .timing import LoadMeter, machine

#: The entries of benchmarks.json, in print order.
ENTRIES: list[Callable[[bool], Entry]] = [
    core_bench.core_batch,
    core_bench.core_single_call,
    settle_bench.settle_single_call,
    robust_bench.robust_single_call,
    jerk_bench.jerk_single_call,
    settle_bench.jerk_settle_single_call,
    jerk_bench.jerk_batch,
    jerk_bench.envelope_single_call,
    velocity_bench.velocity_single_call,
    first_call.core_first_call,
    first_call.robust_first_call,
    first_call.jerk_first_call,
    torque_bench.torque_bounds,
    oracle_bench.oracle_ipopt,
    oracle_bench.oracle_socp,
    controller_bench.controller_step,
    controller_bench.task_space_step,
    ik_bench.ik_step,
]

#: Scaling curves (plotted by the report).
CURVES = {
    "core_batch_size": core_bench.batch_scaling,
    "core_joints": core_bench.joint_scaling,
    "oracle_horizon_ipopt": oracle_bench.ipopt_horizon_scaling,
    "oracle_horizon_socp": oracle_bench.socp_horizon_scaling,
}


def run_benchmarks(quick: bool = False) -> dict:
    """Run every entry and curve; the result is what ``benchmarks.json`` holds, with
    whether it was a quick run and how loaded the machine was meanwhile (:class:`LoadMeter`)."""
    meter = LoadMeter()
    entries: dict[str, dict] = {}
    curves: dict[str, dict] = {}
    jobs: list[tuple[str, Callable[[bool], Entry | dict], dict[str, dict]]] = [
        (e.__name__, e, entries) for e in ENTRIES
    ]
    jobs += [(name, curve, curves) for name, curve in CURVES.items()]
    for name, job, target in tqdm(jobs, desc="bench", unit="entry", leave=False):
        result = job(quick)
        target[name] = result.as_dict() if isinstance(result, Entry) else result
    return {
        "machine": machine(),
        "quick": quick,
        "load": meter.result(),
        "entries": entries,
        "curves": curves,
    }


def _time(seconds: float) -> str:
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds:.3g} s"


def format_table(results: dict) -> str:
    """One line per entry: median per item, spread, baseline per item, ratio."""
    header = f"{'entry':<18} {'per item':>11} {'spread':>7} {'baseline per item':>18} {'ratio':>8}"
    lines = [header, "-" * len(header)]
    for name, entry in results["entries"].items():
        lines.append(
            f"{name:<18} {_time(entry['seconds_per_item']):>11} {entry['spread']:>7.1%} "
            f"{_time(entry['baseline']['seconds_per_item']):>18} {entry['ratio']:>8.3g}"
        )
    lines.append("ratio = baseline time / measured time per item (above 1: faster than baseline)")
    return "\n".join(lines)
