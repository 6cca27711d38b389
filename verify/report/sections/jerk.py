"""The jerk-limited Panda at 1 kHz, and Fig. 4 with a jerk limit: figures and tables."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from verify.artifacts import registry
from verify.artifacts.scenarios import JointSpaceJerkResults, ScenarioResults
from verify.formatting import ABSENT, num, percent

from .. import jerk_figures
from ..document import Section, Table
from ..inputs import missing
from .context import Context
from .methods import SETTLING_COLUMNS, Settled, method_table

COLUMNS = (
    ("bounds dt [s]", "bounds_dt"),
    ("reference tracked", "reference"),
    ("max position violation [rad]", "max_position_violation"),
    ("max velocity violation [rad/s]", "max_velocity_violation"),
    ("max acceleration violation [rad/s^2]", "max_acceleration_violation"),
    ("max jerk violation [rad/s^3]", "max_jerk_violation"),
    ("joint-steps over the jerk limit", "steps_over_jerk_limit"),
    ("unsafe commands (joint-steps)", "unsafe_commands"),
    ("max impact velocity [rad/s]", "max_impact_velocity"),
    ("tracking error RMS [rad]", "tracking_error_rms"),
    ("joint-steps with an empty interval (repaired)", "repaired_bounds"),
    ("step time median [ms]", "step_time_median_ms"),
    ("interval alone, median [ms]", "bounds_time_median_ms"),
    ("acceleration jumps (limits run)", Settled("acceleration_jumps")),
    *SETTLING_COLUMNS,
)
FIG4_COLUMNS = (
    ("max position violation [rad]", "max_position_violation"),
    ("max jerk violation [rad/s^3]", "max_jerk_violation"),
    ("joint-steps over the jerk limit", "steps_over_jerk_limit"),
    ("acceleration jumps", "acceleration_jumps"),
    *SETTLING_COLUMNS,
)
#: The methods drawn (all of them clutter the plots).
DRAWN = (
    "viability",
    "viability_jerk_clip",
    "viability_x2_jerk_clip",
    "rate_limiter",
    "klimits",
    "klimits_hard_limits",
    "ruckig",
    "jerk_viability",
)
CLIPPED = "viability_jerk_clip"


def _shown_joint(jerk: JointSpaceJerkResults) -> int:
    """The joint where Algorithm 3 clipped to the jerk window overshoots most (0 if none)."""
    clipped = jerk.completed(CLIPPED)
    per_joint = [] if clipped is None else clipped.per_joint.position_violation
    return int(max(range(len(per_joint)), key=per_joint.__getitem__)) if per_joint else 0


def _share_table(jerk: JointSpaceJerkResults) -> Table:
    completed = ((name, jerk.completed(name)) for name in jerk.methods)
    rows = [
        [name, percent(entry.admitted_share), percent(entry.unsafe_share, 2)]
        for name, entry in completed
        if entry is not None
    ]
    return Table(
        ["method", "share of the exact interval admitted", "states admitting unsafe commands"],
        rows,
        "Each method's interval against the exact jerk-limited one, over jerk-viable states "
        "drawn uniformly in the limit box (per joint; position, velocity and previous "
        f"acceleration); {ABSENT}: the method computes a trajectory, not an interval.",
    )


#: The plant the scenario simulates (the robot holds each command over its step).
HELD = "held acceleration (what the robot executes)"
PLANT_COLUMNS = (
    "max_position_violation",
    "max_velocity_violation",
    "max_acceleration_violation",
    "max_jerk_violation",
    "steps_over_jerk_limit",
    "tracking_error_rms",
)


def plant_table(jerk: ScenarioResults[Any]) -> Table | None:
    """The methods measured on klimits' own plant too, on both plants (``None``: none)."""
    rows = []
    for name in jerk.methods:
        entry = jerk.completed(name)
        if entry is None or entry.linear_plant is None:
            continue
        rows.append([name, HELD, *(num(entry.value(key)) for key in PLANT_COLUMNS)])
        plant = entry.linear_plant
        rows.append([name, plant.plant, *(num(plant.value(key)) for key in PLANT_COLUMNS)])
    if not rows:
        return None
    return Table(
        [
            "method",
            "plant",
            "max position violation [rad]",
            "max velocity violation [rad/s]",
            "max acceleration violation [rad/s^2]",
            "max jerk violation [rad/s^3]",
            "joint-steps over the jerk limit",
            "tracking error RMS [rad]",
        ],
        rows,
        "klimits on both plants, the same runs and controller. klimits computes its range for"
        " a model in which the acceleration moves linearly from the previous command to the "
        "next within a step; the robot holds each command over its step instead, so the state"
        " drifts from klimits' prediction, per step by (a_k - a_{k-1}) dt^2 / 3 in position "
        "and (a_k - a_{k-1}) dt / 2 in velocity (up to dddq_max dt^3 / 3 and dddq_max dt^2 / "
        "2), and klimits is asked for its range at states its model would not reach. With its"
        " soft limits off (klimits_hard_limits) that range can leave the jerk window; with "
        "them on (klimits, as its users run it) the range derived from the velocity and "
        "position limits is moved into the jerk window, so the jerk limit holds on either "
        "plant and the drift shows in the position and velocity instead.",
    )


def per_joint_table(
    results: ScenarioResults[Any],
    names: list[str],
    values: Callable[[Any], Iterable[float]],
    caption: str,
) -> Table:
    """One row per completed method of ``results``: ``values`` of its entry, one per joint."""
    rows = []
    for name in results.methods:
        entry = results.completed(name)
        if entry is not None:
            rows.append([name, *(num(v) for v in values(entry))])
    return Table(["method", *names], rows, caption)


