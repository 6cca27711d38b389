"""Robustness: the robust bounds against acceleration and state errors, and what they cost.

Renders the robust kernel beside ``Vc`` (from ``regions.json``, as the other phase-plane
figures are), the certificate's robust parameter sets, Fig. 4 with acceleration errors,
Fig. 5's robust methods with the torque held, the cost study and the survival study. The
derivations are in ``docs/robust_bounds.md`` (bounds, kernel, conditions) and
``docs/robust_oracles.md`` (the numerical ground truth the robust sets are certified against).
"""

from __future__ import annotations

from pathlib import Path

from verify.artifacts import registry
from verify.artifacts.robustness import RobustnessCost, SurvivalStudy
from verify.artifacts.scenarios import TaskSpaceResults
from verify.formatting import ABSENT, num, percent, yes_no

from .. import phase_plane, trajectories
from ..document import Figure, Section, Table
from ..inputs import missing
from ..style import method_color, new_figure, save
from .context import Context
from .methods import Beyond, method_table

#: The error keys of a certificate's parameter set (zero: a nominal set).
ERROR_KEYS = ("accel_error", "position_error", "velocity_error")
ERRORS_COLUMNS = (
    ("bounds dt [s]", "bounds_dt"),
    ("max position violation [rad]", "max_position_violation"),
    ("max velocity violation [rad/s]", "max_velocity_violation"),
    (f"first joint max(q - q_max) [rad] ({trajectories.VIOLATED})", Beyond("first_joint_gap")),
    ("impact velocity [rad/s]", "impact_velocity"),
    ("solver failures", "solver_failures"),
)
ROBUST_FIG5_COLUMNS = (
    ("bounds dt [s]", "bounds_dt"),
    ("elbow impact velocity [rad/s]", "elbow_impact_velocity"),
    (f"elbow max(q_min - q) [rad] ({trajectories.VIOLATED})", Beyond("elbow_gap")),
    ("max position violation [rad]", "max_position_violation"),
    ("max velocity violation [rad/s]", "max_velocity_violation"),
    ("final ee error", "final_ee_error"),
    ("solver failures", "solver_failures"),
)
FIG5_COMPARED = ("viability_x2", "robust_viability", "robust_viability_x2")


def section(ctx: Context) -> Section:
    section = Section("Robustness: bounds under acceleration and state errors").add(
        "The paper's second item of future work: the applied acceleration is the command plus "
        "an error |e(t)| <= E at every instant of the step, and the measured state is within "
        "(eq, edq) of the true one. Against e = +E, braking toward q_max can rely only on "
        "|ddq_min| - E, so the robust kernel K_E is Vc with that braking; the robust bounds "
        "(`core.robust_acc_bounds`) keep every true state in K_E. The derivation, its "
        "condition (11) analogue and the parameters without a robust kernel are in "
        "`docs/robust_bounds.md`; the oracles that certify it numerically in "
        "`docs/robust_oracles.md`."
    )
    _kernel(ctx, section)
    _certificate(ctx, section)
    _fig4(ctx, section)
    _fig5(ctx, section)
    _cost(ctx, section)
    _survival(ctx, section)
    return section


def _kernel(ctx: Context, section: Section) -> None:
    regions = ctx.inputs.regions
    if regions is None:
        section.add(missing("the robust kernel figure", registry.REGIONS, ctx.inputs))
        return
    name = "robust_kernel.png"
    kernels = regions.robust_kernels
    phase_plane.figure_robust_kernel(kernels, ctx.fig_dir / name)
    shares = " and ".join(f"{c.fraction:.0%}" for c in kernels.panels[0].robust)
    section.add(
        Figure(
            ctx.ref(name),
            f"The robust kernel K_E (dashed) beside Vc for the Fig. 4 joint, E = {shares} of "
            "ddq_max: eqs. (8)-(9) with the braking |ddq_min| - E and ddq_max - E. They differ "
            "only where braking sets the velocity bound, near the position limits.",
        )
    )


