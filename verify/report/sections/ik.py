"""Differential IK on a velocity-commanded Panda: pink's and mink's limits against the exact
ones, a figure and a table per control rate."""

from __future__ import annotations

from controllers.scenarios.metrics import IKMetrics, MethodError
from verify.artifacts import registry
from verify.artifacts.scenarios import IKResults
from verify.formatting import ABSENT, num

from .. import ik_figures
from ..document import Section, Table
from ..inputs import missing
from .context import Context

#: ``(label, field of IKRunMetrics)``, in table order.
COLUMNS = (
    ("QP failures", "qp_failures"),
    ("first failing step", "first_failure_step"),
    ("max position violation [rad]", "max_position_violation"),
    ("max velocity violation [rad/s]", "max_velocity_violation"),
    ("max acceleration violation [rad/s^2]", "max_acceleration_violation"),
    ("max acceleration / limit", "max_acceleration_ratio"),
    ("chattering (joint-steps)", "chattering"),
    ("tracking error", "tracking_error"),
    ("step time median [ms]", "step_time_median_ms"),
)
#: How each method is labelled in the report.
LABELS = {
    "pink_defaults": "pink: ConfigurationLimit + VelocityLimit",
    "pink_acceleration": "pink: + AccelerationLimit",
    "mink_defaults": "mink: ConfigurationLimit (gain 0.95) + VelocityLimit",
    "boxes": "three boxes, Drake's DoDifferentialInverseKinematics formulation re-implemented",
    "pink_exact": "pink: PinkViabilityLimit alone",
    "mink_exact": "mink: MinkViabilityLimit alone",
}


def _run_table(ik: IKResults, run: str, task: str) -> Table:
    rows = []
    for name, entry in ik.methods.items():
        label = f"{name} ({LABELS.get(name, name)})"
        if isinstance(entry, MethodError):
            rows.append([label, f"error: {entry.error}"] + [ABSENT] * (len(COLUMNS) - 1))
        elif run in entry.runs:
            metrics = entry.runs[run]
            rows.append([label, *(num(metrics.value(key)) for _, key in COLUMNS)])
    unit = (
        "mean end-effector distance to the target [m]"
        if task == "reach"
        else ("RMS of q - clip(q_ref) [rad]")
    )
    return Table(
        ["method", *(label for label, _ in COLUMNS)],
        rows,
        f"Run `{run}`. Violations in the limit's units, 0 when none; accelerations are the "
        "command changes (v_k - v_{k-1}) / dt; chattering: sign changes of the acceleration "
        f"within 0.01 rad of a position limit; tracking error: {unit}. On a QP failure the "
        "configuration is held with zero velocity.",
    )


def _bars(ik: IKResults, rate: str) -> dict[str, tuple[int, float]]:
    """Per completed method, its QP failures and largest acceleration / limit at ``rate``."""
    found = {}
    for name in ik.methods:
        entry = ik.completed(name)
        if isinstance(entry, IKMetrics):
            runs = [r for key, r in entry.runs.items() if key.endswith(f"_{rate}")]
            if runs:
                failures = sum(r.qp_failures for r in runs)
                found[name] = (failures, max(r.max_acceleration_ratio for r in runs))
    return found


def section(ctx: Context) -> Section:
    section = Section("Differential IK: a velocity-commanded Panda in pink and mink")
    ik = ctx.inputs.ik
    if ik is None:
        return section.add(missing("this section", registry.IK, ctx.inputs))
    params = ik.parameters
    versions = params.get("versions", {})
    runs = params.get("runs", {})
    rates = params.get("rates", {})
    section.add(
        "Franka's Panda (example-robot-data URDF: pinocchio's model for pink "
        f"{versions.get('pin-pink')}, a MuJoCo model compiled from the same URDF without its "
        f"meshes for mink {versions.get('mink')}), position and velocity limits from the model, "
        "Franka's acceleration limits. Each step the method's QP gives a velocity command "
        "held over the step, q_{k+1} = q_k + dt v_k; both libraries' QPs are solved by daqp "
        f"{versions.get('daqp')} through qpsolvers, its primal tolerance 1e-9 "
        "(docs/ik_scenario.md says why). "
        f"Runs of {num(params.get('steps'))} steps"
        + (" (quick run)" if ik.quick else "")
        + ": `reach` drives the tool frame from the ready posture to targets out of reach, "
        f"moved every {num(params.get('target_period'))} steps; `limits` starts every joint "
        "0.2 rad inside a limit and drives its posture along a sine to 0.3 rad beyond it. The "
        "`boxes` method is three independent boxes on the command (one-step position, "
        "velocity, acceleration), the formulation of Drake's DoDifferentialInverseKinematics, "
        "re-implemented here as a pink limit (Drake is not run). The exact limits are "
        "core.velocity_bounds as one pink or mink limit."
    )
    traj = ctx.inputs.trajectories(registry.IK_TRAJECTORIES)
    for rate, dt in rates.items():
        run = f"limits_{rate}"
        if traj is None:
            section.add(missing("the figures", registry.IK_TRAJECTORIES, ctx.inputs))
        else:
            name = f"ik_{rate}.png"
            drawn = ik_figures.rate_figure(
                traj,
                run,
                tuple(ik.methods),
                params.get("limits", {}),
                dt,
                _bars(ik, rate),
                f"`{run}`: the joint whose command jumps most",
                ctx.fig_dir / name,
            )
            absent, joint = (None, 0) if drawn is None else drawn
            joint_name = (params.get("joint_names") or [])[joint : joint + 1] or [f"{joint}"]
            section.add(
                *ctx.trajectory_figure(
                    name,
                    absent,
                    f"Run `{run}`",
                    f"Run `{run}` (dt = {num(dt)} s), {joint_name[0]} (whose command jumps most "
                    "under the first method): its position beyond the nearest limit (from "
                    f"{num(-ik_figures.POSITION_FLOOR)} rad inside), its velocity command and the "
                    "command change per step "
                    f"(the axis spans {num(ik_figures.ACCELERATION_SPAN)} acceleration limits; "
                    "larger jumps leave it). Below, per method at this rate (both tasks): the QP "
                    "failures and the largest acceleration in multiples of its limit (log "
                    "axis, dashed: the limit).",
                )
            )
        for task in ("reach", "limits"):
            if f"{task}_{rate}" in runs:
                section.add(_run_table(ik, f"{task}_{rate}", task))
    return section
