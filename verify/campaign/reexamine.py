"""Re-examination of a row before it counts: one oracle off by more than its tolerance.

A row whose oracle solved a viable state (status ``ok``) but is off the closed form by more
than its tolerance, at a state where every other oracle of the campaign agrees with the
closed form within its own tolerance, says more about that oracle than about the closed
form (``docs/jerk_oracles.md`` has a jerk SOCP in SI units off by that much). Before it
counts as out of tolerance it is re-examined where the set's model has exact endpoint
checks (:meth:`verify.models.base.BoundsModel.endpoint_checks`; the nominal and jerk
models: :mod:`verify.models.jerk_limited.endpoint`): the closed form's disputed endpoint ``e`` is
checked directly, exactly, with the oracle's tolerance ``tol``: the command
``e + tol`` (``e - tol`` for the lower end) is proven inadmissible, and one command between
``e`` and ``e - tol`` (``e + tol``), inside the closed form's interval, is proven admissible
by a continuation checked against every limit (a settle set: the same for the settling
problem, :mod:`verify.models.settle.endpoint`). Together they put the true end, of the
infinite problem, within ``tol`` of ``e``: the oracle's answer is its own error, whichever
way it is off.

A row so proven keeps the oracle's numbers and gets ``reexamined = "endpoint: ..."``
(what was proven, per side), which the certificate counts as agreeing (``reexamined``);
a row without a proof (a closed form really off, a set of a model without exact checks: the
robust one, whose error model the exact check does not carry, the jerk settling one) stays
out of tolerance. The proof is a function of
the stored row and the tolerance, recomputed whenever the rows are joined with the closed form
(:mod:`verify.campaign.rows`), so it never refers to another closed form than the one the
certificate shows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

from verify.oracles import OK
from verify.sets.definition import ParameterSet
from verify.store import ResultRow

#: The prefix of a re-examined row's ``reexamined`` field: the method that settled it.
ENDPOINT = "endpoint"


def _within(row: ResultRow, tolerance: float) -> bool:
    return row.status == OK and max(row.err_lb, row.err_ub) <= tolerance


def _disputed(row: ResultRow, peers: Sequence[ResultRow], tolerances: dict[str, float]) -> bool:
    """Whether ``row`` is out of tolerance while every other oracle at its state agrees."""
    tol = tolerances.get(row.oracle, math.nan)
    if row.status != OK or not row.viable or not math.isfinite(tol) or _within(row, tol):
        return False
    others = [p for p in peers if p.oracle != row.oracle]
    return bool(others) and all(_within(p, tolerances.get(p.oracle, math.nan)) for p in others)


def side_proof(params: ParameterSet, row: ResultRow, side: str, tol: float) -> str | None:
    """:meth:`verify.models.base.EndpointChecks.side_proof` of the set's model at the row's
    state and closed form; ``None`` when the model has no exact checks."""
    model = params.model
    checks = model.endpoint_checks()
    if checks is None:
        return None
    return checks.side_proof(params, model.state_of(row.state), (row.cf_lb, row.cf_ub), side, tol)


def endpoint_proof(params: ParameterSet, row: ResultRow, tol: float) -> str:
    """``"endpoint: ..."`` when each end the oracle disputes is proven within ``tol``, else
    ``""`` (see the module docstring)."""
    if params.model.endpoint_checks() is None:
        return ""
    proofs = []
    for side, err in (("lb", row.err_lb), ("ub", row.err_ub)):
        if err <= tol:
            continue
        proof = side_proof(params, row, side, tol)
        if proof is None:
            return ""
        proofs.append(proof)
    return f"{ENDPOINT}: {' | '.join(proofs)}" if proofs else ""


def reexamine(
    params: ParameterSet, rows: Sequence[ResultRow], tolerances: dict[str, float]
) -> list[ResultRow]:
    """``rows`` (one set, any states and oracles), each disputed one re-examined: its
    ``reexamined`` set to the proof, or ``""`` (also on every other row)."""
    by_state: dict[int, list[ResultRow]] = {}
    for r in rows:
        by_state.setdefault(r.state_index, []).append(r)
    out = []
    for r in rows:
        proof = ""
        if _disputed(r, by_state[r.state_index], tolerances):
            proof = endpoint_proof(params, r, tolerances[r.oracle])
        out.append(r if r.reexamined == proof else replace(r, reexamined=proof))
    return out
