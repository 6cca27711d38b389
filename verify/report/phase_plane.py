"""Figures in the (q, dq) plane: Fig. 1, Fig. 3 and the robust kernel, drawn from the curves
and the grid of ``regions.json`` (:mod:`verify.studies.regions` computes them)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from verify.artifacts.regions import Branches, RegionGrid, RobustKernels, StateSpace

from .style import LIMIT_STYLE, method_color, new_figure, save

#: The colour of each region of Fig. 3, by name.
REGION_COLORS = {
    "UNREACHABLE": "#d9d9d9",
    "NOT_VIABLE": "#636363",
    "POSITION": "#fdae61",
    "VELOCITY": "#abd9e9",
    "ACCELERATION": "#ffffbf",
    "VIABILITY": "#d7191c",
}
#: The legend of Fig. 1's curves other than eq. (2)'s.
HEURISTIC_LABELS = {
    "braking": "braking distance",
    "decre": "Decre et al. [6] (reconstructed)",
}
ROBUST_KERNEL_COLORS = ("#d62728", "#9467bd", "#8c564b")


def _box(ax, q: np.ndarray, dq_max: float, label: str) -> None:
    """The position/velocity limits (3) as a rectangle."""
    ax.plot(
        [q[0], q[-1], q[-1], q[0], q[0]],
        [-dq_max, -dq_max, dq_max, dq_max, -dq_max],
        label=label,
        **LIMIT_STYLE,
    )


def _plot_branches(ax, q: np.ndarray, branches: Branches, label: str | None = None, **style):
    ax.plot(q, branches.upper, label=label, **style)
    ax.plot(q, branches.lower, **style)


def figure_1(data: StateSpace, path: Path) -> None:
    """Fig. 1: limits, viability boundary (8)-(9), implicit position-acceleration boundary."""
    joint, q = data.joint, np.asarray(data.q)
    fig, ax = new_figure(width=9.5)
    _box(ax, q, joint.dq_max, "position/velocity limits (3)")
    _plot_branches(ax, q, data.viability, "viability (8)-(9)", color="#1f77b4", lw=2)
    _plot_branches(ax, q, data.implicit, "implicit position-acceleration", color="#2ca02c", lw=1.5)
    for h in data.heuristics:
        what = HEURISTIC_LABELS.get(h.method, "eq. (2)")
        style = {"color": method_color(h.method), "lw": 1}
        if h.method == "decre":
            style |= {"lw": 1.5, "linestyle": ":"}
        _plot_branches(ax, q, h.velocity, f"{what}, step {h.step:g} s", **style)
    ax.set_ylim(-1.1 * joint.dq_max, 1.1 * joint.dq_max)
    ax.set_xlabel("q [rad]")
    ax.set_ylabel("dq [rad/s]")
    ax.set_title(
        f"State space, q in [{joint.q_min:g}, {joint.q_max:g}] rad, "
        f"dq_max {joint.dq_max:g} rad/s, ddq_max {joint.ddq_max:g} rad/s$^2$"
    )
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    save(fig, path)


def figure_3(grid: RegionGrid, path: Path) -> None:
    """Fig. 3: which upper bound is active over the feasible states."""
    joint = grid.joint
    fig, ax = new_figure()
    kinds = sorted(grid.kinds, key=lambda k: k.code)
    cmap = ListedColormap([REGION_COLORS[k.name] for k in kinds])
    ax.pcolormesh(
        np.asarray(grid.q),
        np.asarray(grid.dq),
        np.asarray(grid.region),
        cmap=cmap,
        vmin=-0.5,
        vmax=len(kinds) - 0.5,
        shading="auto",
    )
    ax.legend(
        handles=[Patch(color=REGION_COLORS[k.name], label=k.label) for k in kinds],
        loc="lower left",
        fontsize=8,
    )
    ax.set_xlabel("q [rad]")
    ax.set_ylabel("dq [rad/s]")
    ax.set_title(
        f"Active upper bound (Algorithm 3), q in [{joint.q_min:g}, {joint.q_max:g}] rad, "
        f"dq_max {joint.dq_max:g}, ddq_max {joint.ddq_max:g}, dt {joint.dt:g} s",
        fontsize=9,
    )
    save(fig, path)


def figure_robust_kernel(data: RobustKernels, path: Path) -> None:
    """``Vc`` and ``K_E`` for each error of ``data``: the whole state box (left) and the last
    ``data.zoom`` rad before ``q_max`` (right), where the two differ."""
    joint = data.joint
    fig, axes = new_figure(width=11.0, height=4.2, ncols=2)
    for ax, panel in zip(axes, data.panels, strict=True):
        q = np.asarray(panel.q)
        _box(ax, q, joint.dq_max, "limits (3)")
        _plot_branches(ax, q, panel.viability, "Vc, eq. (10)", color="#1f77b4", lw=2)
        for robust, color in zip(panel.robust, ROBUST_KERNEL_COLORS, strict=False):
            label = f"K_E, E = {robust.fraction:.0%} of ddq_max"
            _plot_branches(ax, q, robust.velocity, label, color=color, lw=1.3, ls="--")
        ax.set_xlabel("q [rad]")
        ax.set_ylabel("dq [rad/s]")
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-1.1 * joint.dq_max, 1.1 * joint.dq_max)
    axes[1].set_ylim(0.0, 1.1 * joint.dq_max)
    axes[0].set_title(
        f"Fig. 4 joint: q in [{joint.q_min:g}, {joint.q_max:g}] rad, dq_max {joint.dq_max:g} "
        f"rad/s, ddq_max {joint.ddq_max:g} rad/s$^2$",
        fontsize=9,
    )
    axes[1].set_title(f"the last {data.zoom:g} rad before q_max (upper boundary)", fontsize=9)
    axes[1].legend(loc="lower left", fontsize=8)
    save(fig, path)
