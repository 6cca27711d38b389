"""The checks of a settle set's closed form that the oracles' rows do not make.

The oracles of a settling model (:mod:`verify.models.settle.model`) compute the settling
interval on their own, and the rows compare it with the closed form. Two more checks read
the closed form's interval at every stored state that is viable and whose settling
interval is not empty (the core's empty-interval policy did not fire), from the stored
states and the current code, so ``audit`` recomputes them with the certificate:

* **endpoints, exactly** (:meth:`verify.models.base.EndpointChecks.side_proof` with
  :mod:`verify.models.settle.endpoint`): the command :data:`ENDPOINT_MARGIN` (relative to
  the acceleration range ``2 ddq_max``) beyond each end is proven inadmissible for the
  settling problem, and one at most that far inside it admissible by a continuation checked
  against every limit, in rationals. A bound that admits commands which cannot come to rest
  at a sample without reversing (Algorithm 3's interval passed off as the settling one, at
  the boundary of the kernel) fails the second half.
* **inclusion**: the settling interval lies inside the exact interval of the same state,
  (:meth:`verify.models.base.BoundsModel.exact_interval`: Algorithm 3's, a jerk set's
  ``core.jerk_acc_bounds``), beyond
  :data:`INCLUSION_TOLERANCE` relative to ``2 ddq_max``: a stop at a sample without
  reversing is one of the continuations of (4).

A set of a model without exact endpoint checks (the jerk settling model: no exact settling
continuation with jerk is written) gets the inclusion check only. The check passes on at least
:data:`~verify.artifacts.certificate.MIN_COMPARED` checked states with no failure.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from verify.artifacts.certificate import MIN_COMPARED, SettleCheck
from verify.sets.definition import ParameterSet
from verify.store import ResultRow

#: The margin of the endpoint proofs, relative to the acceleration range ``2 ddq_max``.
ENDPOINT_MARGIN = 1e-9
#: How far the settling interval may reach beyond the exact one, relative to ``2 ddq_max``.
INCLUSION_TOLERANCE = 1e-9


def _exact_interval(params: ParameterSet, rows: Sequence[ResultRow]):
    """The exact interval at the rows' states
    (:meth:`verify.models.base.BoundsModel.exact_interval`)."""
    model = params.model
    values = {n: np.array([r.state[n] for r in rows]) for n in model.state_names}
    interval = model.exact_interval(params, values)
    if interval is None:
        raise ValueError(f"parameter set {params.name!r}: its model has no exact interval")
    return interval


def _named(row: ResultRow) -> str:
    return ", ".join(f"{name}={value!r}" for name, value in row.state.items())


def settle_check(params: ParameterSet, rows: Sequence[ResultRow]) -> SettleCheck:
    """The checks of the module docstring on the distinct states of ``rows`` (one set)."""
    states = {r.state_index: r for r in rows if r.viable and not r.repaired}
    checked = [states[i] for i in sorted(states)]
    span = 2.0 * params.ddq_max
    margin, allowed = ENDPOINT_MARGIN * span, INCLUSION_TOLERANCE * span
    failures: list[str] = []
    proven = endpoint_failures = inclusion_failures = 0
    excess = None
    if checked:
        lb, ub = _exact_interval(params, checked)
        gaps = np.maximum(
            lb[:, 0] - [r.cf_lb for r in checked], [r.cf_ub for r in checked] - ub[:, 0]
        )
        excess = float(gaps.max())
        for row, gap in zip(checked, gaps, strict=True):
            if gap > allowed:
                inclusion_failures += 1
                failures.append(f"state {row.state_index}: outside the exact interval by {gap:.3g}")
    model = params.model
    checks = model.endpoint_checks()
    for row in checked:
        if checks is None:
            break
        state, interval = model.state_of(row.state), (row.cf_lb, row.cf_ub)
        sides = [checks.side_proof(params, state, interval, s, margin) for s in ("lb", "ub")]
        if all(sides):
            proven += 1
        else:
            endpoint_failures += 1
            side = "lb" if sides[0] is None else "ub"
            failures.append(
                f"state {row.state_index} ({_named(row)}): the {side} end "
                f"[{row.cf_lb!r}, {row.cf_ub!r}] is not within {margin:.3g} of the settling "
                "problem's"
            )
    enough = len(checked) >= MIN_COMPARED
    return SettleCheck(
        n_checked=len(checked),
        endpoint_margin=margin,
        endpoints_proven=proven,
        endpoint_failures=endpoint_failures,
        inclusion_tolerance=allowed,
        max_inclusion_excess=excess,
        inclusion_failures=inclusion_failures,
        enough_evidence=enough,
        passed=enough and not failures,
        first_failure=failures[0] if failures else None,
    )
