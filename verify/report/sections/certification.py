"""The certification section: the certificate's verdicts and the sampler's coverage."""

from __future__ import annotations

from verify.artifacts import registry
from verify.artifacts.certificate import MIN_COMPARED, Certificate, PairVerdict, model_columns
from verify.formatting import ABSENT, num, yes_no

from ..document import Section, Table
from ..inputs import missing
from .context import Context


def _verdict(entry: PairVerdict) -> str:
    if not entry.condition_11:
        return "measured (outside its condition)"
    if entry.passed:
        return "pass"
    return f"{'too few' if entry.agrees else 'FAIL'}: {entry.reason}"


def summary_paragraph(cert: Certificate) -> str:
    certified = cert.certified
    sets = cert.scope.certified_sets
    measured = cert.scope.measured_only_sets
    oracles = ", ".join(cert.oracles) or ABSENT
    counts = [p.n_states for p in cert.parameter_sets]
    text = (
        f"Certified: {yes_no(certified)}. Oracles: {oracles}. Parameter sets satisfying their "
        f"condition ((11), the robust or the jerk condition), which decide the verdict: "
        f"{len(sets)}; violating it, only measured: {len(measured)}"
    )
    if counts:
        text += (
            f"; {sum(counts)} states, {min(counts)} to {max(counts)} per set (--samples "
            f"{cert.config.get('samples', '?')}, seed {cert.config.get('seed', '?')})"
        )
    return text + f". A (set, oracle) pair passes on at least {MIN_COMPARED} compared states."


def _ran(cert: Certificate, oracle: str) -> bool:
    """Whether ``oracle`` applied to (and ran on) any set of the campaign."""
    return any(e.oracle == oracle for e in cert.details)


def oracle_table(cert: Certificate) -> Table:
    """One row per oracle: its totals over the sets satisfying (11)."""
    rows = []
    for name, o in cert.oracles.items():
        rows.append(
            [
                name,
                num(o.n_sets),
                num(o.n_states),
                num(o.n_compared),
                num(o.max_abs_err_lb),
                num(o.max_abs_err_ub),
                num(o.tolerance),
                num(o.failures),
                num(o.covered_by_twin),
                num(o.out_of_tolerance),
                "pass" if o.passed else "FAIL" if _ran(cert, name) else "not applicable",
            ]
        )
    return Table(
        [
            "oracle",
            "sets",
            "states",
            "compared",
            "max err lb [rad/s^2]",
            "max err ub [rad/s^2]",
            "tolerance (max)",
            "failures",
            "covered by twin",
            "out of tol.",
            "verdict",
        ],
        rows,
        "Per oracle, over the parameter sets satisfying their condition ((11), the robust or "
        "the jerk condition): the scope of the certificate.",
    )


def _pair_row(e: PairVerdict) -> list[str]:
    return [
        e.parameter_set,
        yes_no(e.condition_11),
        e.oracle,
        num(e.n_states),
        num(e.n_compared),
        num(e.max_abs_err_lb),
        num(e.max_abs_err_ub),
        num(e.tolerance),
        num(e.failures),
        num(e.covered_by_twin),
        num(e.out_of_tolerance),
        num(e.agreed_infeasible),
        _verdict(e),
    ]


def detail_table(cert: Certificate) -> Table:
    """One row per (parameter set, oracle), the oracles that do not apply to a set included
    (with the reason, and nothing measured)."""
    rows = []
    for p in cert.parameter_sets:
        rows += [_pair_row(e) for e in cert.pairs(p.name)]
        rows += [
            [p.name, yes_no(p.condition_11), oracle, *[ABSENT] * 9, f"not applicable: {why}"]
            for oracle, why in sorted((p.not_applicable or {}).items())
        ]
    return Table(
        [
            "parameter set",
            "condition",
            "oracle",
            "states",
            "compared",
            "max err lb",
            "max err ub",
            "tolerance",
            "failures",
            "covered by twin",
            "out of tol.",
            "agreed infeasible",
            "verdict",
        ],
        rows,
        "Per parameter set and oracle: states checked and compared (viable states the oracle "
        "solved), largest |closed form - oracle| (rad/s^2; inner value for horizon oracles), "
        "tolerance and verdict; condition: the set satisfies (11), the robust or the jerk "
        f"condition. A pair passes on at least {MIN_COMPARED} compared states. Covered by twin: "
        "solver failures at states where the other solver of the same horizon program "
        "(Ipopt or Clarabel) gave an agreeing answer; not failures. Not applicable: the "
        "oracle has no variant for the kind of set; it was not run there, and the set's "
        "verdict reads the other oracles.",
    )


