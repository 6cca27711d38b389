"""Figures in the (q, dq) plane, computed by core: Fig. 1 and Fig. 3 of the paper."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from core import JointLimits
from core.paper import Region, max_viable_velocity, min_viable_velocity
from verify import paper
from verify.studies.regions import REGION_LABELS, region_map

from .style import LIMIT_STYLE, method_color, new_figure, save

REGION_COLORS = {
    Region.UNREACHABLE: "#d9d9d9",
    Region.NOT_VIABLE: "#636363",
    Region.POSITION: "#fdae61",
    Region.VELOCITY: "#abd9e9",
    Region.ACCELERATION: "#ffffbf",
    Region.VIABILITY: "#d7191c",
}


def naive_velocity_limit(q: np.ndarray, limits: JointLimits, dt: float) -> np.ndarray:
    """Largest velocity at which eq. (2) with step ``dt`` still admits an acceleration.

    Eq. (2)'s upper position bound meets ``-ddq_max`` when
    ``q + dt dq - dt^2 ddq_max / 2 = q_max``, so it implies
    ``dq <= (q_max - q) / dt + ddq_max dt / 2`` (and the velocity limit).
    """
    return np.minimum((limits.q_max - q) / dt + limits.ddq_max * dt / 2.0, limits.dq_max)


def braking_velocity_limit(q: np.ndarray, limits: JointLimits, dt: float) -> np.ndarray:
    """Largest velocity at which the braking-distance heuristic still admits an acceleration.

    Its bound ``(sqrt(2 ddq_max (q_max - q)) - dq) / dt`` meets ``-ddq_max`` at
    ``dq = sqrt(2 ddq_max (q_max - q)) + ddq_max dt``; eq. (2)'s limit also applies.
    """
    braking = max_viable_velocity(q, limits) + limits.ddq_max * dt
    return np.minimum(braking, naive_velocity_limit(q, limits, dt))


def _mirror(curve, q: np.ndarray, limits: JointLimits, dt: float):
    """Lower branch of an upper velocity-limit curve: the joint mirrored about the centre."""
    centre = 0.5 * (limits.q_min + limits.q_max)
    return -curve(2.0 * centre - q, limits, dt)


def figure_1(
    path: Path, limits: JointLimits = paper.FIG1.limits, dt: float = paper.FIG1.dt
) -> None:
    """Fig. 1: limits, viability boundary (8)-(9), implicit position-acceleration boundary."""
    q = np.linspace(limits.q_min[0], limits.q_max[0], 801)
    fig, ax = new_figure(width=9.5)
    dq_max = limits.dq_max[0]
    ax.plot(
        [q[0], q[-1], q[-1], q[0], q[0]],
        [-dq_max, -dq_max, dq_max, dq_max, -dq_max],
        label="position/velocity limits (3)",
        **LIMIT_STYLE,
    )
    ax.plot(q, max_viable_velocity(q, limits), color="#1f77b4", lw=2, label="viability (8)-(9)")
    ax.plot(q, min_viable_velocity(q, limits), color="#1f77b4", lw=2)
    implicit = np.sqrt(2.0 * limits.ddq_max[0] * (q - limits.q_min[0]))
    ax.plot(q, implicit, color="#2ca02c", lw=1.5, label="implicit position-acceleration")
    ax.plot(q, -implicit[::-1], color="#2ca02c", lw=1.5)
    curves = [("braking", braking_velocity_limit, dt, f"braking distance, step {dt:g} s")]
    for factor in (1, 2, 5, 20):
        method = "naive" if factor == 1 else f"naive_x{factor}"
        curves.append(
            (method, naive_velocity_limit, factor * dt, f"eq. (2), step {factor * dt:g} s")
        )
    for method, curve, step, label in curves:
        style = {"color": method_color(method), "lw": 1}
        ax.plot(q, curve(q, limits, step), label=label, **style)
        ax.plot(q, _mirror(curve, q, limits, step), **style)
    ax.set_ylim(-1.1 * dq_max, 1.1 * dq_max)
    ax.set_xlabel("q [rad]")
    ax.set_ylabel("dq [rad/s]")
    ax.set_title(
        f"State space, q in [{limits.q_min[0]:g}, {limits.q_max[0]:g}] rad, "
        f"dq_max {dq_max:g} rad/s, ddq_max {limits.ddq_max[0]:g} rad/s$^2$"
    )
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    save(fig, path)


def figure_3(
    path: Path, limits: JointLimits = paper.FIG3.limits, dt: float = paper.FIG3.dt
) -> None:
    """Fig. 3: which upper bound is active over the feasible states."""
    q, dq, region = region_map(limits, dt)
    fig, ax = new_figure()
    cmap = ListedColormap([REGION_COLORS[r] for r in Region])
    ax.pcolormesh(q, dq, region, cmap=cmap, vmin=-0.5, vmax=len(Region) - 0.5, shading="auto")
    ax.legend(
        handles=[Patch(color=REGION_COLORS[r], label=REGION_LABELS[r]) for r in Region],
        loc="lower left",
        fontsize=8,
    )
    ax.set_xlabel("q [rad]")
    ax.set_ylabel("dq [rad/s]")
    ax.set_title(
        f"Active upper bound (Algorithm 3), q in [{limits.q_min[0]:g}, {limits.q_max[0]:g}] rad, "
        f"dq_max {limits.dq_max[0]:g}, ddq_max {limits.ddq_max[0]:g}, dt {dt:g} s",
        fontsize=9,
    )
    save(fig, path)


def robust_kernel_limits(limits: JointLimits, acc_error: float) -> JointLimits:
    """Limits whose ``Vc`` (eq. (10)) is the robust kernel ``K_E``: the braking toward
    ``q_max`` is ``|ddq_min| - E`` and toward ``q_min`` it is ``ddq_max - E``
    (``docs/robust_bounds.md``, section 2)."""
    return limits.with_acc_limits(
        limits.ddq_max - acc_error, np.asarray(limits.ddq_min) + acc_error
    )


def figure_robust_kernel(
    path: Path, fractions, limits: JointLimits = paper.FIG4.limits, zoom: float = 0.4
) -> None:
    """``Vc`` and ``K_E`` for each ``E = fraction ddq_max``: the whole state box (left) and
    the last ``zoom`` rad before ``q_max`` (right), where the two differ."""
    fig, axes = new_figure(width=11.0, height=4.2, ncols=2)
    q_min, q_max, dq_max = limits.q_min[0], limits.q_max[0], limits.dq_max[0]
    ranges = (np.linspace(q_min, q_max, 1601), np.linspace(q_max - zoom, q_max, 801))
    colors = ("#d62728", "#9467bd", "#8c564b")
    for ax, q in zip(axes, ranges, strict=True):
        ax.plot(
            [q[0], q[-1], q[-1], q[0], q[0]],
            [-dq_max, -dq_max, dq_max, dq_max, -dq_max],
            label="limits (3)",
            **LIMIT_STYLE,
        )
        ax.plot(q, max_viable_velocity(q, limits), color="#1f77b4", lw=2, label="Vc, eq. (10)")
        ax.plot(q, min_viable_velocity(q, limits), color="#1f77b4", lw=2)
        for fraction, color in zip(fractions, colors, strict=False):
            robust = robust_kernel_limits(limits, fraction * limits.ddq_max[0])
            label = f"K_E, E = {fraction:.0%} of ddq_max"
            ax.plot(q, max_viable_velocity(q, robust), color=color, lw=1.3, ls="--", label=label)
            ax.plot(q, min_viable_velocity(q, robust), color=color, lw=1.3, ls="--")
        ax.set_xlabel("q [rad]")
        ax.set_ylabel("dq [rad/s]")
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-1.1 * dq_max, 1.1 * dq_max)
    axes[1].set_ylim(0.0, 1.1 * dq_max)
    axes[0].set_title(
        f"Fig. 4 joint: q in [{q_min:g}, {q_max:g}] rad, dq_max {dq_max:g} rad/s, "
        f"ddq_max {limits.ddq_max[0]:g} rad/s$^2$",
        fontsize=9,
    )
    axes[1].set_title(f"the last {zoom:g} rad before q_max (upper boundary)", fontsize=9)
    axes[1].legend(loc="lower left", fontsize=8)
    save(fig, path)
