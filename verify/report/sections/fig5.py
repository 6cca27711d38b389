"""Fig. 5: the task-space torque controller, per bounds method, torque or acceleration held."""

from __future__ import annotations

from verify.artifacts import registry
from verify.formatting import ABSENT, num

from .. import trajectories
from ..document import Figure, Section
from ..inputs import missing
from .context import Context
from .methods import SETTLING_COLUMNS, method_table

TASK_SPACE_COLUMNS = (
    ("bounds dt [s]", "bounds_dt"),
    ("elbow impact velocity [rad/s]", "elbow_impact_velocity"),
    ("elbow contact time [s]", "elbow_contact_time"),
    ("max position violation [rad]", "max_position_violation"),
    ("max velocity violation [rad/s]", "max_velocity_violation"),
    ("final ee error", "final_ee_error"),
    ("repaired bounds", "repaired_bounds"),
    ("solver failures", "solver_failures"),
    ("step time median [ms]", "step_time_median_ms"),
    *SETTLING_COLUMNS,
)


def section(ctx: Context) -> Section:
    section = Section("Fig. 5: task-space torque control")
    ts = ctx.inputs.task_space
    if ts is None:
        return section.add(missing("Fig. 5", registry.TASK_SPACE, ctx.inputs))
    params = ts.parameters
    overrides = params.get("torque_limit_overrides")
    section.add(
        f"Inverse-dynamics QP (33)-(34), dt = {num(params.get('dt'))} s, kp = "
        f"{num(params.get('kp'))}, kd = {num(params.get('kd'))}, w = {num(params.get('w'))}, "
        f"{num(params.get('duration'))} s" + (" (quick run)" if ts.quick else "") + "; "
        f"acceleration limits from Algorithm 4; elbow `{params.get('elbow', ABSENT)}`."
        + (f" Torque limits changed from the URDF: {overrides}." if overrides else "")
    )
    traj = ctx.inputs.trajectories(registry.TASK_SPACE_TRAJECTORIES)
    if traj is None:
        section.add(missing("the Fig. 5 plot", registry.TASK_SPACE_TRAJECTORIES, ctx.inputs))
    else:
        name = "fig5.png"
        absent = trajectories.figure_5(traj, ts, ctx.fig_dir / name)
        if absent is None:
            section.add("Fig. 5: none of naive_x2, naive_x20, viability_x2 has a trajectory.")
        section.add(
            *ctx.trajectory_figure(
                name,
                absent,
                "Fig. 5",
                "Fig. 5: elbow position and velocity, naive bounds (2) with 2x and 20x dt "
                "against Algorithm 3 with 2x dt, with the elbow's lower limit (dashed); "
                "dots mark the first contact, whose speed is the impact velocity.",
            )
        )
        if ts.acceleration_hold is not None and ts.acceleration_hold.methods:
            name = "fig5_acceleration_hold.png"
            if trajectories.figure_5(traj, ts, ctx.fig_dir / name, "@acceleration") is not None:
                section.add(
                    Figure(
                        ctx.ref(name),
                        "Fig. 5 again with the acceleration held over each step instead of "
                        "the torque (Section IV assumes the acceleration is nearly constant "
                        "over a step).",
                    )
                )
    section.add(
        method_table(
            ts.methods,
            TASK_SPACE_COLUMNS,
            "Fig. 5 scenario, torque held over each step: per method.",
        )
    )
    held = ts.acceleration_hold
    if held is not None and held.methods:
        section.add(
            method_table(
                held.methods,
                TASK_SPACE_COLUMNS,
                "The same with the acceleration held over each step (Section IV's "
                "approximation): " + held.note,
            )
        )
    return section
