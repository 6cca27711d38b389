"""Performance: the bench entries beside their baselines, and the scaling curves."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from verify.artifacts import registry
from verify.artifacts.bench import LOADED_PER_CORE, BenchResults
from verify.formatting import ABSENT, num, percent, seconds

from ..document import Figure, Section, Table
from ..inputs import missing
from ..style import method_color, new_figure, save
from .context import Context

#: What a ratio below 1 says: this run timed the entry slower than its baseline.
SLOWER = "slower than the baseline in this run"


def conditions(bench: BenchResults) -> str | None:
    """The sentence that warns the figures come from a quick or a loaded run (``None`` for a
    full run on an idle machine, :data:`verify.artifacts.bench.LOADED_PER_CORE`)."""
    warnings = []
    if bench.quick:
        warnings.append(
            "this is a quick run (`--quick`: small sizes, few repeats), so every figure is "
            "rough; `python -m verify bench` measures the real ones"
        )
    load = bench.load
    if load is not None and load.loaded:
        others = (
            ""
            if load.others_cpu_share is None
            else f"other processes kept {percent(load.others_cpu_share, 0)} of its "
            f"{load.cores} cores busy during the run; "
        )
        warnings.append(
            f"the machine was loaded ({others}1-minute load average {num(load.before_per_core)} "
            f"per core before it, {num(load.after_per_core)} after, "
            "this run included), so times are longer and noisier than on an idle machine and "
            "a ratio can drop below 1 for that alone"
        )
    if not warnings:
        return None
    return "Caution: " + "; ".join(warnings) + "."


def _below_one(ratio) -> bool:
    """Whether ``ratio`` is below 1 as the table prints it (0.9996 prints as 1)."""
    return isinstance(ratio, int | float) and math.isfinite(ratio) and float(num(ratio)) < 1.0


def _load_note(bench: BenchResults) -> str:
    """What ``benchmarks.json`` says about the machine's load, in one clause."""
    load = bench.load
    if load is None:
        return "The machine's load was not recorded (a `benchmarks.json` written before it was)."
    others = (
        "not measured"
        if load.others_cpu_share is None
        else f"{percent(load.others_cpu_share, 0)} of the cores"
    )
    return (
        f"Machine load: 1-minute load average {num(load.before_per_core)} per core before the "
        f"run ({load.cores} cores), other processes' share during it {others}; a run counts "
        f"as loaded above {num(LOADED_PER_CORE)} per core."
    )


def section(ctx: Context) -> Section:
    section = Section("Performance")
    bench = ctx.inputs.benchmarks
    if bench is None:
        return section.add(missing("the performance tables", registry.BENCHMARKS, ctx.inputs))
    rows = []
    for name, e in bench.entries.items():
        base = e.get("baseline") or {}
        ratio = e.get("ratio")
        rows.append(
            [
                name,
                str(e.get("description", "")),
                seconds(e.get("seconds_per_item")),
                str(e.get("unit", "")),
                percent(e.get("spread")),
                str(base.get("name", ABSENT)),
                seconds(base.get("seconds_per_item")),
                percent((base.get("timing") or {}).get("spread")),
                num(ratio),
                SLOWER if _below_one(ratio) else "",
            ]
        )
    warning = conditions(bench)
    if warning is not None:
        section.add(warning)
    section.add(
        "From `benchmarks.json`" + (" (quick run)" if bench.quick else "") + ". "
        "`ratio` = baseline time / measured time per item (above 1: faster than the baseline, "
        f"below 1: {SLOWER}); `spread` = interquartile range / median of the repeats, of the "
        "entry and of its baseline. " + _load_note(bench),
        Table(
            [
                "entry",
                "what",
                "median per item",
                "item",
                "spread",
                "baseline",
                "baseline per item",
                "baseline spread",
                "ratio",
                "reading",
            ],
            rows,
            "Benchmark entries, each timed beside its baseline in the same run.",
        ),
    )
    curves = bench.curves
    if curves:
        name = "bench_scaling.png"
        drawn = scaling_figure(curves, ctx.fig_dir / name)
        if drawn:
            section.add(
                Figure(
                    ctx.ref(name),
                    "Scaling curves: median time per call against "
                    + ", ".join(f"{label} ({curve})" for curve, label in drawn.items())
                    + " (log-log).",
                )
            )
        if not any(curve.startswith("oracle_horizon") for curve in curves):
            section.add("No oracle-versus-horizon curve in `benchmarks.json` (not benchmarked).")
    return section


#: Keys of a curve point that are measurements, not the abscissa.
_MEASURES = {"median", "rate", "spread", "q1", "q3", "minimum", "seconds", "per_item"}


def _time_unit(values: np.ndarray) -> tuple[float, str]:
    """Scale and unit that put the largest of ``values`` (seconds) in a readable range."""
    top = float(np.nanmax(values)) if values.size else 1.0
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if top >= scale:
            return scale, unit
    return 1e-9, "ns"


def scaling_figure(curves: dict, path: Path) -> dict[str, str]:
    """One panel per curve: median time per call against the curve's abscissa (log x).

    The time axis is logarithmic when it spans more than a decade, linear otherwise; curves
    with a ``rate`` (items per second) also show the time per item.
    """
    usable = {}
    for name, curve in curves.items():
        points = (curve or {}).get("points") or []
        if not points:
            continue
        keys = [
            k for k in points[0] if k not in _MEASURES and isinstance(points[0][k], int | float)
        ]
        if not keys or "median" not in points[0]:
            continue
        usable[name] = (keys[0], points)
    if not usable:
        return {}
    fig, axes = new_figure(width=4.2 * len(usable), height=3.8, ncols=len(usable), squeeze=False)
    for ax, (name, (key, points)) in zip(axes[0], usable.items(), strict=True):
        x = np.array([p[key] for p in points], dtype=float)
        y = np.array([p["median"] for p in points], dtype=float)
        series = [("median time per call", y, "o-", method_color("viability"))]
        if "rate" in points[0]:
            series.append(("time per item", y / x, "s--", "#7f7f7f"))
        every = np.concatenate([s[1] for s in series])
        scale, unit = _time_unit(every)
        for label, values, style, color in series:
            ax.plot(x, values / scale, style, color=color, label=label)
        ax.set_xscale("log")
        if np.nanmax(every) > 10 * np.nanmin(every):
            ax.set_yscale("log")
        else:
            ax.set_ylim(0, 1.15 * np.nanmax(every) / scale)
        ax.set_xlabel(key.replace("_", " "))
        ax.set_ylabel(f"time [{unit}]")
        ax.set_title(name.replace("_", " "), fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    save(fig, path)
    return {name: key.replace("_", " ") for name, (key, _) in usable.items()}
