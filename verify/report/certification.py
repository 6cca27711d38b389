"""The certification section: the certificate's verdicts, coverage and the study outside (11).

Everything here is read from ``certificate.json`` and ``campaign.sqlite`` (opened read-only);
the horizon-convergence study lives in :mod:`verify.report.horizon`.
"""

from __future__ import annotations

import math
import sqlite3
from pathlib import Path

import numpy as np

from core import JointLimits
from core.paper import max_viable_velocity, min_viable_velocity

from .document import Figure, Table
from .formatting import ABSENT, num, yes_no
from .inputs import get
from .style import LIMIT_STYLE, new_figure, save


def _verdict(entry: dict) -> str:
    if not entry.get("condition_11", True):
        return "measured (outside (11))"
    passed = entry.get("passed")
    return ABSENT if passed is None else ("pass" if passed else "FAIL")


def summary_paragraph(cert: dict) -> str:
    certified = cert.get("certified")
    scope = cert.get("scope", {})
    sets = scope.get("certified_sets", [])
    measured = scope.get("measured_only_sets", [])
    oracles = ", ".join(cert.get("oracles", {})) or ABSENT
    states = get(cert, "config", "samples")
    text = (
        f"Certified: {yes_no(certified)}. Oracles: {oracles}. Parameter sets satisfying (11), "
        f"which decide the verdict: {len(sets)}; violating it, only measured: {len(measured)}"
    )
    if states is not None:
        text += f"; {states} states per set (seed {get(cert, 'config', 'seed', default='?')})"
    return text + "."


def oracle_table(cert: dict) -> Table:
    """One row per oracle: its totals over the sets satisfying (11)."""
    rows = []
    for name, o in cert.get("oracles", {}).items():
        rows.append(
            [
                name,
                num(o.get("n_sets")),
                num(o.get("n_states")),
                num(o.get("n_compared")),
                num(o.get("max_abs_err_lb")),
                num(o.get("max_abs_err_ub")),
                num(o.get("tolerance")),
                num(o.get("failures")),
                num(o.get("out_of_tolerance")),
                "pass" if o.get("passed") else "FAIL",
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
            "out of tol.",
            "verdict",
        ],
        rows,
        "Per oracle, over the parameter sets satisfying (11) (the scope of the certificate).",
    )


def detail_table(cert: dict) -> Table:
    """One row per (parameter set, oracle)."""
    rows = []
    for e in cert.get("details", []):
        rows.append(
            [
                str(e.get("parameter_set", ABSENT)),
                yes_no(e.get("condition_11")),
                str(e.get("oracle", ABSENT)),
                num(e.get("n_states")),
                num(e.get("n_compared")),
                num(e.get("max_abs_err_lb")),
                num(e.get("max_abs_err_ub")),
                num(e.get("tolerance")),
                num(e.get("failures")),
                num(e.get("out_of_tolerance")),
                num(e.get("agreed_infeasible")),
                _verdict(e),
            ]
        )
    return Table(
        [
            "parameter set",
            "(11)",
            "oracle",
            "states",
            "compared",
            "max err lb",
            "max err ub",
            "tolerance",
            "failures",
            "out of tol.",
            "agreed infeasible",
            "verdict",
        ],
        rows,
        "Per parameter set and oracle: states checked, largest |closed form - oracle| "
        "(rad/s^2; inner value for horizon oracles), tolerance and verdict.",
    )


def parameter_set_table(cert: dict) -> Table:
    """One row per parameter set: limits, (11), N*, the measured verdict ``exact``."""
    rows = []
    for p in cert.get("parameter_sets", []):
        horizon = {k: v.get("n_steps") for k, v in (p.get("oracle_options") or {}).items() if v}
        rows.append(
            [
                str(p.get("name", ABSENT)),
                f"[{num(p.get('q_min'))}, {num(p.get('q_max'))}]",
                num(p.get("dq_max")),
                num(p.get("ddq_max")),
                num(p.get("dt")),
                yes_no(p.get("condition_11")),
                num(p.get("stopping_steps")),
                ", ".join(f"{k} {v}" for k, v in horizon.items() if v is not None) or ABSENT,
                num(p.get("n_states")),
                yes_no(p.get("exact")),
            ]
        )
    return Table(
        [
            "parameter set",
            "q range [rad]",
            "dq_max [rad/s]",
            "ddq_max [rad/s^2]",
            "dt [s]",
            "(11)",
            "N*",
            "horizon N",
            "states",
            "exact (measured)",
        ],
        rows,
        "Parameter sets. `exact` is the measured verdict: under (11) every oracle passes; "
        "outside (11) the closed form agrees with the inner horizon oracle on every state.",
    )


