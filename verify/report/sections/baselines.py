"""Baselines: the heuristics in both scenarios, and their conservativeness over sampled states."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from verify.artifacts import registry
from verify.artifacts.conservativeness import ConservativenessStudy
from verify.artifacts.scenarios import ScenarioResults
from verify.formatting import num, percent

from ..document import Figure, Section, Table
from ..inputs import missing
from ..style import method_color, new_figure, save
from .context import Context


def tables(study: ConservativenessStudy) -> list[Table]:
    blocks = []
    for source, by_set in study.sources.items():
        rows = []
        for set_name, methods in by_set.items():
            for method, r in methods.items():
                rows.append(
                    [
                        set_name,
                        method,
                        num(r.bounds_dt),
                        str(r.n_states),
                        percent(r.admitted),
                        percent(r.admitted_min),
                        num(r.excess_mean),
                        num(r.excess_max),
                        percent(r.unsafe),
                        percent(r.empty),
                    ]
                )
        blocks.append(
            Table(
                [
                    "set",
                    "method",
                    "bounds dt [s]",
                    "states",
                    "admitted (mean)",
                    "admitted (min)",
                    "excess mean [rad/s^2]",
                    "excess max [rad/s^2]",
                    "unsafe states",
                    "empty (lb > ub)",
                ],
                rows,
                f"Conservativeness on {source}: share of the exact interval [lb, ub] "
                "(Algorithm 3, controller dt) that each method admits, length of its interval "
                "outside the exact one, share of states where it admits an unsafe "
                "acceleration, share where its interval is empty (lb > ub).",
            )
        )
    return blocks


def figure(study: ConservativenessStudy, path: Path) -> None:
    """Per set (columns): admitted share (top) and share of unsafe states (bottom) per method."""
    source = next(iter(study.sources))
    by_set = study.sources[source]
    fig, axes = new_figure(
        width=11.0, height=6.0, nrows=2, ncols=len(by_set), sharex="col", squeeze=False
    )
    for column, (set_name, methods) in enumerate(by_set.items()):
        top, bottom = axes[0, column], axes[1, column]
        names = list(methods)
        x = np.arange(len(names))
        colors = [method_color(m) for m in names]
        admitted = [methods[m].admitted for m in names]
        unsafe = [100.0 * methods[m].unsafe for m in names]
        top.bar(x, admitted, color=colors, edgecolor="black", lw=0.5)
        bottom.bar(x, unsafe, color=colors, edgecolor="black", lw=0.5, hatch="///")
        for xi, value in zip(x, unsafe, strict=True):
            bottom.annotate(f"{value:.2g}", (xi, value), ha="center", va="bottom", fontsize=7)
        top.set_ylim(0, 1.05)
        bottom.set_ylim(0, max(max(unsafe) * 1.2, 1.0))
        top.set_title(f"{set_name}: {methods[names[0]].n_states} states {source}", fontsize=9)
        bottom.set_xticks(x, names, rotation=35, ha="right", fontsize=8)
        for ax in (top, bottom):
            ax.grid(axis="y", alpha=0.3)
        if column == 0:
            top.set_ylabel("admitted share of the\nexact interval (mean)")
            bottom.set_ylabel("states where an unsafe\nacceleration is admitted [%]")
    save(fig, path)


def blocks(study: ConservativenessStudy, fig_dir: Path) -> list:
    out: list = tables(study)
    name = "conservativeness.png"
    figure(study, fig_dir / name)
    out.append(
        Figure(
            f"{fig_dir.name}/{name}",
            "Top: mean share of the exact interval each method admits (1 = not conservative). "
            "Bottom: percentage of states where it admits an acceleration outside the exact "
            "interval (0 = safe). States uniform in Vc.",
        )
    )
    return out


#: The metrics of each scenario in the per-method table, as in its columns.
JOINT_SPACE_CELLS = (
    "max_position_violation",
    "max_velocity_violation",
    "impact_velocity",
    "repaired_bounds",
)
TASK_SPACE_CELLS = (
    "max_position_violation",
    "max_velocity_violation",
    "elbow_impact_velocity",
    "repaired_bounds",
)


def _cells(results: ScenarioResults | None, method: str, keys) -> list[str]:
    """The metrics ``keys`` of ``method`` (not measured: absent, failed or not run)."""
    return [num(None if results is None else results.metric(method, key)) for key in keys]


def section(ctx: Context) -> Section:
    section = Section("Baselines")
    js, ts = ctx.inputs.joint_space, ctx.inputs.task_space
    if js is None:
        section.add(missing("the joint-space columns", registry.JOINT_SPACE, ctx.inputs))
    if ts is None:
        section.add(missing("the task-space columns", registry.TASK_SPACE, ctx.inputs))
    names = list(dict.fromkeys([*(js.methods if js else ()), *(ts.methods if ts else ())]))
    if names:
        rows = [
            [name, *_cells(js, name, JOINT_SPACE_CELLS), *_cells(ts, name, TASK_SPACE_CELLS)]
            for name in names
        ]
        section.add(
            Table(
                [
                    "method",
                    "Fig. 4 position violation [rad]",
                    "Fig. 4 velocity violation [rad/s]",
                    "Fig. 4 impact velocity [rad/s]",
                    "Fig. 4 repaired bounds",
                    "Fig. 5 position violation [rad]",
                    "Fig. 5 velocity violation [rad/s]",
                    "Fig. 5 elbow impact velocity [rad/s]",
                    "Fig. 5 repaired bounds",
                ],
                rows,
                "Per method, both scenarios (– : the method was not run in that scenario).",
            )
        )
    study = ctx.inputs.conservativeness
    if study is None:
        return section.add(
            missing("the conservativeness study", registry.CONSERVATIVENESS, ctx.inputs)
        )
    section.add(
        "Conservativeness over sampled states: for each state the exact interval is Algorithm 3 "
        "at the controller's dt; `admitted` is the mean share of it inside the method's "
        "interval, `excess` the length of the method's interval outside it (accelerations from "
        "which no feasible future exists), `unsafe` the share of states with any excess.",
        *blocks(study, ctx.fig_dir),
    )
    return section
