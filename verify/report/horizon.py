"""How the truncated problem (4) converges with its horizon N (DESIGN §2), against Algorithm 3.

For a few states of the Fig. 3 and Fig. 4 parameter sets (one per region of Fig. 3 where a
different upper bound is active) the SOCP oracle solves (4) truncated at N = 1 .. 2 N*
steps: the *inner* value (terminal constraint ``dq_N = 0``) is a lower estimate of the true
upper bound and the *outer* one (no terminal constraint) an upper estimate. Under (11) the
inner value must equal Algorithm 3's ``ub`` from ``N = N*`` on, and the outer value must
approach it from above.

The study is cached in ``DIR/horizon_study.json`` with its configuration, and recomputed only
when that file is absent or its configuration differs.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from core import JointLimits, acc_bounds
from core.paper import Region, upper_bound_region

from .document import Figure, Table
from .formatting import num
from .style import new_figure, save

CACHE_NAME = "horizon_study.json"
STUDY_VERSION = 1
#: The regions whose representative state is studied, with the bound active there.
STUDY_REGIONS = (
    (Region.POSITION, "position (13)"),
    (Region.VELOCITY, "velocity (23)"),
    (Region.VIABILITY, "viability (24)"),
    (Region.ACCELERATION, "acceleration limit"),
)
#: The paper's parameter sets of the study (name, q_min, q_max, dq_max, ddq_max, dt).
STUDY_SETS = (
    ("fig3", -0.5, 0.5, 2.0, 10.0, 0.1),
    ("fig4", -2.0, 2.0, 2.0, 12.0, 0.01),
)
#: Horizons studied in a --quick report: at most this many values of N per set.
QUICK_HORIZONS = 12

INNER_STYLE = {"color": "#1f77b4", "marker": "^", "ms": 4, "lw": 1.2}
OUTER_STYLE = {"color": "#d62728", "marker": "v", "ms": 4, "lw": 1.2}


def stopping_steps(dq_max: float, ddq_max: float, dt: float) -> int:
    """``N* = ceil(dq_max / (ddq_max dt)) + 2`` (DESIGN §2, as ``ParameterSet.stopping_steps``)."""
    return math.ceil(dq_max / (ddq_max * dt) - 1e-12) + 2


def horizons(n_star: int, quick: bool) -> list[int]:
    """N = 1 .. 2 N*; with ``quick`` at most :data:`QUICK_HORIZONS` of them, always with N*."""
    full = list(range(1, 2 * n_star + 1))
    if not quick or len(full) <= QUICK_HORIZONS:
        return full
    picked = np.unique(np.round(np.geomspace(1, 2 * n_star, QUICK_HORIZONS - 1)).astype(int))
    return sorted({*picked.tolist(), n_star, n_star + 1})


def representative_states(limits: JointLimits, dt: float, resolution: int = 161) -> list[dict]:
    """One state per region of :data:`STUDY_REGIONS`: the grid point nearest its centroid.

    Coordinates are scaled by the position range and ``dq_max`` before measuring distance.
    Regions that the limits leave empty are skipped.
    """
    q = np.linspace(limits.q_min[0], limits.q_max[0], resolution)
    dq = np.linspace(-limits.dq_max[0], limits.dq_max[0], resolution)
    grid_q, grid_dq = np.meshgrid(q, dq)
    region = upper_bound_region(grid_q[..., None], grid_dq[..., None], limits, dt)[..., 0]
    scale_q = limits.q_max[0] - limits.q_min[0]
    scale_dq = limits.dq_max[0]
    states = []
    for value, label in STUDY_REGIONS:
        mask = region == value
        if not mask.any():
            continue
        pq, pdq = grid_q[mask] / scale_q, grid_dq[mask] / scale_dq
        k = int(np.argmin((pq - pq.mean()) ** 2 + (pdq - pdq.mean()) ** 2))
        states.append(
            {
                "region": value.name.lower(),
                "bound": label,
                "q": float(grid_q[mask][k]),
                "dq": float(grid_dq[mask][k]),
            }
        )
    return states


def study_config(quick: bool) -> dict:
    """Everything that determines the study (the cache key)."""
    sets = []
    for name, q_min, q_max, dq_max, ddq_max, dt in STUDY_SETS:
        limits = JointLimits(q_min, q_max, dq_max, ddq_max)
        n_star = stopping_steps(dq_max, ddq_max, dt)
        sets.append(
            {
                "name": name,
                "q_min": q_min,
                "q_max": q_max,
                "dq_max": dq_max,
                "ddq_max": ddq_max,
                "dt": dt,
                "n_star": n_star,
                "horizons": horizons(n_star, quick),
                "states": representative_states(limits, dt),
            }
        )
    return {"version": STUDY_VERSION, "oracle": "socp", "sets": sets}


def _default_oracle(params, n_steps: int):
    from verify.oracles.socp import SocpHorizonOracle

    return SocpHorizonOracle(params, n_steps=n_steps)


def _nan_to_none(value: float):
    return None if value is None or not math.isfinite(value) else float(value)


def run_study(
    config: dict,
    oracle_factory: Callable | None = None,
    log: Callable[[str], None] = print,
) -> dict:
    """Solve every (set, state, N) of ``config``; returns the study (JSON-ready)."""
    from verify.parameters import ParameterSet

    factory = oracle_factory or _default_oracle
    start = time.perf_counter()
    results = []
    for s in config["sets"]:
        params = ParameterSet(s["name"], s["q_min"], s["q_max"], s["dq_max"], s["ddq_max"], s["dt"])
        limits = params.limits
        tolerance = None
        states = []
        for state in s["states"]:
            lb, ub = acc_bounds(state["q"], state["dq"], limits, params.dt)
            states.append({**state, "core_lb": float(lb[0]), "core_ub": float(ub[0]), "by_n": []})
        for n in s["horizons"]:
            oracle = factory(params, n)
            if tolerance is None:
                tolerance = float(oracle.tolerance().value)
            for state in states:
                r = oracle.solve(state["q"], state["dq"])
                state["by_n"].append(
                    {
                        "n": n,
                        "status": r.status,
                        "ub_inner": _nan_to_none(r.ub),
                        "ub_outer": _nan_to_none(r.ub_outer),
                        "lb_inner": _nan_to_none(r.lb),
                        "lb_outer": _nan_to_none(r.lb_outer),
                    }
                )
        log(
            f"report: horizon study {s['name']}: {len(s['horizons'])} horizons x "
            f"{len(states)} states"
        )
        results.append({**s, "tolerance": tolerance, "states": states})
    return {"config": config, "sets": results, "seconds": time.perf_counter() - start}


def load_or_run(
    out: Path,
    quick: bool,
    oracle_factory: Callable | None = None,
    log: Callable[[str], None] = print,
) -> tuple[dict, bool]:
    """The cached study if its configuration matches, else a new one (written to the cache).

    Returns ``(study, from_cache)``.
    """
    config = study_config(quick)
    path = out / CACHE_NAME
    if path.is_file():
        try:
            cached = json.loads(path.read_text(encoding="utf-8"))
            if cached.get("config") == json.loads(json.dumps(config)):
                return cached, True
        except (OSError, ValueError):
            pass
    # A full report may reuse a full study cached by an earlier full or quick report only if
    # the configuration is identical; a quick report also accepts the full study.
    if quick and path.is_file():
        try:
            cached = json.loads(path.read_text(encoding="utf-8"))
            if cached.get("config") == json.loads(json.dumps(study_config(False))):
                return cached, True
        except (OSError, ValueError):
            pass
    study = run_study(config, oracle_factory, log)
    path.write_text(json.dumps(study, indent=1) + "\n", encoding="utf-8")
    return study, False


def _failed(entry: dict) -> bool:
    return entry.get("status") not in ("ok", "infeasible")


def _inner_infeasible(entry: dict) -> bool:
    return entry.get("status") == "infeasible" and entry.get("ub_outer") is not None


def _ranges(values: list[int]) -> str:
    """``[1, 2, 3, 7, 9, 10]`` -> ``"1-3, 7, 9-10"``."""
    parts, start, prev = [], None, None
    for v in [*values, None]:
        if start is not None and (v is None or v != prev + 1):
            parts.append(str(start) if start == prev else f"{start}-{prev}")
            start = None
        if v is not None and start is None:
            start = v
        prev = v
    return ", ".join(parts)


def first_converged(by_n: list[dict], key: str, target: float, tolerance: float) -> int | None:
    """Smallest N from which on ``key`` stays within ``tolerance`` of ``target``."""
    first = None
    for entry in by_n:
        if _failed(entry):
            continue  # a solver failure says nothing about convergence
        value = entry.get(key)
        ok = value is not None and abs(value - target) <= tolerance
        if ok and first is None:
            first = entry["n"]
        elif not ok:
            first = None
    return first


def study_table(study: dict) -> Table:
    """One row per (set, state): convergence horizons and the values at N*."""
    rows = []
    for s in study["sets"]:
        tol = s.get("tolerance") or 1e-8 * s["ddq_max"]
        for state in s["states"]:
            by_n = state["by_n"]
            at_star = next((e for e in by_n if e["n"] == s["n_star"]), {})
            inner = at_star.get("ub_inner")
            outer = at_star.get("ub_outer")
            infeasible = [e["n"] for e in by_n if _inner_infeasible(e)]
            failed = [e["n"] for e in by_n if _failed(e)]
            rows.append(
                [
                    s["name"],
                    state["bound"],
                    f"({state['q']:.4g}, {state['dq']:.4g})",
                    f"{state['core_ub']:.6g}",
                    str(s["n_star"]),
                    _ranges(infeasible) or "none",
                    _ranges(failed) or "none",
                    num(first_converged(by_n, "ub_inner", state["core_ub"], tol)),
                    num(first_converged(by_n, "ub_outer", state["core_ub"], tol)),
                    num(None if inner is None else abs(inner - state["core_ub"])),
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
        + ", ".join(f"{s['name']} {num(s.get('tolerance'))}" for s in study["sets"])
        + " rad/s^2) from that N on, over the horizons studied (solver failures skipped; "
        "a failure loses both values at that N).",
    )


def study_figure(study_set: dict, path: Path) -> None:
    """Upper bound vs N (top row) and its distance to Algorithm 3 (bottom row), per state."""
    states = study_set["states"]
    n_star = study_set["n_star"]
    fig, axes = new_figure(
        width=3.2 * max(len(states), 1) + 1.0,
        height=6.0,
        nrows=2,
        ncols=max(len(states), 1),
        sharex=True,
        squeeze=False,
    )
    tol = study_set.get("tolerance") or 1e-8 * study_set["ddq_max"]
    for column, state in enumerate(states):
        top, bottom = axes[0, column], axes[1, column]
        n = np.array([e["n"] for e in state["by_n"]])
        inner = np.array(
            [np.nan if e["ub_inner"] is None else e["ub_inner"] for e in state["by_n"]]
        )
        outer = np.array(
            [np.nan if e["ub_outer"] is None else e["ub_outer"] for e in state["by_n"]]
        )
        core_ub = state["core_ub"]
        top.plot(n, outer, label="outer (no terminal constraint)", **OUTER_STYLE)
        top.plot(n, inner, label="inner (dq_N = 0)", **INNER_STYLE)
        top.axhline(core_ub, color="black", lw=1.0, ls="--", label="Algorithm 3 ub")
        infeasible = np.array([e["n"] for e in state["by_n"] if _inner_infeasible(e)])
        failed = np.array([e["n"] for e in state["by_n"] if _failed(e)])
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
        floor = 1e-13 * study_set["ddq_max"]
        bottom.semilogy(n, np.maximum(np.abs(outer - core_ub), floor), **OUTER_STYLE)
        bottom.semilogy(n, np.maximum(np.abs(inner - core_ub), floor), **INNER_STYLE)
        bottom.axhline(tol, color="#7f7f7f", lw=1.0, ls="-.", label="oracle tolerance")
        values = np.concatenate([inner, outer, [core_ub]])
        values = values[np.isfinite(values)]
        pad = 0.03 * study_set["ddq_max"]
        top.set_ylim(values.min() - pad, values.max() + pad)
        top.ticklabel_format(axis="y", useOffset=False)
        for ax in (top, bottom):
            ax.axvline(n_star, color="#7f7f7f", lw=1.0, ls=":")
            ax.grid(alpha=0.3)
        top.set_title(f"{state['bound']}: q={state['q']:.3g}, dq={state['dq']:.3g}", fontsize=9)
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
        f"Truncated (4) vs horizon, set {study_set['name']} (dt {study_set['dt']:g} s, "
        f"N* = {n_star})",
        fontsize=10,
    )
    save(fig, path)


def study_blocks(study: dict, from_cache: bool, fig_dir: Path) -> list:
    """Paragraph, table and one figure per set."""
    blocks: list = [
        f"Horizon study ({'read from' if from_cache else 'computed into'} `{CACHE_NAME}`, "
        f"{study.get('seconds', float('nan')):.1f} s when computed): the SOCP oracle solves (4) "
        "truncated at N steps for one state per Fig. 3 region of the Fig. 3 and Fig. 4 sets. "
        "Inner (terminal dq_N = 0) and outer (no terminal constraint) values bracket the true "
        "upper bound; under (11) the inner one is exact from N* = ceil(dq_max/(ddq_max dt)) + 2. "
        f"Delete `{CACHE_NAME}` to recompute it (e.g. after a change to the oracle).",
        study_table(study),
    ]
    for s in study["sets"]:
        name = f"horizon_{s['name']}.png"
        study_figure(s, fig_dir / name)
        blocks.append(
            Figure(
                f"{fig_dir.name}/{name}",
                f"Set {s['name']}: inner (blue) and outer (red) upper bounds of the truncated "
                f"(4) against Algorithm 3 (dashed) as the horizon grows; bottom: distance to "
                "Algorithm 3 on a log scale (floored at 1e-13 ddq_max).",
            )
        )
    return blocks
