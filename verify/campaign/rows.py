"""The store rows of a campaign: each oracle's result joined with the state and the closed form.

The closed form is evaluated once per parameter set in the campaign process
(:func:`closed_form`), vectorised over its states; a worker returns only the oracle's
numbers, and :func:`result_rows` joins them into :class:`verify.store.ResultRow` s.

Only the oracle's answer in a stored row is an expensive measurement: the state comes from
the sampler (a function of the configuration) and Algorithm 3 is cheap. The certificate is
therefore built from :func:`rejoined_rows`, the stored answers joined again with the
sampler's states and the closed form of the code that builds it, so that it never carries a
closed-form number the current code does not compute. Edited answers are caught by the row
digests of :mod:`verify.store`. The join also re-examines each answer off by more than its
tolerance where the other oracles agree (:mod:`verify.campaign.reexamine`), against that
same closed form.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from verify.campaign.reexamine import reexamine
from verify.campaign.worker import Solve, TaskResult
from verify.models.base import ClosedForm
from verify.oracles import OK
from verify.sampling.strata import StateSample
from verify.store import NAMED_ROWS, ResultRow, StoreError


def closed_form(sample: StateSample) -> ClosedForm:
    """The closed form, the kernel and the viability margin at every state of ``sample``:
    its model's (:meth:`verify.models.base.BoundsModel.closed_form`)."""
    return sample.params.model.closed_form(sample.params, sample.values)


def result_rows(
    result: TaskResult,
    sample: StateSample,
    cf: ClosedForm,
    task_id: str,
    tolerances: dict[str, float] | None = None,
) -> list[ResultRow]:
    """Store rows of one task: the worker's solves joined with the state and closed form,
    each disputed one re-examined (:mod:`verify.campaign.reexamine`) with ``tolerances``
    (oracle -> value; default the task's own)."""
    if tolerances is None:
        tolerances = {oracle: value for oracle, value, _ in result.tolerances}
    rows = []
    for s in result.solves:
        i = s.state_index
        ok = s.status == OK
        rows.append(
            ResultRow(
                parameter_set=result.parameter_set,
                state_index=i,
                oracle=s.oracle,
                task_id=task_id,
                state=dict(zip(sample.values, sample.state(i), strict=True)),
                stratum=sample.stratum[i],
                region=int(sample.region[i]),
                viable=bool(cf.viable[i]),
                repaired=bool(cf.repaired[i]),
                margin=float(cf.margin[i]),
                cf_lb=float(cf.lb[i]),
                cf_ub=float(cf.ub[i]),
                lb=s.lb,
                ub=s.ub,
                lb_outer=s.lb_outer,
                ub_outer=s.ub_outer,
                err_lb=abs(float(cf.lb[i]) - s.lb) if ok else math.nan,
                err_ub=abs(float(cf.ub[i]) - s.ub) if ok else math.nan,
                status=s.status,
                solve_time=s.solve_time,
            )
        )
    return reexamine(sample.params, rows, tolerances)


def _state_matches(row: ResultRow, sample: StateSample) -> bool:
    i = row.state_index
    return (
        0 <= i < len(sample)
        and row.state == dict(zip(sample.values, sample.state(i), strict=True))
        and row.stratum == sample.stratum[i]
        and row.region == int(sample.region[i])
    )


def rejoined_rows(
    rows: Sequence[ResultRow],
    samples: dict[str, StateSample],
    closed: dict[str, ClosedForm],
    store_path: Path | str,
    tolerances: dict[tuple[str, str], tuple[float, str]] | None = None,
) -> list[ResultRow]:
    """The stored oracle answers joined with the sampler's states and the current closed form.

    With the store's ``tolerances`` (``(set, oracle) -> (value, justification)``) every
    disputed row is re-examined again against that closed form; without them each row keeps
    its stored ``reexamined``.

    Raises:
        StoreError: a row of an unknown set, or whose state is not the sampler's, naming
            the rows.
    """
    foreign = [
        (r.parameter_set, r.state_index, r.oracle)
        for r in rows
        if r.parameter_set not in samples or not _state_matches(r, samples[r.parameter_set])
    ]
    if foreign:
        named = ", ".join(f"({s}, state {i}, {o})" for s, i, o in foreign[:NAMED_ROWS])
        raise StoreError(
            f"{store_path}: {len(foreign)} row(s) hold a state the sampler does not produce "
            f"for this configuration: {named}; rerun with --force"
        )
    by_task: dict[tuple[str, str], list[Solve]] = {}
    for r in rows:
        solve = Solve(
            r.oracle, r.state_index, r.lb, r.ub, r.lb_outer, r.ub_outer, r.status, r.solve_time
        )
        by_task.setdefault((r.task_id, r.parameter_set), []).append(solve)
    stored = {(r.parameter_set, r.state_index, r.oracle): r.reexamined for r in rows}
    out: list[ResultRow] = []
    for (task_id, name), solves in by_task.items():
        result = TaskResult(task_id, name, tuple(solves), (), 0.0)
        if tolerances is None:
            joined = result_rows(result, samples[name], closed[name], task_id, {})
            out.extend(
                replace(r, reexamined=stored[r.parameter_set, r.state_index, r.oracle])
                for r in joined
            )
        else:
            own = {o: v for (s, o), (v, _) in tolerances.items() if s == name}
            out.extend(result_rows(result, samples[name], closed[name], task_id, own))
    out.sort(key=lambda r: (r.parameter_set, r.state_index, r.oracle))
    return out