def _certificate(ctx: Context, section: Section) -> None:
    cert = ctx.inputs.certificate
    if cert is None:
        section.add(missing("the robust certification rows", registry.CERTIFICATE, ctx.inputs))
        return
    robust = [p for p in cert.parameter_sets if any(getattr(p, k, 0.0) or 0.0 for k in ERROR_KEYS)]
    if not robust:
        section.add(
            "Certificate: no robust sets in this certificate (no parameter set with a nonzero "
            "accel_error, position_error or velocity_error)."
        )
        return
    rows = [
        [
            p.name,
            *(num(getattr(p, k, 0.0)) for k in ERROR_KEYS),
            num(p.dt),
            yes_no(p.condition_11),
            yes_no(p.exact),
            ", ".join(f"{o}: {yes_no(ok)}" for o, ok in p.passed.items()) or ABSENT,
            str(p.n_states),
        ]
        for p in robust
    ]
    section.add(
        Table(
            [
                "set",
                "accel error [rad/s^2]",
                "position error [rad]",
                "velocity error [rad/s]",
                "dt [s]",
                "(11)",
                "exact",
                "oracles passed",
                "states",
            ],
            rows,
            "Certificate: the parameter sets certified with errors (robust bounds against the "
            "robust oracles).",
        )
    )


def _fig4(ctx: Context, section: Section) -> None:
    js = ctx.inputs.joint_space
    if js is None:
        section.add(missing("Fig. 4 with errors", registry.JOINT_SPACE, ctx.inputs))
        return
    run = js.acceleration_errors
    if run is None:
        section.add(f"Fig. 4 with errors: `{registry.JOINT_SPACE.file}` has no errors run.")
        return
    traj = ctx.inputs.trajectories(registry.JOINT_SPACE_TRAJECTORIES)
    if traj is None:
        section.add(
            missing("the Fig. 4 errors plot", registry.JOINT_SPACE_TRAJECTORIES, ctx.inputs)
        )
    else:
        name = "fig4_errors.png"
        absent = trajectories.figure_4_errors(traj, js, ctx.fig_dir / name)
        if absent is None:
            section.add("Fig. 4 with errors: no trajectory of the errors run.")
        section.add(
            *ctx.trajectory_figure(
                name,
                absent,
                "Fig. 4 with errors",
                "Fig. 4 with random acceleration errors: the first joint under the nominal "
                "Algorithm 3 (which brings it exactly onto q_max, so the errors push it "
                "beyond) and under the robust bounds against the same E.",
            )
        )
    section.add(
        method_table(
            run.methods,
            ERRORS_COLUMNS,
            f"Fig. 4 with |e(t)| <= {num(run.bound[0] if run.bound else None)} rad/s^2 on every "
            f"joint, {run.pieces} random pieces per step (seed {run.seed})"
            + (" (quick run)" if js.quick else "")
            + ": violations in continuous time; max(q - q_max) is the first joint's largest "
            f"distance beyond q_max, as in the plot ({trajectories.VIOLATED}).",
        )
    )


def _fig5(ctx: Context, section: Section) -> None:
    ts = ctx.inputs.task_space
    if ts is None:
        section.add(missing("Fig. 5 with robust bounds", registry.TASK_SPACE, ctx.inputs))
        return
    robust = ts.robust_methods()
    if not robust:
        section.add(f"Fig. 5: `{registry.TASK_SPACE.file}` has no robust method.")
        return
    traj = ctx.inputs.trajectories(registry.TASK_SPACE_TRAJECTORIES)
    if traj is not None:
        name = "fig5_robust.png"
        absent = trajectories.figure_5(traj, ts, ctx.fig_dir / name, shown=FIG5_COMPARED)
        section.add(
            *ctx.trajectory_figure(
                name,
                absent,
                "Fig. 5 robust",
                "Fig. 5 with the torque held over each step: the elbow under Algorithm 3 "
                "(2x dt) and under the robust bounds against the per-step drift bound of "
                "the held torque.",
            )
        )
    shown = {n: ts.methods[n] for n in FIG5_COMPARED if n in ts.methods}
    section.add(
        method_table(
            shown,
            ROBUST_FIG5_COLUMNS,
            "Fig. 5, torque held: nominal against robust bounds"
            + (" (quick run)." if ts.quick else "."),
        )
    )
    section.add(_drift_table(ts, robust))


