"""The jerk-limited scenarios' figures, drawn from ``joint_space_jerk_trajectories.npz`` and
``fr3_trajectories.npz``.

Keys are ``f"{run}/{method}/{field}"`` (fields ``t, q, dq, ddq, lb, ub``). Positions are drawn
in continuous time (each step's parabola), accelerations as held steps, and the jerk as the
finite difference the robot's interface checks, ``(a_k - a_{k-1}) / dt``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .style import LIMIT_STYLE, method_color, new_figure, save
from .trajectories import VIOLATED, continuous_position

#: Colours of the methods that only this scenario has (the others keep the report's).
JERK_COLORS = {
    "viability_jerk_clip": "#ff7f0e",
    "viability_x2_jerk_clip": "#e377c2",
    "viability_x5_jerk_clip": "#8c564b",
    "rate_limiter": "#7f7f7f",
    "klimits": "#bcbd22",
    "klimits_hard_limits": "#dbdb8d",
    "ruckig": "#9467bd",
    "jerk_viability": "#2ca02c",
    "jerk_viability_x2": "#17becf",
    "jerk_viability_settle": "#e6550d",
    "jerk_viability_constant_velocity": "#d62728",
    "franka_limit_rate": "#1f77b4",
}


def color(method: str) -> str:
    return JERK_COLORS.get(method, method_color(method))


def _series(trajectories: dict, run: str, method: str, joint: int):
    get = trajectories.get
    keys = [f"{run}/{method}/{f}" for f in ("t", "q", "dq", "ddq")]
    if any(get(k) is None for k in keys):
        return None
    t, q, dq, ddq = (trajectories[k] for k in keys)
    return t, q[:, joint], dq[:, joint], ddq[:, joint]


#: The position axes near a limit: beyond it in mrad, from this far inside to this far out.
ZOOM_MRAD = (-120.0, 12.0)


def _approached_limit(trajectories: dict, run: str, methods, limits: dict, joint: int):
    """``(limit, sign)`` of the position limit ``joint`` ends nearest to (first method's last
    sample); ``sign`` is +1 for ``q_max``, -1 for ``q_min``; ``None`` without limits."""
    q_min, q_max = limits.get("q_min"), limits.get("q_max")
    if q_min is None or q_max is None:
        return None
    end = trajectories[f"{run}/{methods[0]}/q"][-1, joint]
    if abs(q_max[joint] - end) <= abs(end - q_min[joint]):
        return q_max[joint], 1.0
    return q_min[joint], -1.0


def beyond(q, approached) -> np.ndarray:
    """Position beyond the approached limit [mrad] (positive: violated)."""
    limit, sign = approached
    return 1e3 * sign * (np.asarray(q) - limit)


def _limit(axis, values, joint: int, both: bool = False) -> None:
    if values is None or joint >= len(values):
        return
    axis.axhline(values[joint], **LIMIT_STYLE)
    if both:
        axis.axhline(-values[joint], **LIMIT_STYLE)


def trajectories_figure(
    trajectories: dict,
    run: str,
    methods,
    limits: dict,
    joint: int,
    title: str,
    path: Path,
    zoom: bool = False,
) -> list[str] | None:
    """q, dq, ddq and jerk of ``joint`` over time, one line per method; with ``zoom`` the
    position is drawn as the distance beyond the limit it approaches, in mrad. Returns the
    methods without a trajectory, or ``None`` if none had one (nothing drawn)."""
    present = [m for m in methods if _series(trajectories, run, m, joint) is not None]
    if not present:
        return None
    approached = _approached_limit(trajectories, run, present, limits, joint) if zoom else None
    fig, axes = new_figure(width=7.5, height=8.0, nrows=4, sharex=True)
    for method in present:
        t, q, dq, ddq = _series(trajectories, run, method, joint)
        tc, qc = continuous_position(t, q, dq, ddq)
        dt = t[1] - t[0]
        jerk = np.diff(np.concatenate([[0.0], ddq])) / dt
        shown = qc if approached is None else beyond(qc, approached)
        axes[0].plot(tc, shown, color=color(method), lw=1.2, label=method)
        axes[1].plot(t, dq, color=color(method), lw=1.2)
        axes[2].step(t[:-1], ddq, where="post", color=color(method), lw=1.0)
        axes[3].step(t[:-1], jerk, where="post", color=color(method), lw=0.8)
    if approached is None:
        for key in ("q_min", "q_max"):
            _limit(axes[0], limits.get(key), joint)
        axes[0].set_ylabel("q [rad]")
    else:
        axes[0].axhline(0.0, **LIMIT_STYLE)
        axes[0].set_ylim(*ZOOM_MRAD)
        axes[0].set_ylabel(f"beyond the limit [mrad] ({VIOLATED})")
    _limit(axes[1], limits.get("dq_max"), joint, both=True)
    _limit(axes[2], limits.get("ddq_max"), joint)
    _limit(axes[2], limits.get("ddq_min"), joint)
    _limit(axes[3], limits.get("dddq_max"), joint, both=True)
    for axis, label in zip(
        axes[1:], ("dq [rad/s]", "ddq [rad/s$^2$]", "jerk [rad/s$^3$]"), strict=True
    ):
        axis.set_ylabel(label)
    for axis in axes:
        axis.grid(alpha=0.3)
    axes[3].set_xlabel("time [s]")
    axes[0].set_title(title, fontsize=10)
    axes[0].legend(fontsize=7, ncol=2)
    save(fig, path)
    return [m for m in methods if m not in present]


def phase_figure(
    trajectories: dict, run: str, methods, limits: dict, joint: int, title: str, path: Path
) -> list[str] | None:
    """Phase portraits of ``joint``: (distance beyond the limit it approaches [mrad], dq) and
    (dq, ddq), one line per method; returns the methods without a trajectory, or ``None`` if
    none had one."""
    present = [m for m in methods if _series(trajectories, run, m, joint) is not None]
    approached = present and _approached_limit(trajectories, run, present, limits, joint)
    if not approached:
        return None
    fig, axes = new_figure(width=8.0, height=4.0, ncols=2)
    for method in present:
        t, q, dq, ddq = _series(trajectories, run, method, joint)
        # Sampled densely within each step, so an overshoot between samples shows.
        tc, qc = continuous_position(t, q, dq, ddq)
        axes[0].plot(beyond(qc, approached), np.interp(tc, t, dq), color=color(method), lw=1.0,
                     label=method)  # fmt: skip
        axes[1].plot(dq[:-1], ddq, color=color(method), lw=0.8)
    axes[0].axvline(0.0, **LIMIT_STYLE)
    axes[0].set_xlim(*ZOOM_MRAD)
    axes[0].set_xlabel(f"beyond the limit [mrad] ({VIOLATED})")
    axes[0].set_ylabel("dq [rad/s]")
    axes[1].set_xlabel("dq [rad/s]")
    axes[1].set_ylabel("ddq [rad/s$^2$]")
    for axis in axes:
        axis.grid(alpha=0.3)
    axes[0].set_title(title, fontsize=10)
    axes[0].legend(fontsize=7)
    save(fig, path)
    return [m for m in methods if m not in present]


#: The envelope figure's margins around the runs drawn: position [rad], velocity [rad/s].
ENVELOPE_PAD = (0.05, 0.3)
#: Line styles of the envelope figure's methods, in order: lines that coincide stay apart.
PEER_LINES = ("-", "-", "--", "-.", ":")


def envelope_figure(
    trajectories: dict, run: str, methods, joint: int, title: str, path: Path
) -> list[str] | None:
    """Velocity against position of ``joint`` at the samples, one line per method (the first
    wider, the others in :data:`PEER_LINES`), under the velocity envelope (``envelope/q``,
    ``envelope/upper``, ``envelope/lower`` of the arrays, dashed), the axes around the runs
    (:data:`ENVELOPE_PAD`). Returns the methods without a trajectory, or ``None`` if none had
    one or the envelope is absent (nothing drawn)."""
    present = [m for m in methods if _series(trajectories, run, m, joint) is not None]
    keys = [f"envelope/{k}" for k in ("q", "upper", "lower")]
    if not present or any(k not in trajectories for k in keys):
        return None
    q_env, upper, lower = (trajectories[k][:, joint] for k in keys)
    fig, axis = new_figure(width=7.5, height=4.5)
    on_top = len(present) + 1
    axis.plot(q_env, upper, **LIMIT_STYLE, label="envelope", zorder=on_top)
    axis.plot(q_env, lower, **LIMIT_STYLE, zorder=on_top)
    q_all, dq_all = [], []
    for index, method in enumerate(present):  # the first method wider, the others styled apart
        _, q, dq, _ = _series(trajectories, run, method, joint)
        width = 2.5 if index == 0 else 1.2
        style = PEER_LINES[index % len(PEER_LINES)]
        axis.plot(
            q, dq, style, color=color(method), lw=width, label=method, zorder=len(present) - index
        )
        q_all.append(q)
        dq_all.append(dq)
    q_cat, dq_cat = np.concatenate(q_all), np.concatenate(dq_all)
    axis.set_xlim(q_cat.min() - ENVELOPE_PAD[0], q_cat.max() + ENVELOPE_PAD[0])
    axis.set_ylim(dq_cat.min() - ENVELOPE_PAD[1], dq_cat.max() + ENVELOPE_PAD[1])
    axis.set_xlabel("q [rad]")
    axis.set_ylabel("dq [rad/s]")
    axis.grid(alpha=0.3)
    axis.set_title(title, fontsize=10)
    axis.legend(fontsize=7)
    save(fig, path)
    return [m for m in methods if m not in present]
