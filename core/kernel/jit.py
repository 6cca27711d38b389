"""The compilation settings of the kernel.

``error_model="numpy"``: floating-point division by zero gives ``inf`` (IEEE 754) instead
of raising, as in numpy; Algorithm 1 relies on it at ``d = 0``. ``cache=True``: machine code
is stored on disk and reused by later processes. No ``fastmath``: the formulas are
evaluated exactly in the order written, so results do not depend on the compiler.

Scalar functions (:func:`kernel`) are compiled for the types their callers pass. The entry
points called from Python (:func:`entry`) are compiled for one explicit signature when their
module is imported, and compile nothing else: a call with other argument types raises
``TypeError`` instead of silently compiling a new specialisation.
"""

from __future__ import annotations

import numba

_OPTIONS = {"cache": True, "error_model": "numpy"}

#: Decorator for the scalar functions and the loops called from compiled code.
kernel = numba.njit(inline="always", **_OPTIONS)

#: Argument types of the entry points.
STATES = "float64[::1]"  # flat joint-states (q, dq, lb, ub)
TABLE = "float64[:, ::1]"  # the limit table, or per-constraint bounds (4, size)
MASK = "boolean[::1]"


def entry(signature: str):
    """Decorator for an entry point called from Python, compiled for ``signature`` only."""
    return numba.njit(signature, **_OPTIONS)


def parallel_entry(signature: str):
    """:func:`entry` for a loop split over threads with ``numba.prange``."""
    return numba.njit(signature, parallel=True, **_OPTIONS)