def _drift_table(ts: TaskSpaceResults, robust: list[str]) -> str | Table:
    drift = ts.drift
    if drift is None:
        return f"Fig. 5: `{registry.TASK_SPACE.file}` has no drift estimate."
    joints = list(drift.braking_capability)
    rows: list[list[str]] = [
        ["first order, box-wide", *(num(drift.first_order_box_wide[j]) for j in joints)],
        [
            f"remainder bound R (x{drift.margin:g}, searched)",
            *(num(drift.remainder_bound[j]) for j in joints),
        ],
        *(
            [
                f"R for initial speeds up to {band:g} dq_max",
                *(num(drift.remainder_bound_by_speed[j][k]) for j in joints),
            ]
            for k, band in enumerate(drift.speed_bands[:-1])
        ),
        ["offline E (box-wide)", *(num(drift.offline_bound[j]) for j in joints)],
        ["braking capability", *(num(drift.braking_capability[j]) for j in joints)],
        ["kernel exists for offline E", *(yes_no(drift.offline_kernel_exists[j]) for j in joints)],
    ]
    for method in robust:
        measured = ts.robust_drift(method)
        if measured is None:
            continue
        rows += [
            [f"{method}: max E(q, dq)", *(num(measured.drift_bound_max[j]) for j in joints)],
            [f"{method}: max E used", *(num(measured.acc_error_max[j]) for j in joints)],
            [
                f"{method}: measured / E",
                *(num(measured.measured_drift_ratio_max[j]) for j in joints),
            ],
            [
                f"{method}: steps with E lowered",
                *(str(measured.lowered_error_steps[j]) for j in joints),
            ],
        ]
    lowered = {m: d.lowered_joints for m in robust if (d := ts.robust_drift(m)) is not None}
    note = "; ".join(f"{m}: {', '.join(j) or 'none'}" for m, j in lowered.items())
    return Table(
        ["per joint [rad/s^2]", *joints],
        rows,
        f"Held-torque drift bound E per joint (remainder searched over "
        f"{drift.search['evaluations']} held-torque steps, seed {drift.seed}; estimated, not "
        "proved): "
        "the box-wide bound against the braking capability, and along each robust run the "
        "per-step bound, the error the bounds used (lowered where a joint has no robust "
        f"kernel), the measured drift over it. Joints lowered: {note}.",
    )


def _cost(ctx: Context, section: Section) -> None:
    cost: RobustnessCost | None = ctx.inputs.robustness_cost
    if cost is None:
        section.add(missing("what robustness costs", registry.ROBUSTNESS_COST, ctx.inputs))
        return
    rows = [
        [
            percent(e.fraction, 0),
            num(e.acc_error),
            percent(e.outside_robust_kernel),
            percent(e.robust.median),
            percent(e.robust.p90),
            percent(e.robust.p90_in_robust_kernel),
            percent(e.tightened.median),
            percent(e.tightened.p90),
            percent(e.tightened.p90_in_robust_kernel),
            percent(e.tightened.empty),
            percent(e.tightened_unsafe),
        ]
        for e in cost.errors
    ]
    name = "robustness_cost.png"
    _cost_figure(ctx.fig_dir / name, cost)
    section.add(
        Table(
            [
                "E / ddq_max",
                "E [rad/s^2]",
                "states outside K_E",
                "robust: median given up",
                "robust: p90",
                "robust: p90 in K_E",
                "tighten by E: median",
                "tighten by E: p90",
                "tighten by E: p90 in K_E",
                "tighten by E: empty",
                "tighten by E: unsafe",
            ],
            rows,
            f"What robustness costs: on {cost.n_states} stratified states in Vc of the "
            f"{cost.parameter_set} joint" + (" (quick run)" if cost.quick else "") + ", the share "
            "of Algorithm 3's interval given up (1 where the interval is empty; a state "
            "outside K_E gives up all of it, hence the p90 over all states; 'in K_E': over the "
            "states of K_E only). Tightening each bound by E gives up more in the "
            "median and is unsafe where it admits an acceleration the robust bounds exclude: "
            "it ignores that braking is reduced by E.",
        ),
        Figure(
            ctx.ref(name),
            "Share of Algorithm 3's interval given up against E (median over all states, 90th "
            "percentile over the states of K_E), the states outside K_E and the states where "
            "tightening by E is unsafe.",
        ),
    )


