"""``DIR/certificate.json``: the verdict of a campaign, computed from its store alone.

Definitions (also written into the certificate under ``definitions``):

* A row is one (parameter set, state, oracle). The closed form is Algorithm 3
  (:func:`core.acc_bounds`), ``viable`` is :func:`core.is_viable` (``Vc``, eq. (10)).
* **Compared** rows: the state is viable and the oracle solved it (status ``ok``). Only they
  enter ``max_abs_err_lb = max |lb_closed_form - lb_oracle|`` and ``max_abs_err_ub``
  (for horizon oracles, against the *inner* value: exact under (11) with ``N >= N*``).
* **Agreed infeasible**: not viable, and the oracle says ``infeasible`` (expected).
* **Borderline**: the state's viability margin (distance to the boundary of ``Vc`` in units
  of ``dq_max``) is within ``boundary_slack`` of zero *and* the closed-form interval has
  shrunk to (nearly) one point, ``ub - lb <= 4 boundary_slack max(1, dq_max / (ddq_max dt))
  ddq_max`` (the width that such a margin leaves next to the curve (8)/(9)). A solver with a
  feasibility tolerance cannot decide feasibility there, so either answer is accepted; a
  borderline viable state that the oracle solves is compared. Corners ``(q_max, 0)`` and the
  velocity limit have margin 0 but a wide interval: they are not borderline.
* **Agreed empty**: viable, but Algorithm 3 found the interval empty (its documented policy
  returned one point, ``repaired``), and the oracle says ``infeasible``: agreement.
* **Failures** (``failures``): solver failures (status other than ``ok``/``infeasible``,
  including exceptions and oracles that could not be built), *false infeasible* (viable,
  closed-form interval not empty, not borderline, oracle infeasible) and *false feasible*
  (not viable, not borderline, oracle ok). Under (11) ``V = Vc``, so each is a disagreement
  or a missing answer; none is dropped.
* A (set, oracle) pair **passes** when its tolerance is finite, every state has a row,
  ``failures == 0`` and every compared row is within the tolerance.
* ``certified``: at least one parameter set satisfies (11), and on every such set every
  oracle passes. Sets violating (11) never affect ``certified``; their ``exact`` is measured.
* ``exact`` (per set): under (11), every oracle passes. Outside (11), the closed form agrees
  with the inner horizon oracle(s) on every state: no compared row out of tolerance, no
  viable non-borderline state they find infeasible, no solver failure. Also reported there:
  ``ub_excess`` (largest ``ub_closed_form - ub_inner``, how much more the closed form admits),
  ``lb_excess`` (largest ``lb_inner - lb_closed_form``) and ``no_horizon_can_save``, the
  states that ``Vc`` calls viable but the inner horizon oracle finds infeasible.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path

from core.paper import Region
from verify.parameters import ParameterSet
from verify.store import ResultRow

CERTIFICATE_NAME = "certificate.json"
#: Oracles whose bounds are the inner values of a truncated (4) (see verify.campaign).
HORIZON_ORACLES = ("ipopt", "socp")

DEFINITIONS = {
    "compared": "viable state (core.is_viable) that the oracle solved (status ok); only these "
    "enter max_abs_err_lb/ub = max |closed form - oracle| (inner value for horizon oracles)",
    "agreed_infeasible": "state outside Vc that the oracle calls infeasible (expected)",
    "agreed_empty": "state inside Vc where Algorithm 3 itself found the interval empty "
    "(core's empty-interval policy fired) and the oracle calls it infeasible: agreement",
    "borderline": "|viability margin| <= boundary_slack (margin: distance to the boundary of "
    "Vc in units of dq_max) and closed-form width ub - lb <= 4 boundary_slack "
    "max(1, dq_max / (ddq_max dt)) ddq_max; either feasibility answer is accepted there",
    "failures": "solver failures + false infeasible (viable, closed-form interval not empty, "
    "not borderline, oracle infeasible) + false feasible (not viable, not borderline, oracle ok)",
    "passed": "finite tolerance, a row for every state, no failures, every compared row "
    "within tolerance",
    "certified": "some set satisfies (11) and every oracle passes on every such set",
    "exact": "under (11): every oracle passes; outside (11): the closed form agrees with "
    "the inner horizon oracle(s) on every state within tolerance (no out-of-tolerance, no "
    "false infeasible, no solver failure)",
    "no_horizon_can_save": "states viable by Vc that the inner horizon oracle finds infeasible",
    "closed_form_empty_too": "of those, states where Algorithm 3 found the interval empty "
    "too (its policy point was returned): the closed form does not claim them",
    "outer_infeasible_too": "of those, states where the outer problem (no terminal "
    "constraint: a relaxation of (4)) is infeasible too, which proves them outside V",
    "ub_excess": "max(ub_closed_form - ub_inner) over compared states: how much more the "
    "closed form admits than the horizon oracle",
    "lb_excess": "max(lb_inner - lb_closed_form) over compared states",
}


def _max(values: Iterable[float]) -> float | None:
    values = [v for v in values if v is not None and math.isfinite(v)]
    return max(values) if values else None


def _clean(value):
    """JSON-safe copy: non-finite floats become ``None``."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    return value


