"""Loops over states and joints, the entry points of the kernel for small inputs.

States arrive flattened: ``q`` and ``dq`` are contiguous float64 arrays of ``m * n`` values,
state ``s`` and joint ``j`` at index ``s n + j``, and the limits are the table of
:func:`core.kernel.joints.limit_table`. Each element is computed on its own, so splitting a
batch into chunks (:mod:`core.kernel.parallel`, above ``PARALLEL_MIN_SIZE`` joint-states)
cannot change a result. Every loop first checks that the state is finite and returns the
flat index of the first one that is not (``-1`` when all are); the callers raise.
"""

from __future__ import annotations

import math

from .jit import MASK, STATES, TABLE, entry, kernel
from .joints import ALGORITHM_3, BRAKING_DISTANCE, NAIVE, joint_bounds, joint_terms, limit_table
from .sides import resolve_empty_interval

#: Inputs of at least this many joint-states are split over threads.
PARALLEL_MIN_SIZE = 1 << 16

__all__ = [
    "ALGORITHM_3",
    "BRAKING_DISTANCE",
    "NAIVE",
    "PARALLEL_MIN_SIZE",
    "bounds",
    "bounds_with_terms",
    "limit_table",
    "resolve",
]


@kernel
def bounds_range(method, q, dq, limits, dt, lb, ub, start, stop):
    """``lb``, ``ub`` of states ``start`` to ``stop`` by ``method`` (see ``joint_bounds``)."""
    n = limits.shape[1]
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            if not (math.isfinite(q[i]) and math.isfinite(dq[i])):
                return i
            lb[i], ub[i], _ = joint_bounds(method, q[i], dq[i], limits, j, dt)
    return -1


@kernel
def terms_range(q, dq, limits, dt, lb, ub, lower, upper, repaired, start, stop):
    """Algorithm 3 of states ``start`` to ``stop``, with per-constraint bounds and repairs."""
    n = limits.shape[1]
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            if not (math.isfinite(q[i]) and math.isfinite(dq[i])):
                return i
            lb[i], ub[i], repaired[i] = joint_terms(q[i], dq[i], limits, j, dt, lower, upper, i)
    return -1


@entry(f"int64(int64, {STATES}, {STATES}, {TABLE}, float64, {STATES}, {STATES})")
def fill_bounds(method, q, dq, limits, dt, lb, ub):
    """:func:`bounds_range` over every state."""
    return bounds_range(method, q, dq, limits, dt, lb, ub, 0, q.size // limits.shape[1])


@entry(f"int64({STATES}, {STATES}, {TABLE}, float64, {STATES}, {STATES}, {TABLE}, {TABLE}, {MASK})")
def fill_terms(q, dq, limits, dt, lb, ub, lower, upper, repaired):
    """:func:`terms_range` over every state."""
    m = q.size // limits.shape[1]
    return terms_range(q, dq, limits, dt, lb, ub, lower, upper, repaired, 0, m)


@entry(f"void({STATES}, {STATES}, {STATES}, {STATES}, {STATES}, {STATES}, {MASK})")
def fill_resolved(lb, ub, ddq_min, ddq_max, out_lb, out_ub, empty):
    """The empty-interval policy elementwise over flat arrays of one length."""
    for i in range(lb.size):
        out_lb[i], out_ub[i], empty[i] = resolve_empty_interval(
            lb[i], ub[i], ddq_min[i], ddq_max[i]
        )


def bounds(method: int, q, dq, limits, dt: float, lb, ub) -> int:
    """Fill ``lb`` and ``ub`` by ``method``; the index of a non-finite state, or ``-1``."""
    if q.size < PARALLEL_MIN_SIZE:
        return fill_bounds(method, q, dq, limits, dt, lb, ub)
    from .parallel import fill_bounds_parallel

    return fill_bounds_parallel(method, q, dq, limits, dt, lb, ub)


def bounds_with_terms(q, dq, limits, dt: float, lb, ub, lower, upper, repaired) -> int:
    """Algorithm 3 with the per-constraint bounds ``(4, m n)`` and the repair mask."""
    if q.size < PARALLEL_MIN_SIZE:
        return fill_terms(q, dq, limits, dt, lb, ub, lower, upper, repaired)
    from .parallel import fill_terms_parallel

    return fill_terms_parallel(q, dq, limits, dt, lb, ub, lower, upper, repaired)


def resolve(lb, ub, ddq_min, ddq_max, out_lb, out_ub, empty) -> None:
    """The empty-interval policy over flat arrays of one length."""
    fill_resolved(lb, ub, ddq_min, ddq_max, out_lb, out_ub, empty)
