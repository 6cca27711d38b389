"""The study outside (11): what fails there, how much more the closed form admits, and the
worst counterexamples (from ``certificate.json`` and ``outside_11.json``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from verify.artifacts import registry
from verify.artifacts.certificate import MIN_COMPARED, ParameterSetVerdict
from verify.artifacts.outside_11 import Counterexample, Outside11Set
from verify.formatting import ABSENT, num, yes_no
from verify.status import INFEASIBLE

from ..document import Figure, Section, Table
from ..files import figure_name
from ..inputs import missing
from ..style import LIMIT_STYLE, new_figure, save
from .context import Context


def _condition_parts(p: ParameterSetVerdict) -> str:
    span = p.q_max - p.q_min
    h = p.dt * p.dt * p.ddq_max
    v = p.dt * p.ddq_max
    return (
        f"q_max - q_min = {span:g} {'>=' if span >= h else '<'} dt^2 ddq_max = {h:g}; "
        f"dq_max = {p.dq_max:g} {'>=' if p.dq_max >= v else '<'} dt ddq_max = {v:g}"
    )


def totals_table(sets: list[ParameterSetVerdict]) -> Table:
    rows = []
    for p in sets:
        m = p.outside_11
        assert m is not None
        rows.append(
            [
                p.name,
                _condition_parts(p) if p.condition == "(11)" else f"violates {p.condition}",
                yes_no(p.exact),
                num(p.exact_support),
                num(m.ub_excess),
                num(m.lb_excess),
                num(m.no_horizon_can_save),
                ", ".join(f"{k} {v}" for k, v in m.outer_infeasible_too_by_oracle.items())
                or ABSENT,
            ]
        )
    return Table(
        [
            "parameter set",
            "condition",
            "exact",
            "exact on (compared states)",
            "ub excess [rad/s^2]",
            "lb excess [rad/s^2]",
            "viable by Vc, infeasible for (4)",
            "... also outer-infeasible",
        ],
        rows,
        "Sets violating their condition ((11), the robust or the jerk condition): `ub excess` "
        "is the largest ub_closed_form - ub_inner (how much more the closed form admits than "
        "the horizon oracle), `lb excess` the mirror; `exact` true on fewer than "
        f"{MIN_COMPARED} compared states decides nothing.",
    )


def counterexample_blocks(s: Outside11Set) -> list:
    blocks: list = []
    if s.unsavable:
        worst = s.unsavable[0]
        blocks.append(
            f"Worst counterexample of `{s.name}`: state (q, dq) = ({worst.q:.6g} rad, "
            f"{worst.dq:.6g} rad/s), stratum `{worst.stratum}`, is in Vc and Algorithm 3 "
            f"returns [{worst.cf_lb:.6g}, {worst.cf_ub:.6g}] rad/s^2, but the "
            f"{worst.oracle} horizon oracle finds no feasible sequence"
            + (
                " (and the outer problem, a relaxation of (4), is infeasible too: the state is "
                "outside V)."
                if worst.outer_infeasible
                else "."
            )
        )

    def row(c: Counterexample) -> list[str]:
        infeasible = c.status == INFEASIBLE
        return [
            c.oracle,
            f"{c.q:.6g}",
            f"{c.dq:.6g}",
            c.stratum,
            f"[{c.cf_lb:.5g}, {c.cf_ub:.5g}]",
            "infeasible" if infeasible else f"[{c.lb:.5g}, {c.ub:.5g}]",
            "infeasible" if c.outer_infeasible else num(c.excess),
        ]

    shown = s.unsavable[:5] + [c for c in s.excess[:5] if (c.excess or 0.0) > 0.0]
    if shown:
        blocks.append(
            Table(
                [
                    "oracle",
                    "q [rad]",
                    "dq [rad/s]",
                    "stratum",
                    "closed form [lb, ub]",
                    "(4) inner [lb, ub]",
                    "excess [rad/s^2] / outer",
                ],
                [row(c) for c in shown],
                f"`{s.name}`: the states where Algorithm 3 admits accelerations that (4) does "
                "not (at most five of each kind).",
            )
        )
    else:
        blocks.append(f"`{s.name}`: no state where the closed form admits more than (4).")
    return blocks


def figure(s: Outside11Set, condition: str, path: Path) -> None:
    """The sampled states of ``s`` in the (q, dq) plane, with ``Vc`` and the counterexamples."""
    fig, ax = new_figure(width=7.0, height=4.5)
    q = np.asarray(s.boundary_q)
    top = np.minimum(s.boundary.upper, s.dq_max)
    bottom = np.maximum(s.boundary.lower, -s.dq_max)
    ax.plot(q, top, label="boundary of Vc", **LIMIT_STYLE)
    ax.plot(q, bottom, **LIMIT_STYLE)
    ax.plot([q[0], q[0]], [bottom[0], top[0]], **LIMIT_STYLE)
    ax.plot([q[-1], q[-1]], [bottom[-1], top[-1]], **LIMIT_STYLE)
    ax.scatter(s.q, s.dq, s=12, color="#999999", label="sampled states")
    bad = {(c.q, c.dq) for c in s.unsavable}
    if bad:
        bq, bdq = zip(*bad, strict=True)
        ax.scatter(bq, bdq, marker="x", s=50, color="#d62728", label="in Vc, infeasible for (4)")
    worse = {(c.q, c.dq) for c in s.excess if (c.excess or 0.0) > 1e-6}
    if worse:
        wq, wdq = zip(*worse, strict=True)
        ax.scatter(wq, wdq, marker="^", s=40, color="#ff7f0e", label="closed form admits more")
    ax.set_xlabel("q [rad]")
    ax.set_ylabel("dq [rad/s]")
    ax.set_title(f"{s.name}: dt {s.dt:g} s violates {condition}", fontsize=10)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, path)


def section(ctx: Context) -> Section:
    section = Section("The study outside (11)")
    cert = ctx.inputs.certificate
    if cert is None:
        return section.add(missing("the study outside (11)", registry.CERTIFICATE, ctx.inputs))
    sets = [p for p in cert.parameter_sets if p.outside_11 is not None]
    if not sets:
        return section.add(
            "No parameter set of this campaign violates (11): nothing to measure there."
        )
    section.add(totals_table(sets))
    study = ctx.inputs.outside_11
    if study is None:
        return section.add(missing("the worst counterexamples", registry.OUTSIDE_11, ctx.inputs))
    for s in study.sets:
        section.add(*counterexample_blocks(s))
        name = figure_name("outside11", s.name)
        figure(s, cert.parameter_set(s.name).condition, ctx.fig_dir / name)
        section.add(
            Figure(
                ctx.ref(name),
                f"{s.name}: the sampled states in the (q, dq) plane. Vc (eqs. (8)-(10)) "
                "is outlined; crosses: viable by Vc but infeasible for the horizon "
                "oracle; triangles: the closed form admits more than the oracle.",
            )
        )
    return section