def section(ctx: Context) -> Section:
    section = Section("Jerk limits: a Panda at 1 kHz")
    jerk = ctx.inputs.joint_space_jerk
    if jerk is None:
        return section.add(missing("this section", registry.JOINT_SPACE_JERK, ctx.inputs))
    params = jerk.parameters
    limits = params.get("limits", {})
    names = params.get("joint_names") or []
    runs = params.get("runs", {})
    section.add(
        "The joint-space controller (31)-(32) on Franka's Panda (example-robot-data model, "
        f"Franka's published limits with the jerk limits), dt = {num(params.get('dt'))} s, kp = "
        f"{num(params.get('kp'))}, kd = {num(params.get('kd'))}"
        + (" (quick run)" if jerk.quick else "")
        + ". The acceleration is held over each step and the interface checks "
        "|a_k - a_{k-1}| <= dddq_max dt. Runs: "
        + ", ".join(f"{name} ({num(r.get('n_steps'))} steps)" for name, r in runs.items())
        + "; `limits` drives every joint from rest toward a reference 0.5 rad past a limit; "
        "each random run starts every joint moving near a limit (a seeded jerk-viable state) "
        "and switches between seeded references, half of them past that limit. Metrics are "
        "the worst over all runs; violations are in the limit's units and 0 when none. "
        "Every method gets the same references; a method without a position term (the rate "
        "limiter, Ruckig) tracks them clipped into the position limits (column `reference "
        "tracked`). The step time is the whole step (for an interval method its interval and "
        "QP (31), for the rate limiter and Ruckig their own call); `interval alone` times "
        "an interval method's bounds (for klimits, its own call) without the QP."
    )
    traj = ctx.inputs.trajectories(registry.JOINT_SPACE_JERK_TRAJECTORIES)
    joint = _shown_joint(jerk)
    joint_name = names[joint] if joint < len(names) else f"joint {joint}"
    if traj is None:
        section.add(missing("the figures", registry.JOINT_SPACE_JERK_TRAJECTORIES, ctx.inputs))
    else:
        title = f"{joint_name}, reference past its limit"
        name = "jerk_trajectories.png"
        absent = jerk_figures.trajectories_figure(
            traj, "limits", DRAWN, limits, joint, title, ctx.fig_dir / name, zoom=True
        )
        section.add(
            *ctx.trajectory_figure(
                name,
                absent,
                "The `limits` run",
                f"The `limits` run, {joint_name} (where the clipped Algorithm 3 overshoots "
                "most): position in continuous time as the distance beyond the limit it "
                "approaches, in mrad (lines leaving the axis go farther), velocity, acceleration "
                "and jerk, limits dashed.",
            )
        )
        name = "jerk_phase.png"
        absent = jerk_figures.phase_figure(
            traj, "limits", DRAWN, limits, joint, title, ctx.fig_dir / name
        )
        section.add(
            *ctx.trajectory_figure(
                name,
                absent,
                "The `limits` run",
                f"Phase portraits of {joint_name} in the `limits` run: (distance beyond the "
                "limit in mrad, dq), the position in continuous time, and (dq, ddq), where a "
                "jump of the acceleration is a vertical stroke.",
            )
        )
    section.add(
        method_table(
            jerk.methods,
            COLUMNS,
            "Per method, worst over every run and joint. Unsafe commands: joint-steps at a "
            "jerk-viable state whose command left the exact jerk-limited interval (a violation "
            "is then unavoidable, whatever follows). Repaired: joint-steps where the "
            "method's interval was empty and its rule chose the command (for the exact bounds: "
            "rounding on the kernel's boundary, which the joint rides while its reference is "
            "past the limit). Settling, in the `limits` run over every joint: acceleration "
            "jumps, the largest RMS of the commands after a joint's first contact with its "
            "limit, the latest time to rest (never: a joint does not rest by the end) and "
            "the rest position beyond its nearest limit of the joint resting farthest from it "
            "(negative: inside).",
        ),
        _share_table(jerk),
        per_joint_table(
            jerk,
            names,
            lambda entry: entry.per_joint.position_violation,
            "Worst position violation per joint [rad], continuous time.",
        ),
    )
    plants = plant_table(jerk)
    if plants is not None:
        section.add(plants)
    fig4 = jerk.fig4_jerk
    if fig4 is None:
        return section
    section.add(
        f"Fig. 4 again (Baxter, dt = {num(fig4.dt)} s) with a jerk limit of "
        f"{num(fig4.dddq_max)} rad/s^3 on every joint: Algorithm 3, which ignores it, against "
        "the exact jerk-limited bounds. An acceleration jump is a change of more than half the "
        "acceleration range in one step."
    )
    if traj is not None:
        name = "fig4_jerk.png"
        absent = jerk_figures.trajectories_figure(
            traj,
            "fig4_jerk",
            tuple(fig4.methods),
            fig4.limits,
            0,
            "Fig. 4 first joint with a jerk limit",
            ctx.fig_dir / name,
            zoom=True,
        )
        section.add(
            *ctx.trajectory_figure(
                name,
                absent,
                "Fig. 4 with a jerk limit",
                "Fig. 4 with a jerk limit, first joint: position beyond q_max in mrad (continuous "
                "time), velocity, acceleration and jerk.",
            )
        )
    return section.add(method_table(fig4.methods, FIG4_COLUMNS, "Fig. 4 with a jerk limit."))