def coverage_tables(cert: dict) -> list[Table]:
    """States per sampler stratum (total and per set) and per Fig. 3 region."""
    tables = []
    regions = cert.get("regions") or {}
    total = sum(regions.values()) or 1
    if regions:
        tables.append(
            Table(
                ["stratum", "states", "share"],
                [[k, str(v), f"{100 * v / total:.1f} %"] for k, v in regions.items()],
                "States per sampler stratum, all parameter sets.",
            )
        )
    fig3 = cert.get("fig3_regions") or {}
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
    sets = [p for p in cert.get("parameter_sets", []) if p.get("regions") is not None]
    if strata and sets:
        rows = [[str(p.get("name"))] + [str(p["regions"].get(s, 0)) for s in strata] for p in sets]
        tables.append(
            Table(
                ["parameter set", *strata],
                rows,
                "States per stratum and parameter set (0: the stratum is empty for these "
                "limits, its share went to the others).",
            )
        )
    return tables


# -- the study outside (11) -------------------------------------------------------------------


def read_rows(store: Path, parameter_set: str) -> list[dict]:
    """The ``results`` rows of one set from ``campaign.sqlite``, opened read-only."""
    connection = sqlite3.connect(f"file:{store}?mode=ro", uri=True)
    try:
        connection.row_factory = sqlite3.Row
        cursor = connection.execute(
            "SELECT * FROM results WHERE parameter_set = ? ORDER BY state_index, oracle",
            (parameter_set,),
        )
        return [dict(row) for row in cursor]
    finally:
        connection.close()


def _finite(value) -> bool:
    return value is not None and math.isfinite(value)


def counterexamples(rows: list[dict], horizon_oracles=("socp", "ipopt")) -> dict:
    """Where the closed form disagrees with (4) truncated at a long horizon.

    * ``unsavable``: states in ``Vc`` (viable by eq. (10)) that the inner horizon oracle finds
      infeasible: the closed form offers an interval, yet no acceleration sequence of that
      horizon keeps the joint within its limits; ``outer_infeasible`` marks the ones where
      even the outer problem (a relaxation of (4)) is infeasible, a proof they are outside V;
    * ``excess``: compared states sorted by how much more the closed form admits,
      ``max(cf_ub - ub_inner, lb_inner - cf_lb)``.
    """
    horizon = [r for r in rows if r.get("oracle") in horizon_oracles]
    unsavable, excess = [], []
    for r in horizon:
        if r["viable"] and r["status"] == "infeasible":
            outer = not (_finite(r.get("lb_outer")) or _finite(r.get("ub_outer")))
            unsavable.append({**r, "outer_infeasible": outer})
        elif r["viable"] and r["status"] == "ok" and _finite(r.get("ub")):
            amount = max(r["cf_ub"] - r["ub"], r["lb"] - r["cf_lb"])
            excess.append({**r, "excess": amount})
    unsavable.sort(key=lambda r: -(r["cf_ub"] - r["cf_lb"]))
    excess.sort(key=lambda r: -r["excess"])
    return {"unsavable": unsavable, "excess": excess}


def _condition_parts(p: dict) -> str:
    span = p["q_max"] - p["q_min"]
    h = p["dt"] * p["dt"] * p["ddq_max"]
    v = p["dt"] * p["ddq_max"]
    return (
        f"q_max - q_min = {span:g} {'>=' if span >= h else '<'} dt^2 ddq_max = {h:g}; "
        f"dq_max = {p['dq_max']:g} {'>=' if p['dq_max'] >= v else '<'} dt ddq_max = {v:g}"
    )


def outside_11_blocks(cert: dict, store: Path | None, out_dir: Path) -> list:
    """Per set violating (11): what fails, the measured excess and the worst counterexample."""
    sets = [p for p in cert.get("parameter_sets", []) if p.get("condition_11") is False]
    if not sets:
        return ["No parameter set of this campaign violates (11): nothing to measure there."]
    blocks: list = []
    rows = []
    for p in sets:
        m = p.get("outside_11") or {}
        rows.append(
            [
                str(p.get("name")),
                _condition_parts(p) if all(k in p for k in ("q_min", "dt")) else ABSENT,
                yes_no(p.get("exact")),
                num(m.get("ub_excess")),
                num(m.get("lb_excess")),
                num(m.get("no_horizon_can_save")),
                ", ".join(
                    f"{k} {v}" for k, v in (m.get("outer_infeasible_too_by_oracle") or {}).items()
                )
                or ABSENT,
            ]
        )
    blocks.append(
        Table(
            [
                "parameter set",
                "condition (11)",
                "exact",
                "ub excess [rad/s^2]",
                "lb excess [rad/s^2]",
                "viable by Vc, infeasible for (4)",
                "... also outer-infeasible",
            ],
            rows,
            "Sets violating (11): `ub excess` is the largest ub_closed_form - ub_inner (how much "
            "more the closed form admits than the horizon oracle), `lb excess` the mirror.",
        )
    )
    if store is None:
        blocks.append(
            "The worst counterexamples need `campaign.sqlite` (written by `python -m verify "
            "certify`); it is absent, so only the certificate's totals are shown."
        )
        return blocks
    for p in sets:
        name = p.get("name")
        found = counterexamples(read_rows(store, name))
        blocks.extend(_counterexample_blocks(p, found))
        figure = out_dir / f"outside11_{_slug(name)}.png"
        if _outside_figure(p, read_rows(store, name), found, figure):
            blocks.append(
                Figure(
                    f"{out_dir.name}/{figure.name}",
                    f"{name}: the sampled states in the (q, dq) plane. Vc (eqs. (8)-(10)) "
                    "is outlined; crosses: viable by Vc but infeasible for the horizon "
                    "oracle; triangles: the closed form admits more than the oracle.",
                )
            )
    return blocks