def _cost_figure(path: Path, cost: RobustnessCost) -> None:
    """Median given up (all states) and its 90th percentile in ``K_E``, the heuristic's
    unsafe share and the states outside ``K_E``, against E."""
    fig, ax = new_figure(width=7.0, height=3.8)
    x = [100.0 * e.fraction for e in cost.errors]
    robust, tight = method_color("robust_viability"), method_color("tightened_viability")
    for share, marker, color, label in (
        (lambda e: e.robust.median, "o-", robust, "robust: median given up"),
        (lambda e: e.robust.p90_in_robust_kernel, "o:", robust, "robust: p90 in K_E"),
        (lambda e: e.tightened.median, "s-", tight, "tighten by E: median given up"),
        (lambda e: e.tightened.p90_in_robust_kernel, "s:", tight, "tighten by E: p90 in K_E"),
    ):
        ax.plot(x, [100 * share(e) for e in cost.errors], marker, color=color, label=label)
    ax.plot(
        x,
        [100 * e.tightened_unsafe for e in cost.errors],
        "s--",
        color="black",
        label="tighten by E: unsafe states",
    )
    ax.plot(
        x,
        [100 * e.outside_robust_kernel for e in cost.errors],
        "^-.",
        color="#555555",
        label="states outside K_E",
    )
    ax.set_xlabel("E [% of ddq_max]")
    ax.set_ylabel("% (of the interval / of the states)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    save(fig, path)


def _share(value: float | None) -> str:
    """A fraction of ``ddq_max`` as a percentage with three significant digits (bisection
    resolves fractions of a percent)."""
    return ABSENT if value is None else f"{100.0 * value:.3g} %"


def _survival(ctx: Context, section: Section) -> None:
    survival: SurvivalStudy | None = ctx.inputs.survival
    if survival is None:
        section.add(missing("the survival study", registry.ROBUST_SURVIVAL, ctx.inputs))
        return
    last = survival.grid[-1] if survival.grid else None
    rows = []
    for method, m in survival.methods.items():
        if m.survived is None:
            survived = "none (fails at E = 0)"
        else:
            survived = _share(m.survived)
            if m.failed is None and m.survived == last:
                survived = f">= {survived} (the largest tested)"
        rows.append([method, survived, _share(m.failed), str(len(m.trials))])
    section.add(
        Table(
            ["method", "survives E up to (of ddq_max)", "fails at", "runs"],
            rows,
            f"The largest acceleration error survived in the Fig. 4 loop "
            f"({num(survival.duration)} s, seeds {survival.seeds}, {survival.pieces} random "
            f"pieces per step, violation tolerance {num(survival.tolerance)}; E scanned over "
            f"{', '.join(percent(g, 0) for g in survival.grid)}, then "
            f"{survival.bisection_steps} bisection steps). The robust and tighten-by-E methods "
            "are given E; the others do not know it.",
        )
    )
