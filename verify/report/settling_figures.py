"""The settling figure: Fig. 4's first joint and one Panda joint at their limits.

Two columns, one per scenario, from their trajectory files (``f"{method}/{field}"`` for
Fig. 4, ``f"limits/{method}/{field}"`` for the Panda's ``limits`` run): the position in
continuous time as the distance beyond the limit the joint approaches [mrad] (each step's
parabola, eq. (5)), the velocity and the held acceleration, from shortly before the first
contact to the end of the run.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .jerk_figures import beyond, color
from .style import LIMIT_STYLE, new_figure, save
from .trajectories import VIOLATED, continuous_position

#: The position axis [mrad beyond the limit]: chattering and creeping show, the approach
#: leaves it below.
ZOOM_MRAD = (-1.0, 0.25)
#: Time drawn before the earliest first contact [s].
BEFORE_CONTACT = 0.1
#: Line widths: the chattering exact bounds thin and underneath, the others over them.
WIDTH = {"viability": 0.7, "jerk_viability": 0.7}


@dataclass(frozen=True)
class Panel:
    """One column: a joint of one scenario's runs.

    Attributes:
        title: The column's title.
        methods: The methods asked for.
        series: Per method that has a trajectory, ``(t, q, dq, ddq)`` of the joint.
        limits: The scenario's limits (lists per joint, as in the artifacts).
        joint: The joint's index.
        contact: The earliest first contact of the methods drawn [s] (``None``: none).
    """

    title: str
    methods: tuple[str, ...]
    series: dict[str, tuple[np.ndarray, ...]]
    limits: dict
    joint: int
    contact: float | None

    @property
    def absent(self) -> list[str]:
        """The methods asked for without a trajectory."""
        return [m for m in self.methods if m not in self.series]


def joint_series(trajectories: dict, prefix: str, methods, joint: int) -> dict:
    """``(t, q, dq, ddq)`` of ``joint`` per method of ``methods`` that has them under
    ``f"{prefix}{method}/{field}"``."""
    series = {}
    for method in methods:
        keys = [f"{prefix}{method}/{f}" for f in ("t", "q", "dq", "ddq")]
        if all(k in trajectories for k in keys):
            t, q, dq, ddq = (np.asarray(trajectories[k]) for k in keys)
            series[method] = (t, q[:, joint], dq[:, joint], ddq[:, joint])
    return series


def _approached(panel: Panel) -> tuple[float, float]:
    """``(limit, sign)`` of the limit the joint ends nearest to (the first method's end)."""
    q_end = next(iter(panel.series.values()))[1][-1]
    q_min, q_max = panel.limits["q_min"][panel.joint], panel.limits["q_max"][panel.joint]
    return (q_max, 1.0) if q_max - q_end <= q_end - q_min else (q_min, -1.0)


def settling_figure(panels: list[Panel], path: Path) -> bool:
    """Draw ``panels`` side by side (module docstring); ``False`` if none has a series."""
    panels = [p for p in panels if p.series]
    if not panels:
        return False
    fig, axes = new_figure(width=5.5 * len(panels), height=7.0, nrows=3, ncols=len(panels))
    axes = np.asarray(axes).reshape(3, len(panels))
    for column, panel in zip(axes.T, panels, strict=True):
        approached = _approached(panel)
        for method, (t, q, dq, ddq) in panel.series.items():
            tc, qc = continuous_position(t, q, dq, ddq)
            # the settling methods on top: they rest where the others also sit at times
            layer = 3 if method.endswith("_settle") else 1 + (method not in WIDTH)
            style = {"color": color(method), "lw": WIDTH.get(method, 1.4), "zorder": layer}
            column[0].plot(tc, beyond(qc, approached), label=method, **style)
            column[1].plot(t, dq, **style)
            column[2].step(t[:-1], ddq, where="post", **style)
        j = panel.joint
        column[0].axhline(0.0, zorder=0.5, **LIMIT_STYLE)  # under a joint resting on it
        column[0].set_ylim(*ZOOM_MRAD)
        column[0].set_ylabel(f"beyond the limit [mrad]\n({VIOLATED})")
        column[1].set_ylabel("dq [rad/s]")
        column[2].set_ylabel("ddq [rad/s$^2$]")
        for key in ("ddq_min", "ddq_max"):
            column[2].axhline(panel.limits[key][j], **LIMIT_STYLE)
        end = max(float(s[0][-1]) for s in panel.series.values())
        if panel.contact is not None:
            for axis in column:
                axis.set_xlim(panel.contact - BEFORE_CONTACT, end)
        for axis in column:
            axis.grid(alpha=0.3)
        column[2].set_xlabel("time [s]")
        column[0].set_title(panel.title, fontsize=10)
        column[0].legend(fontsize=7)
    save(fig, path)
    return True
