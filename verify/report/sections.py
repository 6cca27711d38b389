"""The report's sections, each built from the outputs it needs (see :mod:`verify.report.build`).

A builder takes a :class:`Context` and returns a :class:`~verify.report.document.Section`;
when an input is absent the section says which one and how to produce it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import certification, claims, conservativeness, horizon, phase_plane, trajectories
from .document import Figure, Section, Table
from .formatting import ABSENT, num, percent, seconds, yes_no
from .inputs import ReportInputs, get, missing
from .style import method_color, new_figure, save


@dataclass
class Context:
    """What every section builder gets."""

    inputs: ReportInputs
    fig_dir: Path
    quick: bool
    log: Callable[[str], None] = print
    #: Filled by the Fig. 3 section, used by the claims.
    fig3_shares: dict | None = None
    notes: dict = field(default_factory=dict)

    def ref(self, name: str) -> str:
        """Path of a figure relative to the report."""
        return f"{self.fig_dir.name}/{name}"


# -- overview -------------------------------------------------------------------------------


def overview(ctx: Context) -> Section:
    inputs = ctx.inputs
    section = Section("Overview")
    section.add(
        'A reference implementation of A. Del Prete, "Joint Position and Velocity Bounds in '
        'Discrete-Time Acceleration/Torque Control of Robot Manipulators", RA-L 2018: the '
        "closed form (Algorithm 3) certified against numerical oracles, compared with the "
        "heuristics it replaces, and the paper's two Baxter simulations. Equation, figure and "
        "algorithm numbers are the paper's."
    )
    headline = []
    if inputs.certificate is not None:
        headline.append(f"certified: {yes_no(inputs.certificate.get('certified'))}")
    if ctx.notes.get("claims"):
        headline.append(
            "paper claims: " + ", ".join(f"{v} {k}" for k, v in ctx.notes["claims"].items())
        )
    if ctx.notes.get("errors"):
        headline.append(f"sections that failed to build: {', '.join(ctx.notes['errors'])}")
    if headline:
        section.add("Summary: " + "; ".join(headline) + ".")
    runs = {r.file: r for r in inputs.runs}
    rows = []
    for name, attribute in (
        ("certificate.json", "certificate"),
        ("joint_space.json", "joint_space"),
        ("task_space.json", "task_space"),
        ("benchmarks.json", "benchmarks"),
    ):
        data = getattr(inputs, attribute)
        run = runs.get(name)
        quick = data.get("quick") if isinstance(data, dict) else None
        if attribute == "certificate" and isinstance(data, dict):
            samples = get(data, "config", "samples")
            quick = f"{samples} states per set" if samples is not None else None
        rows.append(
            [
                f"`{name}`",
                "loaded" if data is not None else inputs.problems.get(name, "absent"),
                run.describe() if run else ABSENT,
                ABSENT if quick is None else (yes_no(quick) if isinstance(quick, bool) else quick),
            ]
        )
    section.add(
        Table(
            ["input", "status", "this report", "quick run"],
            rows,
            "The outputs this report is built from (all in the report's directory).",
        )
    )
    machine = get(inputs.benchmarks, "machine")
    if machine:
        section.add(
            "Machine (from `benchmarks.json`): "
            + ", ".join(f"{k} {v}" for k, v in machine.items())
            + "."
        )
    section.add(
        "Rebuild with `python -m verify report --out DIR` (add `--quick` for a smoke run); "
        "missing inputs are produced by running their command first."
    )
    return section


# -- Fig. 1 and Fig. 3 ------------------------------------------------------------------------


def fig1(ctx: Context) -> Section:
    name = "fig1.png"
    phase_plane.figure_1(ctx.fig_dir / name)
    limits = phase_plane.FIG1_LIMITS
    return Section("Fig. 1: the state space").add(
        f"q_max = -q_min = {limits.q_max[0]:g} rad, dq_max = {limits.dq_max[0]:g} rad/s, "
        f"ddq_max = {limits.ddq_max[0]:g} rad/s^2, computed by `core`. The paper's curves of "
        "[5] and [6] are not implemented; the heuristics compared in this project are drawn "
        f"instead, with step {phase_plane.FIG1_DT:g} s (the paper's Fig. 1 has no time step).",
        Figure(
            ctx.ref(name),
            "Fig. 1: position/velocity limits (3), viability boundary (8)-(9), the implicit "
            "position-acceleration boundary, and the largest velocity at which eq. (2) (1x-20x "
            "dt) and the braking-distance heuristic still admit an acceleration.",
        ),
    )


def fig3(ctx: Context) -> Section:
    name = "fig3.png"
    shares = phase_plane.figure_3(ctx.fig_dir / name)
    ctx.fig3_shares = shares
    limits, dt = phase_plane.FIG3_LIMITS, phase_plane.FIG3_DT
    return Section("Fig. 3: which upper bound is active").add(
        f"q_max = -q_min = {limits.q_max[0]:g} rad, dq_max = {limits.dq_max[0]:g} rad/s, "
        f"ddq_max = {limits.ddq_max[0]:g} rad/s^2, dt = {dt:g} s (the paper's parameters); "
        "each state of a 401 x 401 grid is coloured by the term of Algorithm 3 that sets its "
        "upper bound (`core.paper.upper_bound_region`).",
        Figure(ctx.ref(name), "Fig. 3: regions of the feasible state space by active upper bound."),
        Table(
            ["region", "share of the grid"],
            [[k, percent(v)] for k, v in shares.items()],
            "Share of the (q, dq) box in each region.",
        ),
    )


# -- Fig. 4 -----------------------------------------------------------------------------------

JOINT_SPACE_COLUMNS = (
    ("bounds dt [s]", "bounds_dt"),
    ("max position violation [rad]", "max_position_violation"),
    ("max velocity violation [rad/s]", "max_velocity_violation"),
    ("impact velocity [rad/s]", "impact_velocity"),
    ("incompatible bounds (rule fired)", "incompatible_bounds"),
    ("acceleration jumps", "acceleration_jumps"),
    ("solver failures", "solver_failures"),
    ("step time median [ms]", "step_time_median_ms"),
)


def _method_table(methods: dict, columns, caption: str) -> Table:
    rows = []
    for name, entry in methods.items():
        if "error" in entry:
            rows.append([name, f"error: {entry['error']}"] + [ABSENT] * (len(columns) - 1))
            continue
        rows.append([name] + [num(entry.get(key)) for _, key in columns])
    return Table(["method", *(label for label, _ in columns)], rows, caption)


def fig4(ctx: Context) -> Section:
    section = Section("Fig. 4: joint-space acceleration control")
    js = ctx.inputs.joint_space
    if js is None:
        return section.add(missing("Fig. 4", "joint_space.json", ctx.inputs))
    params = js.get("parameters", {})
    section.add(
        f"Controller (31)-(32) on the Baxter right arm, dt = {num(params.get('dt'))} s, "
        f"kp = {num(params.get('kp'))}, kd = {num(params.get('kd'))}, "
        f"{num(params.get('duration'))} s"
        + (" (quick run)" if js.get("quick") else "")
        + "; the first joint's reference is 0.1 rad above q_max. Positions are drawn in "
        "continuous time (each step's parabola), so overshoots between steps are visible."
    )
    traj = ctx.inputs.trajectories("joint_space_trajectories.npz")
    if traj is None:
        section.add(missing("the Fig. 4 panels", "joint_space_trajectories.npz", ctx.inputs))
    else:
        for name, title, absent in trajectories.figure_4(traj, js, ctx.fig_dir):
            if name:
                section.add(Figure(ctx.ref(name), f"Fig. 4{title}: q, dq, ddq of the first joint."))
            if absent:
                section.add(f"Fig. 4{title[:3]}: no trajectory for {', '.join(absent)}.")
    methods = js.get("methods", {})
    section.add(
        _method_table(
            methods,
            JOINT_SPACE_COLUMNS,
            "Fig. 4 scenario, per method: violations in continuous time (0 when none), impact "
            "velocity at q_max, joint-steps where empty bounds were resolved, acceleration "
            "jumps (more than half the range in one step).",
        )
    )
    return section


# -- Fig. 5 -----------------------------------------------------------------------------------

TASK_SPACE_COLUMNS = (
    ("bounds dt [s]", "bounds_dt"),
    ("elbow impact velocity [rad/s]", "elbow_impact_velocity"),
    ("elbow contact time [s]", "elbow_contact_time"),
    ("max position violation [rad]", "max_position_violation"),
    ("max velocity violation [rad/s]", "max_velocity_violation"),
    ("final ee error", "final_ee_error"),
    ("incompatible bounds", "incompatible_bounds"),
    ("solver failures", "solver_failures"),
    ("step time median [ms]", "step_time_median_ms"),
)


def fig5(ctx: Context) -> Section:
    section = Section("Fig. 5: task-space torque control")
    ts = ctx.inputs.task_space
    if ts is None:
        return section.add(missing("Fig. 5", "task_space.json", ctx.inputs))
    params = ts.get("parameters", {})
    overrides = params.get("torque_limit_overrides")
    section.add(
        f"Inverse-dynamics QP (33)-(34), dt = {num(params.get('dt'))} s, kp = "
        f"{num(params.get('kp'))}, kd = {num(params.get('kd'))}, w = {num(params.get('w'))}, "
        f"{num(params.get('duration'))} s" + (" (quick run)" if ts.get("quick") else "") + "; "
        f"acceleration limits from Algorithm 4; elbow `{params.get('elbow', ABSENT)}`."
        + (f" Torque limits changed from the URDF: {overrides}." if overrides else "")
    )
    traj = ctx.inputs.trajectories("task_space_trajectories.npz")
    if traj is None:
        section.add(missing("the Fig. 5 plot", "task_space_trajectories.npz", ctx.inputs))
    else:
        name = "fig5.png"
        absent = trajectories.figure_5(traj, ts, ctx.fig_dir / name)
        if absent is None:
            section.add("Fig. 5: none of naive_x2, naive_x20, viability_x2 has a trajectory.")
        else:
            section.add(
                Figure(
                    ctx.ref(name),
                    "Fig. 5: elbow position and velocity, naive bounds (2) with 2x and 20x dt "
                    "against Algorithm 3 with 2x dt, with the elbow's lower limit (dashed); "
                    "dots mark the first contact, whose speed is the impact velocity.",
                )
            )
            if absent:
                section.add(f"Fig. 5: no trajectory for {', '.join(absent)}.")
        if get(ts, "acceleration_hold", "methods"):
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
        _method_table(
            ts.get("methods", {}),
            TASK_SPACE_COLUMNS,
            "Fig. 5 scenario, torque held over each step: per method.",
        )
    )
    held = get(ts, "acceleration_hold", "methods")
    if held:
        section.add(
            _method_table(
                held,
                TASK_SPACE_COLUMNS,
                "The same with the acceleration held over each step (Section IV's "
                "approximation): " + str(get(ts, "acceleration_hold", "note", default="")),
            )
        )
    return section


# -- certification ----------------------------------------------------------------------------


def certification_section(ctx: Context) -> Section:
    section = Section("Certification")
    cert = ctx.inputs.certificate
    if cert is None:
        section.add(missing("the certification tables", "certificate.json", ctx.inputs))
    else:
        section.add(
            certification.summary_paragraph(cert),
            certification.oracle_table(cert),
            certification.parameter_set_table(cert),
            certification.detail_table(cert),
            "Coverage of the state space by the stratified sampler:",
            *certification.coverage_tables(cert),
        )
    try:
        study, cached = horizon.load_or_run(ctx.inputs.out, ctx.quick, log=ctx.log)
    except ImportError as error:
        section.add(f"Horizon study not available: the SOCP oracle cannot be imported ({error}).")
    else:
        section.add(*horizon.study_blocks(study, cached, ctx.fig_dir))
    section.add("The study outside (11):")
    if cert is None:
        section.add(missing("the study outside (11)", "certificate.json", ctx.inputs))
    else:
        section.add(*certification.outside_11_blocks(cert, ctx.inputs.store_path, ctx.fig_dir))
    return section


# -- baselines --------------------------------------------------------------------------------


def baselines(ctx: Context) -> Section:
    section = Section("Baselines")
    js = get(ctx.inputs.joint_space, "methods", default={}) or {}
    ts = get(ctx.inputs.task_space, "methods", default={}) or {}
    if not js:
        section.add(missing("the joint-space columns", "joint_space.json", ctx.inputs))
    if not ts:
        section.add(missing("the task-space columns", "task_space.json", ctx.inputs))
    names = list(dict.fromkeys([*js, *ts]))
    if names:
        rows = []
        for name in names:
            a, b = js.get(name, {}), ts.get(name, {})
            rows.append(
                [
                    name,
                    num(a.get("max_position_violation")),
                    num(a.get("max_velocity_violation")),
                    num(a.get("impact_velocity")),
                    num(a.get("incompatible_bounds")),
                    num(b.get("max_position_violation")),
                    num(b.get("max_velocity_violation")),
                    num(b.get("elbow_impact_velocity")),
                    num(b.get("incompatible_bounds")),
                ]
            )
        section.add(
            Table(
                [
                    "method",
                    "Fig. 4 position violation [rad]",
                    "Fig. 4 velocity violation [rad/s]",
                    "Fig. 4 impact velocity [rad/s]",
                    "Fig. 4 incompatible bounds",
                    "Fig. 5 position violation [rad]",
                    "Fig. 5 velocity violation [rad/s]",
                    "Fig. 5 elbow impact velocity [rad/s]",
                    "Fig. 5 incompatible bounds",
                ],
                rows,
                "Per method, both scenarios (– : the method was not run in that scenario).",
            )
        )
    states = conservativeness.certification_states(ctx.inputs.store_path)
    results = conservativeness.study(ctx.quick, states)
    section.add(
        "Conservativeness over sampled states: for each state the exact interval is Algorithm 3 "
        "at the controller's dt; `admitted` is the mean share of it inside the method's "
        "interval, `excess` the length of the method's interval outside it (accelerations from "
        "which no feasible future exists), `unsafe` the share of states with any excess.",
        *conservativeness.blocks(results, ctx.fig_dir),
    )
    return section


# -- the paper against this project ------------------------------------------------------------


def paper_claims(ctx: Context) -> Section:
    table = claims.claims_table(ctx.inputs, ctx.fig3_shares)
    ctx.notes["claims"] = claims.tally(table)
    tally = ", ".join(f"{v} {k}" for k, v in ctx.notes["claims"].items())
    return Section("The paper against this project").add(
        f"Verdicts: {tally}.",
        table,
    )


# -- Algorithm 4 -------------------------------------------------------------------------------


def algorithm4(ctx: Context) -> Section:
    section = Section("Algorithm 4: acceleration limits from torque limits")
    a4 = get(ctx.inputs.task_space, "algorithm4")
    if not a4:
        return section.add(missing("Algorithm 4", "task_space.json", ctx.inputs))
    runs = [(label, entry) for label, entry in a4.items() if isinstance(entry, dict)]
    labels = {"used": "limits used by the scenario", "urdf_effort_limits": "URDF effort limits"}
    rows = []
    for label, e in runs:
        rows.append(
            [
                labels.get(label, label),
                f"{e.get('samples', 0):,}" if e.get("samples") is not None else ABSENT,
                seconds(e.get("seconds")),
                num(e.get("workers")),
                yes_no(e.get("from_cache")),
                ", ".join(e.get("empty_joints") or []) or "none",
            ]
        )
    section.add(
        Table(
            ["torque limits", "samples N", "time", "workers", "from cache", "empty joints"],
            rows,
            "Algorithm 4 runs (an empty joint has lower bound > upper bound: its torque limit "
            "cannot hold it in part of the sampled state box).",
        )
    )
    joints = list((runs[0][1].get("lb") or {}).keys()) if runs else []
    if joints:
        header = ["joint"]
        for label, _ in runs:
            short = "used" if label == "used" else "URDF"
            header += [
                f"tau_max [N m] ({short})",
                f"lb [rad/s^2] ({short})",
                f"ub [rad/s^2] ({short})",
            ]
        header.append("empty")
        body = []
        for joint in joints:
            row = [joint]
            empty = []
            for label, e in runs:
                row += [
                    num(get(e, "tau_max", joint)),
                    num(get(e, "lb", joint)),
                    num(get(e, "ub", joint)),
                ]
                if joint in (e.get("empty_joints") or []):
                    empty.append("used" if label == "used" else "URDF")
            row.append(", ".join(empty) or "no")
            body.append(row)
        section.add(Table(header, body, "Per joint: the estimated acceleration interval."))
    overrides = get(ctx.inputs.task_space, "parameters", "torque_limit_overrides")
    if overrides:
        section.add(
            f"The task-space scenario's choice: torque limits {overrides} instead of the URDF's, "
            "so that no joint's interval is empty (DESIGN §7); the same limits enter Algorithm 4 "
            "and the QP."
        )
    return section


# -- performance -------------------------------------------------------------------------------


def performance(ctx: Context) -> Section:
    section = Section("Performance")
    bench = ctx.inputs.benchmarks
    if bench is None:
        return section.add(missing("the performance tables", "benchmarks.json", ctx.inputs))
    rows = []
    for name, e in (bench.get("entries") or {}).items():
        base = e.get("baseline") or {}
        rows.append(
            [
                name,
                str(e.get("description", "")),
                seconds(e.get("seconds_per_item")),
                str(e.get("unit", "")),
                percent(e.get("spread")),
                str(base.get("name", ABSENT)),
                seconds(base.get("seconds_per_item")),
                num(e.get("ratio")),
            ]
        )
    section.add(
        "From `benchmarks.json`" + (" (quick run)" if bench.get("quick") else "") + ". "
        "`ratio` = baseline time / measured time per item (above 1: faster than the baseline); "
        "`spread` = interquartile range / median of the repeats.",
        Table(
            [
                "entry",
                "what",
                "median per item",
                "item",
                "spread",
                "baseline",
                "baseline per item",
                "ratio",
            ],
            rows,
            "Benchmark entries, each timed beside its baseline in the same run.",
        ),
    )
    curves = bench.get("curves") or {}
    if curves:
        name = "bench_scaling.png"
        drawn = scaling_figure(curves, ctx.fig_dir / name)
        if drawn:
            section.add(
                Figure(
                    ctx.ref(name),
                    "Scaling curves: median time per call against "
                    + ", ".join(f"{label} ({curve})" for curve, label in drawn.items())
                    + " (log-log).",
                )
            )
        if not any(curve.startswith("oracle_horizon") for curve in curves):
            section.add("No oracle-versus-horizon curve in `benchmarks.json` (not benchmarked).")
    return section


#: Keys of a curve point that are measurements, not the abscissa.
_MEASURES = {"median", "rate", "spread", "q1", "q3", "minimum", "seconds", "per_item"}


def _time_unit(values: np.ndarray) -> tuple[float, str]:
    """Scale and unit that put the largest of ``values`` (seconds) in a readable range."""
    top = float(np.nanmax(values)) if values.size else 1.0
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if top >= scale:
            return scale, unit
    return 1e-9, "ns"


def scaling_figure(curves: dict, path: Path) -> dict[str, str]:
    """One panel per curve: median time per call against the curve's abscissa (log x).

    The time axis is logarithmic when it spans more than a decade, linear otherwise; curves
    with a ``rate`` (items per second) also show the time per item.
    """
    usable = {}
    for name, curve in curves.items():
        points = (curve or {}).get("points") or []
        if not points:
            continue
        keys = [
            k for k in points[0] if k not in _MEASURES and isinstance(points[0][k], int | float)
        ]
        if not keys or "median" not in points[0]:
            continue
        usable[name] = (keys[0], points)
    if not usable:
        return {}
    fig, axes = new_figure(width=4.2 * len(usable), height=3.8, ncols=len(usable), squeeze=False)
    for ax, (name, (key, points)) in zip(axes[0], usable.items(), strict=True):
        x = np.array([p[key] for p in points], dtype=float)
        y = np.array([p["median"] for p in points], dtype=float)
        series = [("median time per call", y, "o-", method_color("viability"))]
        if "rate" in points[0]:
            series.append(("time per item", y / x, "s--", "#7f7f7f"))
        every = np.concatenate([s[1] for s in series])
        scale, unit = _time_unit(every)
        for label, values, style, color in series:
            ax.plot(x, values / scale, style, color=color, label=label)
        ax.set_xscale("log")
        if np.nanmax(every) > 10 * np.nanmin(every):
            ax.set_yscale("log")
        else:
            ax.set_ylim(0, 1.15 * np.nanmax(every) / scale)
        ax.set_xlabel(key.replace("_", " "))
        ax.set_ylabel(f"time [{unit}]")
        ax.set_title(name.replace("_", " "), fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    save(fig, path)
    return {name: key.replace("_", " ") for name, (key, _) in usable.items()}


#: The sections after the overview, in report order (the overview is built last, since it
#: summarises the others, and placed first).
SECTIONS: tuple[Callable[[Context], Section], ...] = (
    fig1,
    fig3,
    fig4,
    fig5,
    certification_section,
    baselines,
    paper_claims,
    algorithm4,
    performance,
)
