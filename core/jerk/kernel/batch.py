"""The entry points of the jerk-limited bounds (:mod:`core.jerk.bounds`): one state, a batch, with
or without the per-constraint bounds.

They follow :class:`core.calculator.KernelEntries`: ``method`` first, then the state
``(q, dq, ddq_prev)`` as flat contiguous float64 arrays (state ``s``, joint ``j`` at index
``s n + j``), the table of :func:`core.jerk.table.jerk_kernel_table`, then the outputs; each
returns the flat index of the first non-finite state or a code of :mod:`core.kernel.layout`.
The methods are ``JERK_LIMITED`` (the exact bounds) and ``JERK_SETTLE`` (the settling
bounds); the compiled entries are the calculator's entries themselves (no threaded variant
to choose). Batches run on one thread: a threaded loop is not faster on two cores and
compiles much longer (docs/results.md, "Kernel design measurements").
"""

from __future__ import annotations

from core.jerk.kernel.joints import jerk_bounds_range, jerk_flagged_range, jerk_terms_range
from core.kernel.jit import MASK, STATES, TABLE, entry
from core.kernel.layout import NOT_ONE_STATE, OVERLAP
from core.kernel.outputs import overlap

#: Signature of the bounds entries: ``(method, q, dq, ddq_prev, table, lb, ub) -> code``.
JERK_BOUNDS = f"int64(int64, {STATES}, {STATES}, {STATES}, {TABLE}, {STATES}, {STATES})"
#: The bounds' with ``lower, upper`` (five rows), ``repaired, conflict``.
JERK_TERMS = JERK_BOUNDS[:-1] + f", {TABLE}, {TABLE}, {MASK}, {MASK})"
#: The bounds' with ``repaired``: the single-state entry of ``calc(..., repaired=mask)``.
JERK_FLAGGED = JERK_BOUNDS[:-1] + f", {MASK})"


@entry(JERK_BOUNDS)
def fill_jerk_state(method, q, dq, ddq, table, lb, ub):
    """One state, the controller's call: :func:`jerk_bounds_range` after the checks of
    :mod:`core.kernel.outputs` (:func:`core.kernel.batch.fill_state`'s and ``ddq``'s)."""
    n = table.shape[1]
    if q.size != n or dq.size != n or ddq.size != n or lb.size != n or ub.size != n:
        return NOT_ONE_STATE
    if overlap(lb, ub) or overlap(lb, q) or overlap(ub, q) or overlap(lb, dq) or overlap(ub, dq):
        return OVERLAP
    if overlap(lb, ddq) or overlap(ub, ddq):
        return OVERLAP
    return jerk_bounds_range(method, q, dq, ddq, table, lb, ub, 0, 1)


@entry(JERK_FLAGGED)
def fill_jerk_flagged_state(method, q, dq, ddq, table, lb, ub, repaired):
    """:func:`fill_jerk_state` that also writes the repairs, ``repaired`` checked likewise."""
    n = table.shape[1]
    if q.size != n or dq.size != n or ddq.size != n or lb.size != n or ub.size != n:
        return NOT_ONE_STATE
    if repaired.size != n:
        return NOT_ONE_STATE
    if overlap(lb, ub) or overlap(lb, q) or overlap(ub, q) or overlap(lb, dq) or overlap(ub, dq):
        return OVERLAP
    if overlap(lb, ddq) or overlap(ub, ddq):
        return OVERLAP
    if overlap(repaired, lb) or overlap(repaired, ub) or overlap(repaired, q):
        return OVERLAP
    if overlap(repaired, dq) or overlap(repaired, ddq):
        return OVERLAP
    return jerk_flagged_range(method, q, dq, ddq, table, lb, ub, repaired, 0, 1)


@entry(JERK_BOUNDS)
def fill_jerk_bounds(method, q, dq, ddq, table, lb, ub):
    """:func:`jerk_bounds_range` over every state."""
    return jerk_bounds_range(method, q, dq, ddq, table, lb, ub, 0, q.size // table.shape[1])


@entry(JERK_TERMS)
def fill_jerk_terms(method, q, dq, ddq, table, lb, ub, lower, upper, repaired, conflict):
    """:func:`jerk_terms_range` over every state (per-constraint bounds ``(5, m n)``)."""
    m = q.size // table.shape[1]
    return jerk_terms_range(
        method, q, dq, ddq, table, lb, ub, lower, upper, repaired, conflict, 0, m
    )
