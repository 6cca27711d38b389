"""Algorithm 4 on the Baxter arm: the acceleration limits estimated from torque limits."""

from __future__ import annotations

from verify.artifacts import registry
from verify.formatting import num, seconds, yes_no

from ..document import Section, Table
from ..inputs import missing
from .context import Context

LABELS = {"used": "limits used by the scenario", "urdf_effort_limits": "URDF effort limits"}


def section(ctx: Context) -> Section:
    section = Section("Algorithm 4: acceleration limits from torque limits")
    ts = ctx.inputs.task_space
    if ts is None or not ts.algorithm4:
        return section.add(missing("Algorithm 4", registry.TASK_SPACE, ctx.inputs))
    runs = list(ts.algorithm4.items())
    section.add(
        Table(
            ["torque limits", "samples N", "time", "workers", "from cache", "empty joints"],
            [
                [
                    LABELS.get(label, label),
                    f"{e.samples:,}",
                    seconds(e.seconds),
                    num(e.workers),
                    yes_no(e.from_cache),
                    ", ".join(e.empty_joints) or "none",
                ]
                for label, e in runs
            ],
            "Algorithm 4 runs (an empty joint has lower bound > upper bound: its torque limit "
            "cannot hold it in part of the sampled state box).",
        )
    )
    short = {label: "used" if label == "used" else "URDF" for label, _ in runs}
    header = ["joint"]
    for label, _ in runs:
        header += [
            f"tau_max [N m] ({short[label]})",
            f"lb [rad/s^2] ({short[label]})",
            f"ub [rad/s^2] ({short[label]})",
        ]
    header.append("empty")
    body = []
    for joint in runs[0][1].lb:
        row = [joint]
        for _, e in runs:
            row += [num(e.tau_max.get(joint)), num(e.lb.get(joint)), num(e.ub.get(joint))]
        empty = [short[label] for label, e in runs if joint in e.empty_joints]
        body.append([*row, ", ".join(empty) or "no"])
    section.add(Table(header, body, "Per joint: the estimated acceleration interval."))
    overrides = ts.parameters.get("torque_limit_overrides")
    if overrides:
        section.add(
            f"The task-space scenario's choice: torque limits {overrides} instead of the URDF's, "
            "so that no joint's interval is empty (gravity at the shoulder exceeds the URDF "
            "limit in part of the state box); the same limits enter Algorithm 4 and the QP."
        )
    return section
