"""Fig. 4: the joint-space acceleration controller, per bounds method."""

from __future__ import annotations

from verify.artifacts import registry
from verify.formatting import num

from .. import trajectories
from ..document import Figure, Section
from ..inputs import missing
from .context import Context
from .methods import SETTLING_COLUMNS, method_table

JOINT_SPACE_COLUMNS = (
    ("bounds dt [s]", "bounds_dt"),
    ("max position violation [rad]", "max_position_violation"),
    ("max velocity violation [rad/s]", "max_velocity_violation"),
    ("impact velocity [rad/s]", "impact_velocity"),
    ("repaired bounds", "repaired_bounds"),
    ("acceleration jumps", "acceleration_jumps"),
    ("solver failures", "solver_failures"),
    ("step time median [ms]", "step_time_median_ms"),
    *SETTLING_COLUMNS,
)


def section(ctx: Context) -> Section:
    section = Section("Fig. 4: joint-space acceleration control")
    js = ctx.inputs.joint_space
    if js is None:
        return section.add(missing("Fig. 4", registry.JOINT_SPACE, ctx.inputs))
    params = js.parameters
    section.add(
        f"Controller (31)-(32) on the Baxter right arm, dt = {num(params.get('dt'))} s, "
        f"kp = {num(params.get('kp'))}, kd = {num(params.get('kd'))}, "
        f"{num(params.get('duration'))} s"
        + (" (quick run)" if js.quick else "")
        + "; the first joint's reference is 0.1 rad above q_max. Positions are drawn in "
        "continuous time (each step's parabola), so overshoots between steps are visible."
    )
    traj = ctx.inputs.trajectories(registry.JOINT_SPACE_TRAJECTORIES)
    if traj is None:
        section.add(missing("the Fig. 4 panels", registry.JOINT_SPACE_TRAJECTORIES, ctx.inputs))
    else:
        for name, title, absent in trajectories.figure_4(traj, js, ctx.fig_dir):
            if name:
                section.add(Figure(ctx.ref(name), f"Fig. 4{title}: q, dq, ddq of the first joint."))
            if absent:
                section.add(f"Fig. 4{title[:3]}: no trajectory for {', '.join(absent)}.")
    methods = js.methods
    section.add(
        method_table(
            methods,
            JOINT_SPACE_COLUMNS,
            "Fig. 4 scenario, per method: violations in continuous time (0 when none), impact "
            "velocity at q_max, joint-steps where empty bounds were resolved, acceleration "
            "jumps (more than half the range in one step); the first joint's settling at "
            "q_max: RMS of the commands from the first contact (within 1e-6 of the range "
            "of the limit) on, time from which |dq| <= 1e-9 dq_max and |ddq| <= 1e-9 "
            "ddq_max hold to the end, and how far that rest position is beyond the limit "
            "(negative: inside).",
        )
    )
    return section
