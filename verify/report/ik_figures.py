"""The differential-IK scenario's figure, one per control rate, from ``ik_trajectories.npz``.

Keys are ``f"{run}/{method}/{field}"`` (fields ``q`` ``(N + 1, n)``, ``v`` ``(N, n)``,
``failed``, ``step_time``). The command is held over each step, so the position is linear
between samples and the acceleration is the command change ``(v_k - v_{k-1}) / dt``, drawn as
held steps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .style import LIMIT_STYLE, new_figure, save

#: Each method's colour.
IK_COLORS = {
    "pink_defaults": "#d62728",
    "pink_acceleration": "#ff7f0e",
    "mink_defaults": "#8c564b",
    "boxes": "#9467bd",
    "pink_exact": "#1f77b4",
    "mink_exact": "#2ca02c",
}
#: The acceleration axis spans this many acceleration limits (larger jumps leave it).
ACCELERATION_SPAN = 3.0
#: The position axis starts this far inside the limit [rad].
POSITION_FLOOR = -0.5


def _present(trajectories: dict, run: str, methods) -> list[str]:
    return [m for m in methods if f"{run}/{m}/q" in trajectories and f"{run}/{m}/v" in trajectories]


def jumping_joint(trajectories: dict, run: str, method: str, limits: dict, dt: float) -> int:
    """The joint whose command changes most, in multiples of its acceleration limit, in
    ``run`` under ``method``."""
    a = np.diff(trajectories[f"{run}/{method}/v"], axis=0, prepend=0.0) / dt
    return int(np.argmax((np.abs(a) / np.asarray(limits["ddq_max"])).max(axis=0)))


def rate_figure(
    trajectories: dict,
    run: str,
    methods,
    limits: dict,
    dt: float,
    bars: dict[str, tuple[int, float]],
    title: str,
    path: Path,
) -> tuple[list[str], int] | None:
    """Position beyond the nearest limit, velocity and acceleration of the joint of ``run``
    whose command jumps most under the first method present (:func:`jumping_joint`),
    one line per method; below, per method, ``bars``: its QP failures and its largest
    acceleration in multiples of the limit at this rate. Returns the methods without a
    trajectory and the joint drawn, or ``None`` if none had one (nothing drawn)."""
    present = _present(trajectories, run, methods)
    if not present:
        return None
    joint = jumping_joint(trajectories, run, present[0], limits, dt)
    q_min, q_max = limits["q_min"][joint], limits["q_max"][joint]
    fig, axes = new_figure(width=8.0, height=9.0, nrows=4)
    for method in present:
        q = trajectories[f"{run}/{method}/q"][:, joint]
        v = trajectories[f"{run}/{method}/v"][:, joint]
        t = dt * np.arange(q.shape[0])
        a = np.diff(v, prepend=0.0) / dt
        beyond = np.maximum(q - q_max, q_min - q)
        color = IK_COLORS.get(method, "#7f7f7f")
        axes[0].plot(t, beyond, color=color, lw=1.0, label=method)
        axes[1].step(t[:-1], v, where="post", color=color, lw=1.0)
        axes[2].step(t[:-1], a, where="post", color=color, lw=0.8)
    axes[0].axhline(0.0, **LIMIT_STYLE)
    axes[0].set_ylim(bottom=POSITION_FLOOR)
    axes[0].set_ylabel("beyond the nearest limit [rad]")
    dq_max, ddq_max = limits["dq_max"][joint], limits["ddq_max"][joint]
    for axis, value in ((axes[1], dq_max), (axes[2], ddq_max)):
        axis.axhline(value, **LIMIT_STYLE)
        axis.axhline(-value, **LIMIT_STYLE)
    axes[2].set_ylim(-ACCELERATION_SPAN * ddq_max, ACCELERATION_SPAN * ddq_max)
    axes[1].set_ylabel("v [rad/s]")
    axes[2].set_ylabel("(v_k - v_{k-1}) / dt [rad/s$^2$]")
    axes[2].set_xlabel("time [s]")
    for axis in axes[:3]:
        axis.grid(alpha=0.3)
    axes[0].set_title(title, fontsize=10)
    axes[0].legend(fontsize=7, ncol=3)
    _bars(axes[3], bars)
    save(fig, path)
    return [m for m in methods if m not in present], joint


def _bars(axis, bars: dict[str, tuple[int, float]]) -> None:
    """QP failures (left axis) and the largest acceleration / limit (right axis, log)."""
    names = list(bars)
    x = np.arange(len(names))
    failures = [bars[n][0] for n in names]
    ratios = [bars[n][1] for n in names]
    axis.bar(x - 0.2, failures, 0.4, color="#7f7f7f", label="QP failures")
    axis.set_ylabel("QP failures")
    axis.set_xticks(x, names, fontsize=7)
    right = axis.twinx()
    right.bar(x + 0.2, ratios, 0.4, color=[IK_COLORS.get(n, "#7f7f7f") for n in names])
    right.set_yscale("log")
    right.axhline(1.0, **LIMIT_STYLE)
    right.set_ylabel("max |acceleration| / limit")
    axis.set_title("grey: QP failures; coloured: largest acceleration / limit", fontsize=8)