def _state(row: ResultRow) -> dict:
    return {
        "state_index": row.state_index,
        "q": row.q,
        "dq": row.dq,
        "stratum": row.stratum,
        "closed_form": [row.cf_lb, row.cf_ub],
        "oracle": [row.lb, row.ub],
        "status": row.status,
    }


def _status_kind(status: str) -> str:
    if status in ("ok", "infeasible"):
        return status
    return status.split(":", 1)[0][:40] if status.startswith("error") else status[:60]


def is_borderline(params: ParameterSet, row: ResultRow, boundary_slack: float) -> bool:
    """Whether feasibility at the row's state is beyond what a solver can decide."""
    steps = max(1.0, params.dq_max / (params.ddq_max * params.dt))
    width = 4.0 * boundary_slack * steps * params.ddq_max
    return abs(row.margin) <= boundary_slack and row.cf_ub - row.cf_lb <= width


def evaluate_pair(
    params: ParameterSet,
    oracle: str,
    rows: Sequence[ResultRow],
    n_expected: int,
    tolerance: tuple[float, str] | None,
    boundary_slack: float,
) -> dict:
    """The verdict of one oracle on one parameter set (see the module docstring)."""
    tol, justification = tolerance if tolerance is not None else (math.nan, "no tolerance")
    compared = [r for r in rows if r.viable and r.status == "ok"]
    borderline = [is_borderline(params, r, boundary_slack) for r in rows]
    solver_failures = [r for r in rows if r.status not in ("ok", "infeasible")]
    viable_infeasible = [
        (r, b)
        for r, b in zip(rows, borderline, strict=True)
        if r.viable and r.status == "infeasible" and not r.repaired
    ]
    # Viable by Vc, but Algorithm 3 found its interval empty (and returned the policy point):
    # the closed form agrees that nothing is admissible (outside (11) only, or an ulp).
    agreed_empty = sum(1 for r in rows if r.viable and r.status == "infeasible" and r.repaired)
    outside_ok = [
        (r, b) for r, b in zip(rows, borderline, strict=True) if not r.viable and r.status == "ok"
    ]
    false_infeasible = [r for r, b in viable_infeasible if not b]
    borderline_infeasible = sum(1 for _, b in viable_infeasible if b)
    false_feasible = [r for r, b in outside_ok if not b]
    borderline_feasible = sum(1 for _, b in outside_ok if b)
    agreed_infeasible = sum(1 for r in rows if not r.viable and r.status == "infeasible")
    within = math.isfinite(tol)
    out_of_tolerance = [r for r in compared if not (within and max(r.err_lb, r.err_ub) <= tol)]
    failures = len(solver_failures) + len(false_infeasible) + len(false_feasible)
    passed = within and len(rows) == n_expected and failures == 0 and not out_of_tolerance
    worst_lb = max(compared, key=lambda r: r.err_lb, default=None)
    worst_ub = max(compared, key=lambda r: r.err_ub, default=None)
    statuses: dict[str, int] = {}
    for r in rows:
        kind = _status_kind(r.status)
        statuses[kind] = statuses.get(kind, 0) + 1
    entry = {
        "parameter_set": params.name,
        "oracle": oracle,
        "condition_11": params.condition_11,
        "n_states": len(rows),
        "n_expected": n_expected,
        "n_compared": len(compared),
        "max_abs_err_lb": worst_lb.err_lb if worst_lb else None,
        "max_abs_err_ub": worst_ub.err_ub if worst_ub else None,
        "tolerance": tol,
        "tolerance_justification": justification,
        "failures": failures,
        "solver_failures": len(solver_failures),
        "false_infeasible": len(false_infeasible),
        "false_feasible": len(false_feasible),
        "borderline_infeasible": borderline_infeasible,
        "borderline_feasible": borderline_feasible,
        "agreed_infeasible": agreed_infeasible,
        "agreed_empty": agreed_empty,
        "out_of_tolerance": len(out_of_tolerance),
        "status_counts": dict(sorted(statuses.items())),
        "passed": bool(passed),
        "worst_lb": _state(worst_lb) if worst_lb else None,
        "worst_ub": _state(worst_ub) if worst_ub else None,
        "first_failure": _state((solver_failures + false_infeasible + false_feasible)[0])
        if failures
        else None,
        "timing": {
            "solve_time_total_s": sum(r.solve_time for r in rows),
            "solve_time_max_s": _max(r.solve_time for r in rows),
        },
    }
    if oracle in HORIZON_ORACLES:
        entry["max_gap_ub"] = _max(r.ub_outer - r.ub for r in compared)
        entry["max_gap_lb"] = _max(r.lb - r.lb_outer for r in compared)
        entry["ub_excess"] = _max(r.cf_ub - r.ub for r in compared)
        entry["lb_excess"] = _max(r.lb - r.cf_lb for r in compared)
        entry["no_horizon_can_save"] = sum(1 for r in rows if r.viable and r.status == "infeasible")
        entry["closed_form_empty_too"] = sum(
            1 for r in rows if r.viable and r.status == "infeasible" and r.repaired
        )
        # ... of which even the outer problem (no terminal constraint, a relaxation of (4))
        # is infeasible: a proof that the state is outside V, whatever the horizon.
        entry["outer_infeasible_too"] = sum(
            1
            for r in rows
            if r.viable
            and r.status == "infeasible"
            and not (math.isfinite(r.lb_outer) or math.isfinite(r.ub_outer))
        )
    return entry