def _slug(name) -> str:
    return "".join(c if c.isalnum() else "_" for c in str(name))


def _counterexample_blocks(p: dict, found: dict) -> list:
    name = p.get("name")
    blocks = []
    if found["unsavable"]:
        worst = found["unsavable"][0]
        blocks.append(
            f"Worst counterexample of `{name}`: state (q, dq) = ({worst['q']:.6g} rad, "
            f"{worst['dq']:.6g} rad/s), stratum `{worst['stratum']}`, is in Vc and Algorithm 3 "
            f"returns [{worst['cf_lb']:.6g}, {worst['cf_ub']:.6g}] rad/s^2, but the "
            f"{worst['oracle']} horizon oracle finds no feasible sequence"
            + (
                " (and the outer problem, a relaxation of (4), is infeasible too: the state is "
                "outside V)."
                if worst["outer_infeasible"]
                else "."
            )
        )
    rows = [
        [
            str(r["oracle"]),
            f"{r['q']:.6g}",
            f"{r['dq']:.6g}",
            str(r["stratum"]),
            f"[{r['cf_lb']:.5g}, {r['cf_ub']:.5g}]",
            "infeasible" if r["status"] == "infeasible" else f"[{r['lb']:.5g}, {r['ub']:.5g}]",
            "infeasible" if r.get("outer_infeasible") else num(r.get("excess")),
        ]
        for r in (found["unsavable"][:5] + found["excess"][:5])
        if r["status"] == "infeasible" or r["excess"] > 0.0
    ]
    if rows:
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
                rows,
                f"`{name}`: the states where Algorithm 3 admits accelerations that (4) does "
                "not (at most five of each kind).",
            )
        )
    else:
        blocks.append(f"`{name}`: no state where the closed form admits more than (4).")
    return blocks


def _outside_figure(p: dict, rows: list[dict], found: dict, path: Path) -> bool:
    try:
        limits = JointLimits(p["q_min"], p["q_max"], p["dq_max"], p["ddq_max"])
    except (KeyError, ValueError):
        return False
    states = {(r["state_index"]): r for r in rows}
    if not states:
        return False
    fig, ax = new_figure(width=7.0, height=4.5)
    q = np.linspace(limits.q_min[0], limits.q_max[0], 400)
    top = np.minimum(max_viable_velocity(q, limits), limits.dq_max[0])
    bottom = np.maximum(min_viable_velocity(q, limits), -limits.dq_max[0])
    ax.plot(q, top, label="boundary of Vc", **LIMIT_STYLE)
    ax.plot(q, bottom, **LIMIT_STYLE)
    ax.plot([q[0], q[0]], [bottom[0], top[0]], **LIMIT_STYLE)
    ax.plot([q[-1], q[-1]], [bottom[-1], top[-1]], **LIMIT_STYLE)
    all_q = np.array([r["q"] for r in states.values()])
    all_dq = np.array([r["dq"] for r in states.values()])
    ax.scatter(all_q, all_dq, s=12, color="#999999", label="sampled states")
    bad = {(r["q"], r["dq"]) for r in found["unsavable"]}
    if bad:
        bq, bdq = zip(*bad, strict=True)
        ax.scatter(bq, bdq, marker="x", s=50, color="#d62728", label="in Vc, infeasible for (4)")
    worse = {(r["q"], r["dq"]) for r in found["excess"] if r["excess"] > 1e-6}
    if worse:
        wq, wdq = zip(*worse, strict=True)
        ax.scatter(wq, wdq, marker="^", s=40, color="#ff7f0e", label="closed form admits more")
    ax.set_xlabel("q [rad]")
    ax.set_ylabel("dq [rad/s]")
    ax.set_title(f"{p.get('name')}: dt {p['dt']:g} s violates (11)", fontsize=10)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, path)
    return True
