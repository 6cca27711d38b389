"""How much of the exact interval each heuristic admits, and how much it admits beyond it.

On states sampled in ``Vc`` the exact interval ``E = [lb, ub]`` is Algorithm 3 at the
controller's step (:func:`core.acc_bounds`); a heuristic gives ``B = [lb_h, ub_h]``
(empty when ``lb_h > ub_h``: the incompatible bounds the paper points out for eq. (2)).
Per method, over the states:

* ``admitted``: mean of ``|B ∩ E| / |E|`` (1 where ``E`` is one point inside ``B``): the
  share of the safe accelerations that the heuristic lets the controller use;
* ``excess_mean``, ``excess_max``: mean and largest ``|B \\ E|`` in rad/s^2, the length of
  the heuristic's interval outside the exact one;
* ``unsafe``: share of states where ``|B \\ E| > tol`` (``tol = 1e-9 ddq_max``): the
  heuristic admits an acceleration from which no feasible future exists;
* ``empty``: share of states where the heuristic's bounds are incompatible.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from core import (
    JointLimits,
    acc_bounds,
    braking_distance_acc_bounds,
    is_viable,
    naive_acc_bounds,
)

from .document import Figure, Table
from .formatting import num, percent
from .style import method_color, new_figure, save

#: Methods compared with the exact interval: (name, function, time-step multiple).
METHODS = (
    ("naive", naive_acc_bounds, 1),
    ("naive_x2", naive_acc_bounds, 2),
    ("naive_x5", naive_acc_bounds, 5),
    ("naive_x20", naive_acc_bounds, 20),
    ("braking", braking_distance_acc_bounds, 1),
    ("viability_x2", acc_bounds, 2),
    ("viability_x5", acc_bounds, 5),
    ("viability_x20", acc_bounds, 20),
)
#: The parameter sets of the comparison (name, q_min, q_max, dq_max, ddq_max, dt).
SETS = (
    ("fig3", -0.5, 0.5, 2.0, 10.0, 0.1),
    ("fig4", -2.0, 2.0, 2.0, 12.0, 0.01),
)
SAMPLES = 100_000
QUICK_SAMPLES = 20_000
SEED = 2018


def sample_viable(limits: JointLimits, n: int, seed: int = SEED) -> tuple[np.ndarray, np.ndarray]:
    """``n`` states uniform in ``Vc`` (eq. (10)) of a one-joint ``limits``, by rejection."""
    rng = np.random.default_rng(seed)
    qs, dqs, have = [], [], 0
    while have < n:
        q = rng.uniform(limits.q_min[0], limits.q_max[0], 4 * n)
        dq = rng.uniform(-limits.dq_max[0], limits.dq_max[0], 4 * n)
        keep = is_viable(q[:, None], dq[:, None], limits)[:, 0]
        qs.append(q[keep])
        dqs.append(dq[keep])
        have += int(keep.sum())
    return np.concatenate(qs)[:n], np.concatenate(dqs)[:n]


def interval_overlap(exact_lb, exact_ub, lb, ub, tol: float) -> dict[str, np.ndarray]:
    """Per state: admitted share of the exact interval, length outside it, empty flags."""
    exact_lb, exact_ub, lb, ub = (np.asarray(x, dtype=float) for x in (exact_lb, exact_ub, lb, ub))
    empty = ~(lb <= ub)
    width = np.where(empty, 0.0, ub - lb)
    inside = np.clip(np.minimum(ub, exact_ub) - np.maximum(lb, exact_lb), 0.0, None)
    inside = np.where(empty, 0.0, inside)
    exact_width = exact_ub - exact_lb
    point_inside = (~empty) & (lb <= exact_lb + tol) & (ub >= exact_ub - tol)
    admitted = np.where(
        exact_width > tol, inside / np.where(exact_width > tol, exact_width, 1.0), point_inside
    )
    outside = np.clip(width - inside, 0.0, None)
    return {"admitted": admitted.astype(float), "outside": outside, "empty": empty}


def compare(limits: JointLimits, dt: float, q, dq) -> dict[str, dict]:
    """The statistics of the module docstring, per method of :data:`METHODS`."""
    q, dq = np.asarray(q, dtype=float)[:, None], np.asarray(dq, dtype=float)[:, None]
    exact_lb, exact_ub = acc_bounds(q, dq, limits, dt)
    tol = 1e-9 * float(limits.ddq_max[0])
    results = {}
    for name, function, multiple in METHODS:
        lb, ub = function(q, dq, limits, multiple * dt)
        o = interval_overlap(exact_lb[:, 0], exact_ub[:, 0], lb[:, 0], ub[:, 0], tol)
        results[name] = {
            "bounds_dt": multiple * dt,
            "n_states": int(q.shape[0]),
            "admitted": float(o["admitted"].mean()),
            "admitted_min": float(o["admitted"].min()),
            "excess_mean": float(o["outside"].mean()),
            "excess_max": float(o["outside"].max()),
            "unsafe": float(np.mean(o["outside"] > tol)),
            "empty": float(o["empty"].mean()),
        }
    return results


def study(quick: bool, store_states: dict[str, tuple[np.ndarray, np.ndarray]] | None = None):
    """Per source ("uniform in Vc", "certification states") and set, :func:`compare`."""
    out: dict[str, dict[str, dict]] = {"uniform in Vc": {}}
    n = QUICK_SAMPLES if quick else SAMPLES
    for name, q_min, q_max, dq_max, ddq_max, dt in SETS:
        limits = JointLimits(q_min, q_max, dq_max, ddq_max)
        q, dq = sample_viable(limits, n)
        out["uniform in Vc"][name] = compare(limits, dt, q, dq)
    if store_states:
        out["certification states (stratified)"] = {}
        for name, q_min, q_max, dq_max, ddq_max, dt in SETS:
            if name not in store_states:
                continue
            limits = JointLimits(q_min, q_max, dq_max, ddq_max)
            q, dq = store_states[name]
            keep = is_viable(q[:, None], dq[:, None], limits)[:, 0]
            if keep.any():
                out["certification states (stratified)"][name] = compare(
                    limits, dt, q[keep], dq[keep]
                )
    return out


def certification_states(store: Path | None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Distinct states of the :data:`SETS` in ``campaign.sqlite`` (read-only), by set."""
    if store is None:
        return {}
    import sqlite3

    connection = sqlite3.connect(f"file:{store}?mode=ro", uri=True)
    try:
        states = {}
        for name, *_ in SETS:
            rows = connection.execute(
                "SELECT DISTINCT state_index, q, dq FROM results WHERE parameter_set = ? "
                "ORDER BY state_index",
                (name,),
            ).fetchall()
            if rows:
                states[name] = (np.array([r[1] for r in rows]), np.array([r[2] for r in rows]))
        return states
    except sqlite3.Error:
        return {}
    finally:
        connection.close()