def _outside_11(params: ParameterSet, pairs: list[dict]) -> dict:
    """Measured exactness of a set violating (11), from its inner horizon oracle(s)."""
    horizon = [e for e in pairs if e["oracle"] in HORIZON_ORACLES]
    if not horizon:
        return {"exact": False, "reason": "no horizon oracle in the campaign", "horizon": []}
    exact = all(
        e["n_states"] == e["n_expected"]
        and e["solver_failures"] == 0
        and e["false_infeasible"] == 0
        and e["false_feasible"] == 0
        and e["out_of_tolerance"] == 0
        and e["tolerance"] is not None
        and math.isfinite(e["tolerance"])
        for e in horizon
    )
    return {
        "exact": bool(exact),
        "horizon_oracles": [e["oracle"] for e in horizon],
        "ub_excess": _max(e["ub_excess"] for e in horizon),
        "lb_excess": _max(e["lb_excess"] for e in horizon),
        "no_horizon_can_save": max(e["no_horizon_can_save"] for e in horizon),
        "no_horizon_can_save_by_oracle": {e["oracle"]: e["no_horizon_can_save"] for e in horizon},
        "closed_form_empty_too_by_oracle": {
            e["oracle"]: e["closed_form_empty_too"] for e in horizon
        },
        "outer_infeasible_too_by_oracle": {e["oracle"]: e["outer_infeasible_too"] for e in horizon},
        "out_of_tolerance_by_oracle": {e["oracle"]: e["out_of_tolerance"] for e in horizon},
    }