def parameter_set_table(cert: Certificate) -> Table:
    """One row per parameter set: limits, its condition, N*, the measured verdict ``exact``
    and the compared states it rests on."""
    columns = model_columns()
    rows = []
    for p in cert.parameter_sets:
        horizon = {k: v.get("n_steps") for k, v in p.oracle_options.items() if v}
        rows.append(
            [
                p.name,
                f"[{num(p.q_min)}, {num(p.q_max)}]",
                num(p.dq_max),
                num(p.ddq_max),
                num(p.dt),
                *(
                    ABSENT if p.model_keys.get(key) is None else num(p.model_keys[key])
                    for key in columns
                ),
                yes_no(p.condition_11),
                num(p.stopping_steps),
                ", ".join(f"{k} {v}" for k, v in horizon.items() if v is not None) or ABSENT,
                num(p.n_states),
                yes_no(p.exact),
                num(p.exact_support),
            ]
        )
    return Table(
        [
            "parameter set",
            "q range [rad]",
            "dq_max [rad/s]",
            "ddq_max [rad/s^2]",
            "dt [s]",
            *(f"{key} [{unit}]" for key, unit in columns.items()),
            "condition",
            "N*",
            "horizon N",
            "states",
            "exact (measured)",
            "exact on (compared states)",
        ],
        rows,
        "Parameter sets. `exact` is the measured verdict: under (11) every oracle agrees; "
        "outside (11) the closed form agrees with the inner horizon oracle on every state; "
        f"true on fewer than {MIN_COMPARED} compared states it decides nothing. A robust set "
        "has the robust condition in place of (11) and half the states, a set with a jerk "
        "limit has states (q, dq, the previous command), the jerk oracles, the jerk condition "
        "of the closed form in place of (11) (docs/jerk_oracles.md) and samples x 10 / N* states, "
        "a velocity set (command = velocity) states (q, the last velocity command), the "
        "velocity programs, no condition (exact for every set: docs/velocity_oracles.md) and "
        "samples / 10 states (verify/sampling/budget.py: the floor every set gets).",
    )


def settle_table(cert: Certificate) -> list[Table]:
    """One row per settle set (``docs/settling_oracles.md``): the checks of its closed form
    besides the oracles' rows; no table when the campaign has none."""
    rows = [
        [
            p.name,
            num(c.n_checked),
            f"{num(c.endpoints_proven)} ({num(c.endpoint_failures)} not)",
            num(c.endpoint_margin),
            ABSENT if c.max_inclusion_excess is None else num(c.max_inclusion_excess),
            num(c.inclusion_failures),
            "pass" if c.passed else "too few" if not c.enough_evidence else "FAIL",
        ]
        for p in cert.parameter_sets
        if (c := p.settle_check) is not None
    ]
    if not rows:
        return []
    header = [
        "settle set",
        "states checked",
        "ends proven",
        "margin [rad/s^2]",
        "largest excess over the exact interval",
        "beyond it",
        "verdict",
    ]
    return [
        Table(
            header,
            rows,
            "Settle sets (settle = true): their bounds under test are the settling bounds "
            "(a stop at rest at a sample without reversing). Besides the oracles' rows, at "
            "every viable state with a settling interval each end is proven in exact "
            "arithmetic within the margin of the settling problem's (the command that far "
            "beyond inadmissible, one that far inside admissible), and the interval lies "
            "inside the exact one (Algorithm 3's) to the same margin (docs/settling_oracles.md).",
        )
    ]


def coverage_tables(cert: Certificate) -> list[Table]:
    """States per sampler stratum (total and per set) and per Fig. 3 region."""
    tables = []
    regions = cert.regions
    total = sum(regions.values()) or 1
    if regions:
        tables.append(
            Table(
                ["stratum", "states", "share"],
                [[k, str(v), f"{100 * v / total:.1f} %"] for k, v in regions.items()],
                "States per sampler stratum, all parameter sets.",
            )
        )
    fig3 = cert.fig3_regions
    if fig3:
        total3 = sum(fig3.values()) or 1
        tables.append(
            Table(
                ["Fig. 3 region (active upper bound)", "states", "share"],
                [[k, str(v), f"{100 * v / total3:.1f} %"] for k, v in fig3.items()],
                "States per Fig. 3 region of their upper bound (core.paper.upper_bound_region).",
            )
        )
    strata = list(regions)
    sets = cert.parameter_sets
    if strata and sets:
        rows = [[p.name] + [str(p.regions.get(s, 0)) for s in strata] for p in sets]
        tables.append(
            Table(
                ["parameter set", *strata],
                rows,
                "States per stratum and parameter set (0: the stratum is empty for these "
                "limits, its share went to the others).",
            )
        )
    return tables


def section(ctx: Context) -> Section:
    section = Section("Certification")
    cert = ctx.inputs.certificate
    if cert is None:
        return section.add(missing("the certification tables", registry.CERTIFICATE, ctx.inputs))
    return section.add(
        summary_paragraph(cert),
        oracle_table(cert),
        parameter_set_table(cert),
        detail_table(cert),
        *settle_table(cert),
        "Coverage of the state space by the stratified sampler:",
        *coverage_tables(cert),
    )