def tables(results: dict) -> list[Table]:
    blocks = []
    for source, by_set in results.items():
        rows = []
        for set_name, methods in by_set.items():
            for method, r in methods.items():
                rows.append(
                    [
                        set_name,
                        method,
                        num(r["bounds_dt"]),
                        str(r["n_states"]),
                        percent(r["admitted"]),
                        percent(r["admitted_min"]),
                        num(r["excess_mean"]),
                        num(r["excess_max"]),
                        percent(r["unsafe"]),
                        percent(r["empty"]),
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
                    "incompatible",
                ],
                rows,
                f"Conservativeness on {source}: share of the exact interval [lb, ub] "
                "(Algorithm 3, controller dt) that each method admits, length of its interval "
                "outside the exact one, share of states where it admits an unsafe "
                "acceleration, share where its bounds are incompatible (lb > ub).",
            )
        )
    return blocks


def figure(results: dict, path: Path) -> None:
    """Per set (columns): admitted share (top) and share of unsafe states (bottom) per method."""
    source = next(iter(results))
    by_set = results[source]
    fig, axes = new_figure(
        width=11.0, height=6.0, nrows=2, ncols=len(by_set), sharex="col", squeeze=False
    )
    for column, (set_name, methods) in enumerate(by_set.items()):
        top, bottom = axes[0, column], axes[1, column]
        names = list(methods)
        x = np.arange(len(names))
        colors = [method_color(m) for m in names]
        admitted = [methods[m]["admitted"] for m in names]
        unsafe = [100.0 * methods[m]["unsafe"] for m in names]
        top.bar(x, admitted, color=colors, edgecolor="black", lw=0.5)
        bottom.bar(x, unsafe, color=colors, edgecolor="black", lw=0.5, hatch="///")
        for xi, value in zip(x, unsafe, strict=True):
            bottom.annotate(f"{value:.2g}", (xi, value), ha="center", va="bottom", fontsize=7)
        top.set_ylim(0, 1.05)
        bottom.set_ylim(0, max(max(unsafe) * 1.2, 1.0))
        top.set_title(f"{set_name}: {methods[names[0]]['n_states']} states {source}", fontsize=9)
        bottom.set_xticks(x, names, rotation=35, ha="right", fontsize=8)
        for ax in (top, bottom):
            ax.grid(axis="y", alpha=0.3)
        if column == 0:
            top.set_ylabel("admitted share of the\nexact interval (mean)")
            bottom.set_ylabel("states where an unsafe\nacceleration is admitted [%]")
    save(fig, path)


def blocks(results: dict, fig_dir: Path) -> list:
    out: list = tables(results)
    name = "conservativeness.png"
    figure(results, fig_dir / name)
    out.append(
        Figure(
            f"{fig_dir.name}/{name}",
            "Top: mean share of the exact interval each method admits (1 = not conservative). "
            "Bottom: percentage of states where it admits an acceleration outside the exact "
            "interval (0 = safe). States uniform in Vc.",
        )
    )
    return out


def is_finite(value) -> bool:
    return value is not None and math.isfinite(value)
