"""The loops over a range of states that every entry point of the kernel runs.

States arrive flattened: ``q`` and ``dq`` are contiguous float64 arrays of ``m * n`` values,
state ``s`` and joint ``j`` at index ``s n + j``. ``method`` is one of
:mod:`core.kernel.layout` (Algorithm 3, the robust bounds, the heuristics), so every bound
of the package runs this one joint loop. Each loop first checks that the state is finite
and returns the flat index of the first one that is not (``DONE``, ``-1``, when all are).
Each loop checks the whole range before it writes anything, so a call that reports a
non-finite state has written none of its outputs. The serial entry points
(:mod:`core.kernel.batch`) run one range over every state; the threaded ones
(:mod:`core.kernel.parallel`) check every chunk first, then run one range per chunk.
"""

from __future__ import annotations

import math

from core.kernel.jit import kernel
from core.kernel.joints import joint_bounds, joint_interval, joint_terms
from core.kernel.layout import DONE


@kernel
def first_non_finite(q, dq, start, stop):
    """The first flat index in ``start .. stop - 1`` where ``q`` or ``dq`` is not finite, or
    ``DONE``."""
    for i in range(start, stop):
        if not (math.isfinite(q[i]) and math.isfinite(dq[i])):
            return i
    return DONE


@kernel
def bounds_range(method, q, dq, table, lb, ub, start, stop):
    """``lb``, ``ub`` of states ``start`` to ``stop`` by ``method`` (see ``joint_bounds``)."""
    n = table.shape[1]
    failure = first_non_finite(q, dq, start * n, stop * n)
    if failure != DONE:
        return failure
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            lb[i], ub[i] = joint_bounds(method, q[i], dq[i], table, j)
    return DONE


@kernel
def flagged_range(method, q, dq, table, lb, ub, repaired, start, stop):
    """:func:`bounds_range` with the repairs of the empty-interval policy."""
    n = table.shape[1]
    failure = first_non_finite(q, dq, start * n, stop * n)
    if failure != DONE:
        return failure
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            lb[i], ub[i], repaired[i] = joint_interval(method, q[i], dq[i], table, j)
    return DONE


@kernel
def terms_range(method, q, dq, table, lb, ub, lower, upper, repaired, conflict, start, stop):
    """``method`` of states ``start`` to ``stop`` with per-constraint bounds, repairs and
    conflicts (see ``joint_terms``)."""
    n = table.shape[1]
    failure = first_non_finite(q, dq, start * n, stop * n)
    if failure != DONE:
        return failure
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            lb[i], ub[i], repaired[i], conflict[i] = joint_terms(
                method, q[i], dq[i], table, j, lower, upper, i
            )
    return DONE
