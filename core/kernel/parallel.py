"""The loops of :mod:`core.kernel.batch` split over threads, for large batches.

A batch is cut into chunks of about ``CHUNK_SIZE`` joint-states, each a task of
``numba.prange``. Chunks write disjoint parts of the outputs and every element is computed
on its own, so the result does not depend on the number of threads. Imported (and compiled
or loaded from the cache) on the first large batch only.
"""

from __future__ import annotations

import numba
import numpy as np

from .batch import bounds_range, terms_range
from .jit import MASK, STATES, TABLE, kernel, parallel_entry

#: Joint-states per task.
CHUNK_SIZE = 1 << 13


@kernel
def first_failure(failures):
    """The first index reported by the chunks, or ``-1``."""
    for failure in failures:
        if failure >= 0:
            return failure
    return -1


@parallel_entry(f"int64(int64, {STATES}, {STATES}, {TABLE}, float64, {STATES}, {STATES})")
def fill_bounds_parallel(method, q, dq, limits, dt, lb, ub):
    """:func:`core.kernel.batch.bounds_range` over every state, one chunk per task."""
    n = limits.shape[1]
    m = q.size // n
    chunk = max(1, CHUNK_SIZE // n)
    n_chunks = (m + chunk - 1) // chunk
    failures = np.empty(n_chunks, np.int64)
    for c in numba.prange(n_chunks):
        stop = min(m, (c + 1) * chunk)
        failures[c] = bounds_range(method, q, dq, limits, dt, lb, ub, c * chunk, stop)
    return first_failure(failures)


@parallel_entry(
    f"int64({STATES}, {STATES}, {TABLE}, float64, {STATES}, {STATES}, {TABLE}, {TABLE}, {MASK})"
)
def fill_terms_parallel(q, dq, limits, dt, lb, ub, lower, upper, repaired):
    """:func:`core.kernel.batch.terms_range` over every state, one chunk per task."""
    n = limits.shape[1]
    m = q.size // n
    chunk = max(1, CHUNK_SIZE // n)
    n_chunks = (m + chunk - 1) // chunk
    failures = np.empty(n_chunks, np.int64)
    for c in numba.prange(n_chunks):
        stop = min(m, (c + 1) * chunk)
        failures[c] = terms_range(
            q, dq, limits, dt, lb, ub, lower, upper, repaired, c * chunk, stop
        )
    return first_failure(failures)
