"""The loops of :mod:`core.kernel.jerk_batch` split over threads, for large batches: the
chunks of :mod:`core.kernel.parallel`, one ``numba.prange`` task each, writing disjoint
parts of the outputs, so the result does not depend on the number of threads. Imported (and
compiled or loaded from the cache) on the first large batch only.
"""

from __future__ import annotations

import numba
import numpy as np

from .jerk_batch import JERK_BOUNDS, JERK_TERMS
from .jerk_joints import jerk_bounds_range, jerk_terms_range
from .jit import parallel_entry
from .parallel import chunks, first_failure

#: The ranges called, not inlined, from the parallel loops (numba's analysis of a parallel
#: loop fails on the tuples of the jerk-limited sides once they are inlined into it).
bounds_range = numba.njit(error_model="numpy")(jerk_bounds_range.py_func)
terms_range = numba.njit(error_model="numpy")(jerk_terms_range.py_func)


@parallel_entry(JERK_BOUNDS)
def fill_jerk_bounds_parallel(method, q, dq, ddq, table, lb, ub):
    """:func:`core.kernel.jerk_joints.jerk_bounds_range` over every state, a chunk per task."""
    m = q.size // table.shape[1]
    chunk, n_chunks = chunks(m, table.shape[1])
    failures = np.empty(n_chunks, np.int64)
    for c in numba.prange(n_chunks):
        stop = min(m, (c + 1) * chunk)
        failures[c] = bounds_range(q, dq, ddq, table, lb, ub, c * chunk, stop)
    return first_failure(failures)


@parallel_entry(JERK_TERMS)
def fill_jerk_terms_parallel(method, q, dq, ddq, table, lb, ub, lower, upper, repaired, conflict):
    """:func:`core.kernel.jerk_joints.jerk_terms_range` over every state, a chunk per task."""
    m = q.size // table.shape[1]
    chunk, n_chunks = chunks(m, table.shape[1])
    failures = np.empty(n_chunks, np.int64)
    for c in numba.prange(n_chunks):
        stop = min(m, (c + 1) * chunk)
        failures[c] = terms_range(
            q, dq, ddq, table, lb, ub, lower, upper, repaired, conflict, c * chunk, stop
        )
    return first_failure(failures)
