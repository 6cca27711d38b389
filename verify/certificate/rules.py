"""The pass/fail rules of the certificate: how one oracle's rows on one set are judged.

Definitions (also written into the certificate under ``definitions``):

* A row is one (parameter set, state, oracle). The closed form, ``viable`` (the state lies
  in the kernel), the margin and "(11)" below are those of the set's bounds model
  (:mod:`verify.models`): for a nominal set Algorithm 3 (:func:`core.acc_bounds`), ``Vc``
  (eq. (10)) and condition (11); each other model's are described by its entry in
  ``definitions`` (:attr:`verify.models.base.BoundsModel.definition`). A settling model's
  closed form is checked besides (:mod:`verify.certificate.settle_check`,
  ``docs/settling_oracles.md``).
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
  or a missing answer; none is dropped, except:
* **Re-examined** (``reexamined``): a compared row out of tolerance at a state where every
  other oracle agrees, whose disputed closed-form endpoint was proven within the tolerance
  exactly (:mod:`verify.campaign.reexamine`, the row's ``reexamined``): an agreeing answer,
  kept out of ``max_abs_err_lb/ub`` and listed in ``reexamined_states``.
* **Covered by the twin**: a solver failure of a horizon oracle at a state where its twin
  (:data:`verify.oracles.HORIZON_TWINS`: the other solver of the same program, with the same
  horizon) gave an agreeing answer (compared within its tolerance, agreed infeasible, agreed
  empty or borderline). The program then has an answer at that state and it agrees; one
  solver failing to reach it is counted (``solver_failures``, ``covered_by_twin``, the
  states in ``covered_states``) but is no failure. If both fail, both count the failure.
* **Bracketed** (``bracketed``, sets of a model whose horizon oracles bracket more than
  the horizon, :attr:`verify.models.base.BoundsModel.sandwich`: the envelope's layer, a
  restriction in the inner variant and a relaxation in the outer): a viable state whose
  closed-form interval lies in the bracket, each end between the inner and the outer value
  within the tolerance, while the bracket is open (inner and outer differ by more than the
  tolerance) or the inner value is off the closed form (out of tolerance, or inner
  infeasible while the closed form did not repair). The truncated problem is bracketed, not
  solved, there: not a failure and not evidence, kept out of ``max_abs_err_lb/ub``, listed
  in ``bracketed_states``.
* A (set, oracle) pair **agrees** when its tolerance is finite, every state has a row,
  ``failures == 0`` and every compared row is within the tolerance. It **passes** when it
  agrees on at least :data:`MIN_COMPARED` compared states (``enough_evidence``; a
  re-examined state, whose disputed endpoint was proven exactly, counts as one): agreement
  on a handful of states is no evidence of exactness. A pair with fewer compared states does
  not pass; its ``reason`` says how many it compared and ``samples_needed`` the ``--samples``
  estimated to give enough (from the set's share of compared states,
  :func:`samples_needed`).
* ``certified``: at least one parameter set satisfies (11), and on every such set every
  oracle passes. "Every oracle" of a set means, here and below, every oracle of the campaign
  that applies to it (:func:`verify.oracles.not_applicable`); the others are not run on it
  and the set lists them under ``not_applicable`` with the reason. Sets violating (11)
  never affect ``certified``; their ``exact`` is measured.
* ``exact`` (per set): under (11), every oracle agrees. Outside (11), the closed form agrees
  with the inner horizon oracle(s) on every state: no compared row out of tolerance, no
  viable non-borderline state they find infeasible, no solver failure the twin does not
  cover. ``exact_support`` is the number of compared states it rests on (the fewest over
  those oracles): ``exact`` true on fewer than :data:`MIN_COMPARED` states decides nothing,
  while one disagreement is a counterexample however few states were compared. Also
  reported outside (11):
  ``ub_excess`` (largest ``ub_closed_form - ub_inner``, how much more the closed form admits),
  ``lb_excess`` (largest ``lb_inner - lb_closed_form``) and ``no_horizon_can_save``, the
  states that ``Vc`` calls viable but the inner horizon oracle finds infeasible.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable, Sequence

from verify.artifacts.certificate import (
    MIN_COMPARED,
    Outside11,
    PairVerdict,
    ReexaminedRecord,
    StateRecord,
)
from verify.models import MODELS
from verify.oracles import HORIZON_ORACLES, INFEASIBLE, OK
from verify.sampling.budget import MIN_SET_STATES, samples_for
from verify.sets.definition import ParameterSet
from verify.store import ResultRow

DEFINITIONS = {
    **{m.definition[0]: m.definition[1] for m in MODELS.values() if m.definition},
    "compared": "viable state (core.is_viable) that the oracle solved (status ok); only these "
    "enter max_abs_err_lb/ub = max |closed form - oracle| (inner value for horizon oracles)",
    "agreed_infeasible": "state outside Vc that the oracle calls infeasible (expected)",
    "agreed_empty": "state inside Vc where Algorithm 3 itself found the interval empty "
    "(core's empty-interval policy fired) and the oracle calls it infeasible: agreement",
    "borderline": "|viability margin| <= boundary_slack (margin: distance to the boundary of "
    "Vc in units of dq_max) and closed-form width ub - lb <= 4 boundary_slack "
    "max(1, dq_max / (ddq_max dt)) ddq_max; either feasibility answer is accepted there",
    "failures": "solver failures not covered by the twin + false infeasible (viable, "
    "closed-form interval not empty, not borderline, oracle infeasible) + false feasible (not "
    "viable, not borderline, oracle ok)",
    "reexamined": "compared rows out of tolerance at states where every other oracle agrees, "
    "whose disputed closed-form endpoint was proven within the tolerance in exact arithmetic "
    "(verify.campaign.reexamine: the command tol beyond it inadmissible, and one at most tol "
    "inside it admissible by a continuation checked against every limit); agreeing, not in "
    "max_abs_err_lb/ub, listed in reexamined_states",
    "covered_by_twin": "solver failures of a horizon oracle at states where its twin (the other "
    "solver of the same truncated (4), same horizon: ipopt <-> socp) gave an agreeing answer "
    "(compared within tolerance, agreed infeasible, agreed empty or borderline); counted in "
    "solver_failures, listed in covered_states, not failures",
    "bracketed": "viable states of a set whose horizon oracles also bracket a non-convex "
    "constraint (the velocity envelope's layer: restriction inner, relaxation outer) where "
    "each closed-form end lies between the inner and the outer value within tolerance while "
    "the bracket is open (inner and outer differ by more than the tolerance) or the inner "
    "value is off the closed form; not failures, not evidence, not in max_abs_err_lb/ub, "
    "listed in bracketed_states",
    "agrees": "finite tolerance, a row for every state, no failures, every compared row "
    "within tolerance",
    "enough_evidence": f"at least {MIN_COMPARED} compared or re-examined states (MIN_COMPARED)",
    "passed": "agrees and enough_evidence; otherwise reason says why not, and "
    "samples_needed the --samples estimated to give enough compared states",
    "certified": "some set satisfies (11) and every oracle passes on every such set",
    "exact": "under (11): every oracle agrees; outside (11): the closed form agrees with "
    "the inner horizon oracle(s) on every state within tolerance (no out-of-tolerance, no "
    "false infeasible, no solver failure the twin does not cover)",
    "exact_support": "the compared states exact rests on: the fewest over the oracles it "
    f"reads (every oracle under (11), the horizon oracles outside); below {MIN_COMPARED}, "
    "exact true decides nothing (exact false is a counterexample)",
    "no_horizon_can_save": "states viable by Vc that the inner horizon oracle finds infeasible",
    "closed_form_empty_too": "of those, states where Algorithm 3 found the interval empty "
    "too (its policy point was returned): the closed form does not claim them",
    "outer_infeasible_too": "of those, states where the outer problem (no terminal "
    "constraint: a relaxation of (4)) is infeasible too, which proves them outside V",
    "ub_excess": "max(ub_closed_form - ub_inner) over compared states: how much more the "
    "closed form admits than the horizon oracle",
    "lb_excess": "max(lb_inner - lb_closed_form) over compared states",
}


def finite_max(values: Iterable[float | None]) -> float | None:
    """The largest finite value, ``None`` if there is none."""
    finite = [v for v in values if v is not None and math.isfinite(v)]
    return max(finite) if finite else None


def _state(row: ResultRow) -> StateRecord:
    """The row as quoted: ``q`` and the velocity of its state, ``dq`` (``dq_prev``, the last
    command, for a velocity set's state)."""
    return StateRecord(
        state_index=row.state_index,
        q=row.state["q"],
        dq=row.state["dq"] if "dq" in row.state else row.state["dq_prev"],
        stratum=row.stratum,
        closed_form=[row.cf_lb, row.cf_ub],
        oracle=[row.lb, row.ub],
        status=row.status,
    )


def _status_kind(status: str) -> str:
    if status in (OK, INFEASIBLE):
        return status
    return status.split(":", 1)[0][:40] if status.startswith("error") else status[:60]


def is_borderline(params: ParameterSet, row: ResultRow, boundary_slack: float) -> bool:
    """Whether feasibility at the row's state is beyond what a solver can decide."""
    steps = max(1.0, params.dq_max / (params.ddq_max * params.dt))
    width = 4.0 * boundary_slack * steps * params.ddq_max
    return abs(row.margin) <= boundary_slack and row.cf_ub - row.cf_lb <= width


#: The kinds of row (see the module docstring); :func:`classify` gives each row one.
COMPARED = "compared"
OUT_OF_TOLERANCE = "out_of_tolerance"
REEXAMINED = "reexamined"
AGREED_INFEASIBLE = "agreed_infeasible"
AGREED_EMPTY = "agreed_empty"
BORDERLINE_INFEASIBLE = "borderline_infeasible"
BORDERLINE_FEASIBLE = "borderline_feasible"
FALSE_INFEASIBLE = "false_infeasible"
FALSE_FEASIBLE = "false_feasible"
SOLVER_FAILURE = "solver_failure"
BRACKETED = "bracketed"
#: The kinds that are an answer agreeing with the closed form.
AGREEING = frozenset(
    {
        COMPARED,
        BRACKETED,
        REEXAMINED,
        AGREED_INFEASIBLE,
        AGREED_EMPTY,
        BORDERLINE_INFEASIBLE,
        BORDERLINE_FEASIBLE,
    }
)


def in_bracket(row: ResultRow, tol: float) -> bool:
    """Whether each closed-form end lies between the row's inner value (where the inner
    problem was solved) and its outer value, within ``tol``."""
    if not (math.isfinite(tol) and math.isfinite(row.lb_outer) and math.isfinite(row.ub_outer)):
        return False
    outer = row.lb_outer - tol <= row.cf_lb and row.cf_ub <= row.ub_outer + tol
    if row.status != OK:
        return outer
    return outer and row.cf_lb <= row.lb + tol and row.ub - tol <= row.cf_ub


def bracket_open(row: ResultRow, tol: float) -> bool:
    """Whether the row's inner and outer values differ by more than ``tol`` on a side (the
    truncated problem is then bracketed, not solved, at that state)."""
    return row.ub_outer - row.ub > tol or row.lb - row.lb_outer > tol


def classify(params: ParameterSet, row: ResultRow, tol: float, boundary_slack: float) -> str:
    """The kind of one row: how its oracle's answer relates to the closed form."""
    sandwich = params.model.sandwich
    if row.status == OK:
        if row.viable:
            within = math.isfinite(tol) and max(row.err_lb, row.err_ub) <= tol
            if within:
                return BRACKETED if sandwich and bracket_open(row, tol) else COMPARED
            if row.reexamined:
                return REEXAMINED
            return BRACKETED if sandwich and in_bracket(row, tol) else OUT_OF_TOLERANCE
        return BORDERLINE_FEASIBLE if is_borderline(params, row, boundary_slack) else FALSE_FEASIBLE
    if row.status == INFEASIBLE:
        if not row.viable:
            return AGREED_INFEASIBLE
        # Viable by Vc, but Algorithm 3 found its interval empty (and returned the policy
        # point): the closed form agrees that nothing is admissible (outside (11), or an ulp).
        if row.repaired:
            return AGREED_EMPTY
        if is_borderline(params, row, boundary_slack):
            return BORDERLINE_INFEASIBLE
        return BRACKETED if sandwich and in_bracket(row, tol) else FALSE_INFEASIBLE
    return SOLVER_FAILURE


def samples_needed(params: ParameterSet, n_states: int, n_compared: int) -> int:
    """The campaign ``samples`` estimated to give ``params`` :data:`MIN_COMPARED` compared
    states: ``n_compared`` of ``n_states`` were compared, the same share of more states is
    assumed (with none compared, twice the states and at least ``MIN_SET_STATES``)."""
    if n_compared:
        wanted = math.ceil(MIN_COMPARED * n_states / n_compared)
    else:
        wanted = max(MIN_SET_STATES, 2 * n_states)
    return samples_for(params, wanted)


def _reason(
    n_expected: int, n_rows: int, tol: float, failures: int, out: int, compared: int, more: int
) -> str | None:
    """Why a pair does not pass (``None`` when it passes)."""
    parts = []
    if not math.isfinite(tol):
        parts.append("no tolerance")
    if n_rows != n_expected:
        parts.append(f"{n_rows} rows for {n_expected} states")
    if failures:
        parts.append(f"{failures} failure(s)")
    if out:
        parts.append(f"{out} compared state(s) out of tolerance")
    if compared < MIN_COMPARED:
        parts.append(
            f"{compared} compared states, at least {MIN_COMPARED} needed: raise --samples to {more}"
        )
    return "; ".join(parts) or None


def agreeing_states(
    params: ParameterSet,
    rows: Sequence[ResultRow],
    tolerance: tuple[float, str] | None,
    boundary_slack: float,
) -> frozenset[int]:
    """The states whose row is an answer that agrees with the closed form (:data:`AGREEING`)."""
    tol = tolerance[0] if tolerance is not None else math.nan
    return frozenset(
        r.state_index for r in rows if classify(params, r, tol, boundary_slack) in AGREEING
    )


def evaluate_pair(
    params: ParameterSet,
    oracle: str,
    rows: Sequence[ResultRow],
    n_expected: int,
    tolerance: tuple[float, str] | None,
    boundary_slack: float,
    twin_agrees: Collection[int] = frozenset(),
    *,
    samples: int,
) -> PairVerdict:
    """The verdict of one oracle on one parameter set (see the module docstring).

    ``twin_agrees``: the states where the oracle's twin (:data:`verify.oracles.HORIZON_TWINS`,
    the same program by another solver) gave an agreeing answer; a solver failure at such a
    state is *covered* and not a failure. ``samples``: the campaign's, which
    ``samples_needed`` raises when too few states were compared.
    """
    tol, justification = tolerance if tolerance is not None else (math.nan, "no tolerance")
    kinds = [classify(params, r, tol, boundary_slack) for r in rows]

    def of(*wanted: str) -> list[ResultRow]:
        return [r for r, k in zip(rows, kinds, strict=True) if k in wanted]

    compared = of(COMPARED, OUT_OF_TOLERANCE)
    solver_failures = of(SOLVER_FAILURE)
    covered = [r for r in solver_failures if r.state_index in twin_agrees]
    uncovered = [r for r in solver_failures if r.state_index not in twin_agrees]
    failed = uncovered + of(FALSE_INFEASIBLE, FALSE_FEASIBLE)
    out_of_tolerance = of(OUT_OF_TOLERANCE)
    worst_lb = max(compared, key=lambda r: r.err_lb, default=None)
    worst_ub = max(compared, key=lambda r: r.err_ub, default=None)
    statuses: dict[str, int] = {}
    for r in rows:
        kind = _status_kind(r.status)
        statuses[kind] = statuses.get(kind, 0) + 1
    horizon: dict = {}
    if oracle in HORIZON_ORACLES:
        saved_none = [r for r in rows if r.status == INFEASIBLE and r.viable]
        horizon = {
            "max_gap_ub": finite_max(r.ub_outer - r.ub for r in compared),
            "max_gap_lb": finite_max(r.lb - r.lb_outer for r in compared),
            "ub_excess": finite_max(r.cf_ub - r.ub for r in compared),
            "lb_excess": finite_max(r.lb - r.cf_lb for r in compared),
            "no_horizon_can_save": len(saved_none),
            "closed_form_empty_too": sum(1 for r in saved_none if r.repaired),
            # ... of which even the outer problem (no terminal constraint, a relaxation of
            # (4)) is infeasible: a proof that the state is outside V, whatever the horizon.
            "outer_infeasible_too": sum(
                1
                for r in saved_none
                if not (math.isfinite(r.lb_outer) or math.isfinite(r.ub_outer))
            ),
        }
    if params.model.sandwich:
        horizon["bracketed"] = len(of(BRACKETED))
        horizon["bracketed_states"] = [_state(r) for r in of(BRACKETED)]
    agrees = math.isfinite(tol) and len(rows) == n_expected and not failed and not out_of_tolerance
    # The evidence: compared states, and states whose disputed endpoint was proven exactly.
    evidence = len(compared) + len(of(REEXAMINED))
    enough = evidence >= MIN_COMPARED
    # More samples than now, even where the share of compared states promises enough.
    more = max(samples + 1, samples_needed(params, n_expected, evidence))
    return PairVerdict(
        parameter_set=params.name,
        oracle=oracle,
        condition_11=params.condition_11,
        n_states=len(rows),
        n_expected=n_expected,
        n_compared=len(compared),
        max_abs_err_lb=worst_lb.err_lb if worst_lb else None,
        max_abs_err_ub=worst_ub.err_ub if worst_ub else None,
        tolerance=tol if math.isfinite(tol) else None,
        tolerance_justification=justification,
        failures=len(failed),
        solver_failures=len(solver_failures),
        covered_by_twin=len(covered),
        false_infeasible=len(of(FALSE_INFEASIBLE)),
        false_feasible=len(of(FALSE_FEASIBLE)),
        borderline_infeasible=len(of(BORDERLINE_INFEASIBLE)),
        borderline_feasible=len(of(BORDERLINE_FEASIBLE)),
        agreed_infeasible=len(of(AGREED_INFEASIBLE)),
        agreed_empty=len(of(AGREED_EMPTY)),
        out_of_tolerance=len(out_of_tolerance),
        status_counts=dict(sorted(statuses.items())),
        agrees=agrees,
        enough_evidence=enough,
        passed=agrees and enough,
        samples_needed=None if enough else more,
        reason=_reason(
            n_expected,
            len(rows),
            tol,
            len(failed),
            len(out_of_tolerance),
            evidence,
            more,
        ),
        worst_lb=_state(worst_lb) if worst_lb else None,
        worst_ub=_state(worst_ub) if worst_ub else None,
        first_failure=_state(failed[0]) if failed else None,
        covered_states=[_state(r) for r in covered],
        reexamined=len(of(REEXAMINED)),
        reexamined_states=[ReexaminedRecord(_state(r), r.reexamined) for r in of(REEXAMINED)],
        timing={
            "solve_time_total_s": sum(r.solve_time for r in rows),
            "solve_time_max_s": finite_max(r.solve_time for r in rows),
        },
        **horizon,
    )


def outside_11(pairs: Sequence[PairVerdict]) -> tuple[bool, Outside11]:
    """The measured exactness of a set violating (11), from its inner horizon oracle(s)."""
    horizon = [e for e in pairs if e.oracle in HORIZON_ORACLES]
    if not horizon:
        return False, Outside11([], reason="no horizon oracle in the campaign")
    exact = all(
        e.n_states == e.n_expected
        and e.solver_failures == e.covered_by_twin
        and e.false_infeasible == 0
        and e.false_feasible == 0
        and e.out_of_tolerance == 0
        and e.tolerance is not None
        for e in horizon
    )
    return exact, Outside11(
        horizon_oracles=[e.oracle for e in horizon],
        ub_excess=finite_max(e.ub_excess for e in horizon),
        lb_excess=finite_max(e.lb_excess for e in horizon),
        no_horizon_can_save=max(e.no_horizon_can_save or 0 for e in horizon),
        no_horizon_can_save_by_oracle={e.oracle: e.no_horizon_can_save or 0 for e in horizon},
        closed_form_empty_too_by_oracle={e.oracle: e.closed_form_empty_too or 0 for e in horizon},
        outer_infeasible_too_by_oracle={e.oracle: e.outer_infeasible_too or 0 for e in horizon},
        out_of_tolerance_by_oracle={e.oracle: e.out_of_tolerance for e in horizon},
    )
