"""The horizon study: the truncated (4) converging to Algorithm 3 as N grows."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from verify.artifacts import registry
from verify.artifacts.horizon_study import HorizonSet, HorizonSolve, HorizonStudy
from verify.formatting import num
from verify.status import INFEASIBLE, OK

from ..document import Figure, Section, Table
from ..files import figure_name
from ..inputs import missing
from ..style import new_figure, save
from .context import Context

INNER_STYLE = {"color": "#1f77b4", "marker": "^", "ms": 4, "lw": 1.2}
OUTER_STYLE = {"color": "#d62728", "marker": "v", "ms": 4, "lw": 1.2}


def _failed(entry: HorizonSolve) -> bool:
    return entry.status not in (OK, INFEASIBLE)


def _inner_infeasible(entry: HorizonSolve) -> bool:
    return entry.status == INFEASIBLE and entry.ub_outer is not None


def _ranges(values: list[int]) -> str:
    """``[1, 2, 3, 7, 9, 10]`` -> ``"1-3, 7, 9-10"``."""
    parts: list[str] = []
    start: int | None = None
    prev = 0
    for v in [*values, None]:
        if start is not None and (v is None or v != prev + 1):
            parts.append(str(start) if start == prev else f"{start}-{prev}")
            start = None
        if v is not None and start is None:
            start = v
        prev = v if v is not None else prev
    return ", ".join(parts)


def first_converged(
    by_n: list[HorizonSolve], key: str, target: float, tolerance: float
) -> int | None:
    """Smallest N from which on ``key`` stays within ``tolerance`` of ``target``."""
    first = None
    for entry in by_n:
        if _failed(entry):
            continue  # a solver failure says nothing about convergence
        value = getattr(entry, key)
        ok = value is not None and abs(value - target) <= tolerance
        if ok and first is None:
            first = entry.n
        elif not ok:
            first = None
    return first


def study_table(study: HorizonStudy) -> Table:
    """One row per (set, state): convergence horizons and the values at N*."""
    rows = []
    for s in study.sets:
        tol = s.tolerance or 1e-8 * s.ddq_max
        for state in s.states:
            by_n = state.by_n
            at_star = next((e for e in by_n if e.n == s.n_star), None)
            inner = at_star.ub_inner if at_star else None
            outer = at_star.ub_outer if at_star else None
            infeasible = [e.n for e in by_n if _inner_infeasible(e)]
            failed = [e.n for e in by_n if _failed(e)]
            rows.append(
                [
                    s.name,
                    state.bound,
                    f"({state.q:.4g}, {state.dq:.4g})",
                    f"{state.core_ub:.6g}",
                    str(s.n_star),
                    _ranges(infeasible) or "none",
                    _ranges(failed) or "none",
                    num(first_converged(by_n, "ub_inner", state.core_ub, tol)),
                    num(first_converged(by_n, "ub_outer", state.core_ub, tol)),
                    num(None if inner is None else abs(inner - state.core_ub)),
                    num(None if outer is None or inner is None else outer - inner),
                ]
            )
    return Table(
        [
            "set",
            "active bound",
            "state (q, dq)",
            "core ub [rad/s^2]",
            "N*",
            "inner infeasible at N",
            "solver failure at N",
            "inner = core from N",
            "outer = core from N",
            "abs(inner - core) at N*",
            "outer - inner at N*",
        ],
        rows,
        "Truncated (4) by the SOCP oracle: 'equal' means within the oracle's tolerance ("
        + ", ".join(f"{s.name} {num(s.tolerance)}" for s in study.sets)
        + " rad/s^2) from that N on, over the horizons studied (solver failures skipped; "
        "a failure loses both values at that N).",
    )


def study_figure(study_set: HorizonSet, path: Path) -> None:
    """Upper bound vs N (top row) and its distance to Algorithm 3 (bottom row), per state."""
    states = study_set.states
    n_star = study_set.n_star
    fig, axes = new_figure(
        width=3.2 * max(len(states), 1) + 1.0,
        height=6.0,
        nrows=2,
        ncols=max(len(states), 1),
        sharex=True,
        squeeze=False,
    )
    tol = study_set.tolerance or 1e-8 * study_set.ddq_max
    for column, state in enumerate(states):
        top, bottom = axes[0, column], axes[1, column]
        n = np.array([e.n for e in state.by_n])
        inner = np.array([np.nan if e.ub_inner is None else e.ub_inner for e in state.by_n])
        outer = np.array([np.nan if e.ub_outer is None else e.ub_outer for e in state.by_n])
        core_ub = state.core_ub
        top.plot(n, outer, label="outer (no terminal constraint)", **OUTER_STYLE)
        top.plot(n, inner, label="inner (dq_N = 0)", **INNER_STYLE)
        top.axhline(core_ub, color="black", lw=1.0, ls="--", label="Algorithm 3 ub")
        infeasible = np.array([e.n for e in state.by_n if _inner_infeasible(e)])
        failed = np.array([e.n for e in state.by_n if _failed(e)])
        for where, style in ((infeasible, "inner infeasible"), (failed, "solver failure")):
            if where.size:
                top.plot(
                    where,
                    np.full(where.size, 0.02 if style == "inner infeasible" else 0.98),
                    "x" if style == "inner infeasible" else "s",
                    color=INNER_STYLE["color"] if style == "inner infeasible" else "#7f7f7f",
                    transform=top.get_xaxis_transform(),
                    ms=5,
                    ls="none",
                    label=style,
                )
        floor = 1e-13 * study_set.ddq_max
        bottom.semilogy(n, np.maximum(np.abs(outer - core_ub), floor), **OUTER_STYLE)
        bottom.semilogy(n, np.maximum(np.abs(inner - core_ub), floor), **INNER_STYLE)
        bottom.axhline(tol, color="#7f7f7f", lw=1.0, ls="-.", label="oracle tolerance")
        values = np.concatenate([inner, outer, [core_ub]])
        values = values[np.isfinite(values)]
        pad = 0.03 * study_set.ddq_max
        top.set_ylim(values.min() - pad, values.max() + pad)
        top.ticklabel_format(axis="y", useOffset=False)
        for ax in (top, bottom):
            ax.axvline(n_star, color="#7f7f7f", lw=1.0, ls=":")
            ax.grid(alpha=0.3)
        top.set_title(f"{state.bound}: q={state.q:.3g}, dq={state.dq:.3g}", fontsize=9)
        bottom.set_xlabel("horizon N [steps]  (dotted: N*)")
        if column == 0:
            top.set_ylabel("ub [rad/s$^2$]")
            bottom.set_ylabel("|ub - Algorithm 3 ub| [rad/s$^2$]")
    handles: dict = {}
    for ax in axes.ravel():
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, handle)
    fig.legend(
        list(handles.values()), list(handles), loc="outside lower center", ncol=6, fontsize=8
    )
    fig.suptitle(
        f"Truncated (4) vs horizon, set {study_set.name} (dt {study_set.dt:g} s, N* = {n_star})",
        fontsize=10,
    )
    save(fig, path)


def section(ctx: Context) -> Section:
    section = Section("Horizon study")
    study = ctx.inputs.horizon_study
    if study is None:
        return section.add(missing("the horizon study", registry.HORIZON_STUDY, ctx.inputs))
    section.add(
        f"The {study.oracle.upper()} oracle solves (4) truncated at N steps for one state per "
        "Fig. 3 region of the Fig. 3 and Fig. 4 sets"
        + (" (quick run: fewer horizons)" if study.quick else "")
        + f"; {study.seconds:.1f} s. Inner (terminal dq_N = 0) and outer (no terminal "
        "constraint) values bracket the true upper bound; under (11) the inner one is exact "
        "from N* = ceil(dq_max/(ddq_max dt)) + 2.",
        study_table(study),
    )
    for s in study.sets:
        name = figure_name("horizon", s.name)
        study_figure(s, ctx.fig_dir / name)
        section.add(
            Figure(
                ctx.ref(name),
                f"Set {s.name}: inner (blue) and outer (red) upper bounds of the truncated "
                f"(4) against Algorithm 3 (dashed) as the horizon grows; bottom: distance to "
                "Algorithm 3 on a log scale (floored at 1e-13 ddq_max).",
            )
        )
    return section