def build_certificate(
    config: dict,
    parameter_sets: Sequence[ParameterSet],
    rows: Sequence[ResultRow],
    tolerances: dict[tuple[str, str], tuple[float, str]],
    strata: dict[str, dict[str, int]],
    timing: dict | None = None,
) -> dict:
    """The certificate (a JSON-able dict) from the store's rows and tolerances.

    Args:
        config: The campaign configuration (:meth:`verify.campaign.CampaignConfig.as_dict`).
        parameter_sets: The sets, in campaign order.
        rows: Every result row.
        tolerances: ``(set, oracle) -> (value, justification)``.
        strata: ``set -> stratum -> number of states`` (the sampler's counts).
        timing: Wall time etc.; kept under ``timing``, outside what two runs must share.
    """
    oracles = list(config["oracles"])
    slack = float(config["boundary_slack"])
    by_pair: dict[tuple[str, str], list[ResultRow]] = {}
    for row in rows:
        by_pair.setdefault((row.parameter_set, row.oracle), []).append(row)
    details = []
    entries = []
    for params in parameter_sets:
        n_expected = sum(strata[params.name].values())
        pairs = [
            evaluate_pair(
                params,
                oracle,
                by_pair.get((params.name, oracle), []),
                n_expected,
                tolerances.get((params.name, oracle)),
                slack,
            )
            for oracle in oracles
        ]
        details.extend(pairs)
        entry = {**params.to_dict(), "condition_11": params.condition_11}
        if params.condition_11:
            entry["exact"] = all(e["passed"] for e in pairs)
        else:
            measured = _outside_11(params, pairs)
            entry["exact"] = measured.pop("exact")
            entry["outside_11"] = measured
        entry["stopping_steps"] = params.stopping_steps
        entry["oracle_options"] = config["oracle_options"][params.name]
        entry["passed"] = {e["oracle"]: e["passed"] for e in pairs}
        entry["n_states"] = n_expected
        entry["regions"] = {k: v for k, v in strata[params.name].items() if v}
        entries.append(entry)

    certified_sets = [p.name for p in parameter_sets if p.condition_11]
    summary = {}
    for oracle in oracles:
        pairs = [e for e in details if e["oracle"] == oracle and e["condition_11"]]
        tolerances_11 = [e["tolerance"] for e in pairs]
        summary[oracle] = {
            "scope": "parameter sets satisfying (11)",
            "n_sets": len(pairs),
            "n_states": sum(e["n_states"] for e in pairs),
            "n_compared": sum(e["n_compared"] for e in pairs),
            "max_abs_err_lb": _max(e["max_abs_err_lb"] for e in pairs),
            "max_abs_err_ub": _max(e["max_abs_err_ub"] for e in pairs),
            "tolerance": _max(tolerances_11),
            "failures": sum(e["failures"] for e in pairs),
            "out_of_tolerance": sum(e["out_of_tolerance"] for e in pairs),
            "agreed_infeasible": sum(e["agreed_infeasible"] for e in pairs),
            "passed": bool(pairs) and all(e["passed"] for e in pairs),
            "tolerance_justifications": sorted({e["tolerance_justification"] for e in pairs}),
            "timing": {"solve_time_total_s": sum(e["timing"]["solve_time_total_s"] for e in pairs)},
        }

    regions: dict[str, int] = {}
    for counts in strata.values():
        for name, count in counts.items():
            regions[name] = regions.get(name, 0) + count
    fig3: dict[str, int] = {}
    seen = set()
    for row in rows:
        key = (row.parameter_set, row.state_index)
        if key not in seen:
            seen.add(key)
            name = Region(row.region).name.lower()
            fig3[name] = fig3.get(name, 0) + 1

    certified = bool(certified_sets) and all(e["passed"] for e in details if e["condition_11"])
    certificate = {
        "certified": certified,
        "scope": {
            "certified_sets": certified_sets,
            "measured_only_sets": [p.name for p in parameter_sets if not p.condition_11],
        },
        "oracles": summary,
        "parameter_sets": entries,
        "regions": regions,
        "fig3_regions": dict(sorted(fig3.items())),
        "details": details,
        "config": config,
        "definitions": DEFINITIONS,
        "timing": timing or {},
    }
    return _clean(certificate)


def write_certificate(certificate: dict, path: str | Path) -> Path:
    path = Path(path)
    path.write_text(json.dumps(certificate, indent=2, allow_nan=False) + "\n")
    return path


def _fmt(value, spec: str = ".2e") -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return format(value, spec)
    return str(value)


def format_summary(certificate: dict) -> str:
    """The table printed at the end of a campaign: one line per (set, oracle)."""
    header = (
        f"{'parameter set':<26} {'(11)':<4} {'oracle':<6} {'states':>6} {'cmp':>5} "
        f"{'err lb':>9} {'err ub':>9} {'tol':>9} {'fail':>4} {'verdict':<7}"
    )
    lines = [header, "-" * len(header)]
    for e in certificate["details"]:
        verdict = ("pass" if e["passed"] else "FAIL") if e["condition_11"] else "measure"
        lines.append(
            f"{e['parameter_set']:<26} {'yes' if e['condition_11'] else 'no':<4} "
            f"{e['oracle']:<6} {e['n_states']:>6} {e['n_compared']:>5} "
            f"{_fmt(e['max_abs_err_lb']):>9} {_fmt(e['max_abs_err_ub']):>9} "
            f"{_fmt(e['tolerance']):>9} {e['failures']:>4} {verdict:<7}"
        )
    lines.append("")
    for p in certificate["parameter_sets"]:
        if not p["condition_11"]:
            m = p["outside_11"]
            lines.append(
                f"{p['name']}: violates (11); exact={str(p['exact']).lower()} "
                f"(ub excess {_fmt(m.get('ub_excess'))}, lb excess {_fmt(m.get('lb_excess'))}, "
                f"viable by Vc but infeasible for the horizon oracle: "
                f"{m.get('no_horizon_can_save', '-')})"
            )
    regions = " ".join(f"{k}={v}" for k, v in certificate["regions"].items() if v)
    lines.append(f"states per stratum: {regions}")
    for name, o in certificate["oracles"].items():
        lines.append(
            f"{name}: {o['n_states']} states on {o['n_sets']} sets satisfying (11), "
            f"max err lb {_fmt(o['max_abs_err_lb'])} ub {_fmt(o['max_abs_err_ub'])}, "
            f"tolerance <= {_fmt(o['tolerance'])}, failures {o['failures']}: "
            f"{'pass' if o['passed'] else 'FAIL'}"
        )
    lines.append(f"certified: {str(certificate['certified']).lower()}")
    return "\n".join(lines)
