"""Fig. 4 and Fig. 5 of the paper, drawn from the scenarios' trajectory files.

Positions are drawn in continuous time: each control step's parabola
``q_k + t dq_k + t^2 ddq_k / 2`` (eq. (5)) is sampled inside the step, so an overshoot between
two steps shows as it is measured. Velocities are exact as straight segments between steps,
and accelerations are piecewise constant (drawn as steps).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from controllers.scenarios.metrics import MethodError, Metrics, completed_run
from verify.artifacts.scenarios import JointSpaceResults, ScenarioResults, TaskSpaceResults
from verify.formatting import num

from .style import LIMIT_STYLE, method_color, new_figure, save

#: Fig. 4 panels: (file suffix, title, methods), as in the paper.
FIG4_PANELS = (
    ("a", "(a) naive bounds (2), controller dt", ("naive",)),
    ("b", "(b) naive bounds (2), larger dt", ("naive_x2", "naive_x5", "naive_x20")),
    ("c", "(c) Algorithm 3, controller dt", ("viability",)),
    ("d", "(d) Algorithm 3, larger dt", ("viability_x2", "viability_x5", "viability_x20")),
)
#: Fig. 5 methods, as in the paper.
FIG5_METHODS = ("naive_x2", "naive_x20", "viability_x2")
#: Points per control step for the continuous-time position.
SAMPLES_PER_STEP = 8

#: How the report reads a distance beyond a limit (q - q_max, q_min - q), in tables and plots.
VIOLATED = "above 0: violated"

REFERENCE_STYLE = {"color": "#555555", "linestyle": ":", "linewidth": 1.0}


def continuous_position(t, q, dq, ddq, samples: int = SAMPLES_PER_STEP):
    """Sampled eq. (5) of one joint: ``(time, position)`` inside every step.

    ``t, q, dq`` have one entry per step start plus the final state; ``ddq`` one per step.
    """
    t, q, dq, ddq = (np.asarray(x, dtype=float) for x in (t, q, dq, ddq))
    n = ddq.shape[0]
    dt = np.diff(t[: n + 1])
    s = np.linspace(0.0, 1.0, samples, endpoint=False)
    tau = dt[:, None] * s[None, :]
    pos = q[:n, None] + tau * dq[:n, None] + 0.5 * tau * tau * ddq[:, None]
    times = t[:n, None] + tau
    return np.append(times.ravel(), t[n]), np.append(pos.ravel(), q[n])


def _label(method: str, methods: Mapping[str, Metrics | MethodError], dt: float | None) -> str:
    entry = completed_run(methods, method)
    bounds_dt = None if entry is None else entry.value("bounds_dt")
    step = f", bounds dt {bounds_dt:g} s" if bounds_dt is not None else ""
    if bounds_dt is None and dt is not None:
        step = f", controller dt {dt:g} s"
    return f"{method}{step}"


def figure_4(
    trajectories: dict, summary: ScenarioResults, out_dir: Path, joint: int = 0
) -> list[tuple[str, str, list[str]]]:
    """The four panels of Fig. 4, one PNG each: ``[(file name, caption, missing methods)]``.

    Each panel stacks q, dq and ddq of ``joint`` over time with the limits dashed and the
    reference position dotted. Methods absent from ``trajectories`` are listed, not drawn.
    """
    params = summary.parameters
    limits = params.get("limits", {})
    methods = summary.methods
    names = params.get("joint_names") or []
    joint_name = names[joint] if joint < len(names) else f"joint {joint}"
    dt = params.get("dt")
    q_ref = params.get("q_ref")
    figures = []
    for suffix, title, panel_methods in FIG4_PANELS:
        present = [m for m in panel_methods if f"{m}/t" in trajectories]
        absent = [m for m in panel_methods if m not in present]
        if not present:
            figures.append(("", title, absent))
            continue
        fig, axes = new_figure(width=7.5, height=6.5, nrows=3, sharex=True)
        for method in present:
            color = method_color(method)
            t = trajectories[f"{method}/t"]
            q = trajectories[f"{method}/q"][:, joint]
            dq = trajectories[f"{method}/dq"][:, joint]
            ddq = trajectories[f"{method}/ddq"][:, joint]
            label = _label(method, methods, dt)
            tc, qc = continuous_position(t, q, dq, ddq)
            axes[0].plot(tc, qc, color=color, lw=1.4, label=label)
            axes[1].plot(t, dq, color=color, lw=1.4)
            axes[2].step(t[:-1], ddq, where="post", color=color, lw=1.2)
        _limit_lines(axes, limits, joint, q_ref)
        axes[0].set_ylabel("q [rad]")
        axes[1].set_ylabel("dq [rad/s]")
        axes[2].set_ylabel("ddq [rad/s$^2$]")
        axes[2].set_xlabel("time [s]")
        axes[0].set_title(f"Fig. 4{title[:3]} {joint_name}: {title[4:]}", fontsize=10)
        axes[0].legend(loc="lower right", fontsize=8)
        for ax in axes:
            ax.grid(alpha=0.3)
        name = f"fig4{suffix}.png"
        save(fig, out_dir / name)
        figures.append((name, title, absent))
    return figures


def _limit_lines(axes, limits: dict, joint: int, q_ref) -> None:
    """Dashed limits on the three axes, described by one legend entry on the top axis."""

    def at(key):
        values = limits.get(key)
        return None if values is None or joint >= len(values) else values[joint]

    q_max, dq_max, ddq_max, ddq_min = at("q_max"), at("dq_max"), at("ddq_max"), at("ddq_min")
    parts = []
    if q_max is not None:
        axes[0].axhline(q_max, **LIMIT_STYLE)
        parts.append(f"q_max {q_max:g} rad")
    if dq_max is not None:
        axes[1].axhline(dq_max, **LIMIT_STYLE)
        axes[1].axhline(-dq_max, **LIMIT_STYLE)
        axes[1].set_ylim(-1.15 * dq_max, 1.15 * dq_max)
        parts.append(f"$\\pm${dq_max:g} rad/s")
    if ddq_max is not None:
        low = -ddq_max if ddq_min is None else ddq_min
        axes[2].axhline(ddq_max, **LIMIT_STYLE)
        axes[2].axhline(low, **LIMIT_STYLE)
        span = ddq_max - low
        axes[2].set_ylim(low - 0.08 * span, ddq_max + 0.08 * span)
        parts.append(f"[{low:g}, {ddq_max:g}] rad/s$^2$")
    if parts:
        axes[0].plot([], [], label="limits: " + ", ".join(parts), **LIMIT_STYLE)
    if q_ref is not None and joint < len(q_ref):
        axes[0].axhline(
            q_ref[joint], label=f"reference q_r {q_ref[joint]:g} rad", **REFERENCE_STYLE
        )


def figure_5(
    trajectories: dict,
    summary: TaskSpaceResults,
    path: Path,
    variant: str = "",
    shown: tuple[str, ...] = FIG5_METHODS,
) -> list[str] | None:
    """Fig. 5: the elbow's q and dq for ``shown`` (the paper's: naive (2x, 20x dt) and
    Algorithm 3 (2x dt)).

    Left column: the whole run; right column: around the first contact with the lower limit.
    ``variant="@acceleration"`` draws the runs with the acceleration held over each step
    (``summary.acceleration_hold``). Returns the methods that could not be drawn, or
    ``None`` if none could.
    """
    params = summary.parameters
    if variant:
        held = summary.acceleration_hold
        methods = held.methods if held is not None else {}
    else:
        methods = summary.methods
    names = params.get("joint_names") or []
    elbow_name = params.get("elbow", "right_e1")
    if elbow_name not in names:
        return None
    e = names.index(elbow_name)
    limits = params.get("limits", {})
    q_min = limits.get("q_min", [None] * len(names))[e]
    dq_max = limits.get("dq_max", [None] * len(names))[e]
    trajectories = {
        key[: key.index("/")].removesuffix(variant) + key[key.index("/") :]: value
        for key, value in trajectories.items()
        if "/" in key and (key[: key.index("/")].endswith(variant) if variant else "@" not in key)
    }
    present = [m for m in shown if f"{m}/t_sub" in trajectories or f"{m}/t" in trajectories]
    absent = [m for m in shown if m not in present]
    if not present:
        return None
    fig, axes = new_figure(width=11.0, height=6.0, nrows=2, ncols=2, sharex="col")
    contacts = []
    for method in present:
        entry = completed_run(methods, method)
        sub = f"{method}/t_sub" in trajectories
        t = trajectories[f"{method}/t_sub" if sub else f"{method}/t"]
        q = trajectories[f"{method}/q_sub" if sub else f"{method}/q"][:, e]
        dq = trajectories[f"{method}/dq_sub" if sub else f"{method}/dq"][:, e]
        impact = None if entry is None else entry.elbow_impact_velocity
        note = "never reaches the limit" if impact is None else f"impact {impact:.2f} rad/s"
        bounds_dt = float("nan") if entry is None else entry.bounds_dt
        label = f"{method} (bounds dt {bounds_dt:g} s): {note}"
        for column in (0, 1):
            axes[0, column].plot(t, q, color=method_color(method), lw=1.4, label=label)
            axes[1, column].plot(t, dq, color=method_color(method), lw=1.4)
        contact = None if entry is None else entry.elbow_contact_time
        if contact is not None:
            contacts.append(contact)
            k = min(int(np.searchsorted(t, contact)), len(t) - 1)
            q_dot = q_min if q_min is not None else q[k]
            dq_dot = -impact if impact is not None else dq[k]
            for column in (0, 1):
                axes[0, column].plot(contact, q_dot, "o", color=method_color(method), ms=5)
                axes[1, column].plot(contact, dq_dot, "o", color=method_color(method), ms=5)
    for column in (0, 1):
        if q_min is not None:
            axes[0, column].axhline(q_min, label=f"q_min = {q_min:g} rad", **LIMIT_STYLE)
        if dq_max is not None:
            axes[1, column].axhline(-dq_max, label=f"-dq_max = {-dq_max:g} rad/s", **LIMIT_STYLE)
        axes[0, column].set_ylabel("elbow q [rad]")
        axes[1, column].set_ylabel("elbow dq [rad/s]")
        axes[1, column].set_xlabel("time [s]")
        for ax in axes[:, column]:
            ax.grid(alpha=0.3)
    if contacts:
        start, stop = min(contacts) - 0.15, max(contacts) + 0.35
        axes[0, 1].set_xlim(start, stop)
        if q_min is not None:
            window = [
                trajectories[f"{m}/q_sub" if f"{m}/q_sub" in trajectories else f"{m}/q"][:, e]
                for m in present
            ]
            top = max(float(np.max(w)) for w in window)
            axes[0, 1].set_ylim(q_min - 0.04, min(top, q_min + 0.2))
    note = " (acceleration held over each step)" if variant else ""
    axes[0, 0].set_title(f"Fig. 5 {elbow_name}: whole run{note}", fontsize=10)
    axes[0, 1].set_title("around the first contact with q_min (dots)", fontsize=10)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[1, 0].legend(loc="lower right", fontsize=8)
    save(fig, path)
    return absent


def figure_4_errors(
    trajectories: dict, summary: JointSpaceResults, path: Path, joint: int = 0
) -> list[str] | None:
    """Fig. 4 with acceleration errors: the first joint's position in continuous time (each
    piece's parabola) over the whole run, and its distance to ``q_max`` near the limit, for
    every method of ``summary.acceleration_errors``. Returns the methods without a
    trajectory, or ``None`` if none has one."""
    run = summary.acceleration_errors
    if run is None:
        return None
    keys = {m: f"{m}@errors" for m in run.methods}
    present = [m for m, key in keys.items() if f"{key}/q_sub" in trajectories]
    if not present:
        return None
    q_max = summary.parameters.get("limits", {}).get("q_max", [None])[joint]
    fig, axes = new_figure(width=11.0, height=4.2, ncols=2)
    for method in present:
        key = keys[method]
        q_sub = trajectories[f"{key}/q_sub"][:, joint]
        dq_sub = trajectories[f"{key}/dq_sub"][:, joint]
        ddq_sub = trajectories[f"{key}/ddq_sub"][:, joint]
        t = trajectories[f"{key}/t"]
        t_sub = np.linspace(t[0], t[-1], len(q_sub))
        tc, qc = continuous_position(t_sub, q_sub, dq_sub, ddq_sub)
        measured = completed_run(run.methods, method)
        gap = None if measured is None else measured.first_joint_gap
        label = method if gap is None else f"{method}: max(q - q_max) = {num(-gap)} rad"
        style = {"color": method_color(method), "lw": 1.3}
        axes[0].plot(tc, qc, label=label, **style)
        if q_max is not None:
            axes[1].plot(tc, 1e3 * (qc - q_max), **style)
    if q_max is not None:
        axes[0].axhline(q_max, label=f"q_max {q_max:g} rad", **LIMIT_STYLE)
        axes[1].axhline(0.0, **LIMIT_STYLE)
        axes[1].set_ylim(-3.0, 1.0)
        axes[1].set_ylabel(f"q - q_max [mrad] ({VIOLATED})")
    axes[0].set_ylabel("q [rad]")
    for ax in axes:
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
    bound = run.bound[joint] if joint < len(run.bound) else float("nan")
    axes[0].set_title(
        f"Fig. 4 with errors |e(t)| <= {bound:g} rad/s$^2$ ({run.pieces} pieces per step)",
        fontsize=9,
    )
    axes[1].set_title(f"near the limit ({VIOLATED})", fontsize=9)
    axes[0].legend(loc="lower right", fontsize=8)
    save(fig, path)
    return [m for m in run.methods if m not in present]
