"""The FR3 at 1 kHz with its velocity envelope: figure and tables."""

from __future__ import annotations

from verify.artifacts import registry
from verify.artifacts.scenarios import FR3Results
from verify.formatting import ABSENT, num

from .. import jerk_figures
from ..document import Section, Table
from ..inputs import missing
from .context import Context
from .jerk import per_joint_table, plant_table

#: The method whose envelope excess picks the joint drawn (the bounds without the envelope).
CONSTANT = "jerk_viability_constant_velocity"
#: The joint drawn when :data:`CONSTANT` did not run (FR3 joint 2, decel 2.585 rad/s^2, the least).
DEFAULT_JOINT = 1
#: Labels of the violation kinds of :attr:`FR3Results.franka_errors`.
KINDS = {
    "max_position_violation": "position beyond [q_min, q_max] (continuous time)",
    "max_envelope_violation": "velocity outside the envelope [lower(q), upper(q)] (samples)",
    "max_acceleration_violation": "acceleration beyond its limits",
    "max_jerk_violation": "jerk |a_k - a_{k-1}| / dt beyond dddq_max",
}


def _shown_joint(fr3: FR3Results) -> int:
    """The joint where the bounds without the envelope leave it most."""
    constant = fr3.completed(CONSTANT)
    if constant is None:
        return DEFAULT_JOINT
    excess = constant.envelope.per_joint_envelope_violation
    return int(max(range(len(excess)), key=excess.__getitem__)) if excess else DEFAULT_JOINT


def _method_table(fr3: FR3Results) -> Table:
    rows = []
    for name, entry in fr3.methods.items():
        metrics = fr3.completed(name)
        if metrics is None:
            rows.append([name, f"error: {getattr(entry, 'error', '')}"] + [ABSENT] * 13)
            continue
        envelope = metrics.envelope
        rows.append(
            [
                name,
                metrics.reference,
                num(metrics.max_position_violation),
                num(envelope.max_envelope_violation),
                num(envelope.steps_outside_envelope),
                num(metrics.max_acceleration_violation),
                num(metrics.max_jerk_violation),
                num(metrics.steps_over_jerk_limit),
                num(metrics.unsafe_commands),
                num(metrics.max_impact_velocity),
                num(metrics.tracking_error_rms),
                ", ".join(metrics.franka_errors) or "none",
                num(metrics.step_time_median_ms),
                num(metrics.bounds_time_median_ms),
            ]
        )
    return Table(
        [
            "method",
            "reference tracked",
            "max position violation [rad]",
            "max envelope violation [rad/s]",
            "joint-steps outside the envelope",
            "max acceleration violation [rad/s^2]",
            "max jerk violation [rad/s^3]",
            "joint-steps over the jerk limit",
            "unsafe commands (joint-steps)",
            "max impact velocity [rad/s]",
            "tracking error RMS [rad]",
            "libfranka errors raised",
            "step time median [ms]",
            "interval alone, median [ms]",
        ],
        rows,
        "Per method, worst over every run and joint; a violation counts as raising its "
        f"libfranka error beyond {num(fr3.violation_tolerance)} in the limit's units. Unsafe "
        "commands: joint-steps at a jerk-viable state whose command left the exact interval "
        "with the envelope.",
    )


def _errors_table(fr3: FR3Results) -> Table:
    rows = [[KINDS.get(kind, kind), f"`{error}`"] for kind, error in fr3.franka_errors.items()]
    return Table(
        ["violation", "libfranka error (franka::Errors flag)"],
        rows,
        "The error an external joint motion generator raises for each violation kind "
        "(libfranka's errors.h); the robot's own reflexes on the measured state are "
        "joint_position_limits_violation and joint_velocity_violation.",
    )


def section(ctx: Context) -> Section:
    section = Section("The FR3 at 1 kHz: the velocity envelope")
    fr3 = ctx.inputs.fr3
    if fr3 is None:
        return section.add(missing("this section", registry.FR3, ctx.inputs))
    params = fr3.parameters
    names = params.get("joint_names") or []
    runs = params.get("runs", {})
    section.add(
        "The jerk-limited scenario of the previous section on a Franka Research 3: Franka's "
        "published limits (ddq_max 10 rad/s^2, dddq_max 5000 rad/s^3) with libfranka's "
        "position-dependent velocity limits, upper(q) = min(V, max(0, -offset + "
        "sqrt(2 decel (q_upper - q)))) - 1e-3 and its mirror lower(q); dt = "
        f"{num(params.get('dt'))} s, kp = {num(params.get('kp'))}, kd = "
        f"{num(params.get('kd'))}"
        + (" (quick run)" if fr3.quick else "")
        + ". Runs: "
        + ", ".join(f"{name} ({num(r.get('n_steps'))} steps)" for name, r in runs.items())
        + ". Methods: the exact jerk-limited bounds with the envelope (`jerk_viability`) and "
        f"without it (`{CONSTANT}`, the constant dq_max = V), libfranka's limitRate for joint "
        "velocities with the position-dependent limits (`franka_limit_rate`, re-implemented "
        "here from its documented algorithm, not libfranka's code), Ruckig toward the "
        "reference clipped into the position limits, and klimits with its soft limits on, "
        "measured on both plants. Ruckig and klimits take constant velocity limits only."
    )
    traj = ctx.inputs.trajectories(registry.FR3_TRAJECTORIES)
    joint = _shown_joint(fr3)
    joint_name = names[joint] if joint < len(names) else f"joint {joint}"
    if traj is None:
        section.add(missing("the figure", registry.FR3_TRAJECTORIES, ctx.inputs))
    else:
        name = "fr3_envelope.png"
        absent = jerk_figures.envelope_figure(
            traj,
            "limits",
            tuple(fr3.methods),
            joint,
            f"{joint_name}, limits run",
            ctx.fig_dir / name,
        )
        section.add(
            *ctx.trajectory_figure(
                name,
                absent,
                "The `limits` run",
                f"The `limits` run, {joint_name} (where the bounds without the envelope "
                "leave it most): velocity against position at the samples, the envelope "
                "dashed.",
            )
        )
    per_joint = per_joint_table(
        fr3,
        names,
        lambda entry: entry.envelope.per_joint_envelope_violation,
        "Worst velocity outside the envelope per joint [rad/s].",
    )
    section.add(_method_table(fr3), per_joint, _errors_table(fr3))
    plants = plant_table(fr3)
    if plants is not None:
        section.add(plants)
    return section
