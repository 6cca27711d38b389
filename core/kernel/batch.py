"""The entry points of the kernel: one state, a batch (split over threads when large), and
the empty-interval policy elementwise.

States arrive flattened: ``q`` and ``dq`` are contiguous float64 arrays of ``m * n`` values,
state ``s`` and joint ``j`` at index ``s n + j``, and the limits and ``dt`` are the table
of :func:`core.units.kernel_table` (with the error rows for ``ROBUST``). ``method`` is one
of :mod:`core.kernel.layout`. Each element is computed on its own, so splitting a batch
into chunks (:mod:`core.kernel.parallel`, from ``PARALLEL_MIN_SIZE`` joint-states) cannot
change a result. Every entry returns the flat index of the first non-finite state, or a
code of :mod:`core.kernel.layout` (``DONE`` when every bound was written); the callers raise.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from core.kernel.jit import BOUNDS, MASK, STATES, TERMS, entry
from core.kernel.layout import NOT_ONE_STATE, OVERLAP
from core.kernel.outputs import overlap
from core.kernel.ranges import bounds_range, flagged_range, terms_range
from core.kernel.sides import resolve_empty_intervals

FloatArray = npt.NDArray[np.float64]
Mask = npt.NDArray[np.bool_]

#: Inputs of at least this many joint-states are split over threads.
PARALLEL_MIN_SIZE = 1 << 16

#: Signature of the single-state entry with the repairs: the bounds' with ``repaired``.
FLAGGED = BOUNDS[:-1] + f", {MASK})"


@entry(BOUNDS)
def fill_state(method, q, dq, table, lb, ub):
    """One state, the controller's call: :func:`bounds_range` after the checks of
    :mod:`core.kernel.outputs` (``n`` values in each array, outputs sharing no memory)."""
    n = table.shape[1]
    if q.size != n or dq.size != n or lb.size != n or ub.size != n:
        return NOT_ONE_STATE
    if overlap(lb, ub) or overlap(lb, q) or overlap(ub, q) or overlap(lb, dq) or overlap(ub, dq):
        return OVERLAP
    return bounds_range(method, q, dq, table, lb, ub, 0, 1)


@entry(FLAGGED)
def fill_flagged_state(method, q, dq, table, lb, ub, repaired):
    """:func:`fill_state` that also writes where the empty-interval policy applied
    (``calc(..., repaired=mask)``): the same checks, ``repaired`` included."""
    n = table.shape[1]
    if q.size != n or dq.size != n or lb.size != n or ub.size != n or repaired.size != n:
        return NOT_ONE_STATE
    if overlap(lb, ub) or overlap(lb, q) or overlap(ub, q) or overlap(lb, dq) or overlap(ub, dq):
        return OVERLAP
    if overlap(repaired, lb) or overlap(repaired, ub) or overlap(repaired, q):
        return OVERLAP
    if overlap(repaired, dq):
        return OVERLAP
    return flagged_range(method, q, dq, table, lb, ub, repaired, 0, 1)


@entry(BOUNDS)
def fill_bounds(method, q, dq, table, lb, ub):
    """:func:`bounds_range` over every state."""
    return bounds_range(method, q, dq, table, lb, ub, 0, q.size // table.shape[1])


@entry(TERMS)
def fill_terms(method, q, dq, table, lb, ub, lower, upper, repaired, conflict):
    """:func:`terms_range` over every state."""
    m = q.size // table.shape[1]
    return terms_range(method, q, dq, table, lb, ub, lower, upper, repaired, conflict, 0, m)


@entry(f"void({STATES}, {STATES}, {STATES}, {STATES}, {STATES}, {STATES}, {MASK})")
def fill_resolved(lb, ub, ddq_min, ddq_max, out_lb, out_ub, empty):
    """The empty-interval policy (:func:`core.resolve_empty_intervals`) elementwise over flat
    arrays of one length."""
    for i in range(lb.size):
        out_lb[i], out_ub[i], empty[i] = resolve_empty_intervals(
            lb[i], ub[i], ddq_min[i], ddq_max[i]
        )


def bounds(
    method: int, q: FloatArray, dq: FloatArray, table: FloatArray, lb: FloatArray, ub: FloatArray
) -> int:
    """Fill ``lb`` and ``ub`` by ``method``; the index of a non-finite state, or ``DONE``."""
    if q.size < PARALLEL_MIN_SIZE:
        return int(fill_bounds(method, q, dq, table, lb, ub))
    from core.kernel.parallel import fill_bounds_parallel

    return int(fill_bounds_parallel(method, q, dq, table, lb, ub))


def bounds_with_terms(
    method: int,
    q: FloatArray,
    dq: FloatArray,
    table: FloatArray,
    lb: FloatArray,
    ub: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    repaired: Mask,
    conflict: Mask,
) -> int:
    """``method`` with the per-constraint bounds ``(4, m n)``, the repairs and the conflicts."""
    if q.size < PARALLEL_MIN_SIZE:
        return int(fill_terms(method, q, dq, table, lb, ub, lower, upper, repaired, conflict))
    from core.kernel.parallel import fill_terms_parallel

    return int(fill_terms_parallel(method, q, dq, table, lb, ub, lower, upper, repaired, conflict))
