"""The loops of :mod:`core.kernel.batch` split over threads, for large batches.

A batch is cut into chunks of about ``CHUNK_SIZE`` joint-states, each a task of
``numba.prange``. Chunks write disjoint parts of the outputs and every element is computed
on its own, so the result does not depend on the number of threads. Imported (and compiled
or loaded from the cache) on the first large batch only.
"""

from __future__ import annotations

import numba
import numpy as np

from core.kernel.jit import BOUNDS, TERMS, kernel, parallel_entry
from core.kernel.layout import DONE
from core.kernel.ranges import bounds_range, first_non_finite, terms_range

#: Joint-states per task.
CHUNK_SIZE = 1 << 13


@kernel
def first_failure(failures):
    """The first index reported by the chunks, or ``DONE``."""
    for failure in failures:
        if failure >= 0:
            return failure
    return DONE


@kernel
def chunks(m, n):
    """``(chunk, n_chunks)``: states per task and tasks for ``m`` states of ``n`` joints."""
    chunk = max(1, CHUNK_SIZE // n)
    return chunk, (m + chunk - 1) // chunk


@kernel
def check_chunks(q, dq, m, n):
    """The first non-finite flat index of every chunk's states, checked before any chunk
    writes (so that a failed call writes nothing), or ``DONE``."""
    chunk, n_chunks = chunks(m, n)
    failures = np.empty(n_chunks, np.int64)
    for c in numba.prange(n_chunks):
        stop = min(m, (c + 1) * chunk)
        failures[c] = first_non_finite(q, dq, c * chunk * n, stop * n)
    return first_failure(failures)


@parallel_entry(BOUNDS)
def fill_bounds_parallel(method, q, dq, table, lb, ub):
    """:func:`core.kernel.ranges.bounds_range` over every state, one chunk per task."""
    m = q.size // table.shape[1]
    failure = check_chunks(q, dq, m, table.shape[1])
    if failure != DONE:
        return failure
    chunk, n_chunks = chunks(m, table.shape[1])
    failures = np.empty(n_chunks, np.int64)
    for c in numba.prange(n_chunks):
        stop = min(m, (c + 1) * chunk)
        failures[c] = bounds_range(method, q, dq, table, lb, ub, c * chunk, stop)
    return first_failure(failures)


@parallel_entry(TERMS)
def fill_terms_parallel(method, q, dq, table, lb, ub, lower, upper, repaired, conflict):
    """:func:`core.kernel.ranges.terms_range` over every state, one chunk per task."""
    m = q.size // table.shape[1]
    failure = check_chunks(q, dq, m, table.shape[1])
    if failure != DONE:
        return failure
    chunk, n_chunks = chunks(m, table.shape[1])
    failures = np.empty(n_chunks, np.int64)
    for c in numba.prange(n_chunks):
        stop = min(m, (c + 1) * chunk)
        failures[c] = terms_range(
            method, q, dq, table, lb, ub, lower, upper, repaired, conflict, c * chunk, stop
        )
    return first_failure(failures)
