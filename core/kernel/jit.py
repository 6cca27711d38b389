"""The compilation settings of the kernel.

``error_model="numpy"``: floating-point division by zero gives ``inf`` (IEEE 754) instead
of raising, as in numpy; Algorithm 1 relies on it at ``d = 0``. ``cache=True``: machine code
is stored on disk and reused by later processes. No ``fastmath``: the formulas are
evaluated exactly in the order written, so results do not depend on the compiler.

Scalar functions (:func:`kernel`) are compiled for the types their callers pass. The entry
points called from Python (:func:`entry`) are compiled for one explicit signature when their
module is imported, and compile nothing else: a call with other argument types raises
``TypeError`` instead of silently compiling a new specialisation.

numba invalidates a cached function when its own source file changes, not when a function
it calls (and inlines) does. The cache of every function of :mod:`core` is therefore
stamped with a hash of all the package's sources, so that editing any of them recompiles
everything that could depend on it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import numba
from numba.core import caching

_PACKAGE = Path(__file__).resolve().parents[1]


@cache
def source_fingerprint() -> str:
    """SHA-256 of the sources of the package, the stamp of its cached machine code."""
    digest = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(_PACKAGE).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


class _PackageStamp(caching._CacheLocator):
    """Cache locator mixin: functions of this package, stamped with :func:`source_fingerprint`."""

    def get_source_stamp(self) -> str:
        return source_fingerprint()

    @classmethod
    def from_function(cls, py_func, py_file):
        if not Path(py_file).resolve().is_relative_to(_PACKAGE):
            return None
        return super().from_function(py_func, py_file)


class UserDirLocator(_PackageStamp, caching.UserProvidedCacheLocator):
    """In ``NUMBA_CACHE_DIR`` when it is set."""


class InTreeLocator(_PackageStamp, caching.InTreeCacheLocator):
    """In the package's ``__pycache__`` directories otherwise."""


caching.CacheImpl._locator_classes[:0] = [UserDirLocator, InTreeLocator]

#: Decorator for the scalar functions and the loops called from compiled code.
kernel = numba.njit(cache=True, error_model="numpy", inline="always")

#: Argument types of the entry points.
STATES = "float64[::1]"  # flat joint-states (q, dq, lb, ub)
TABLE = "float64[:, ::1]"  # the limit table, or per-constraint bounds (4, size)
MASK = "boolean[::1]"
#: Signature of the bounds entries: ``(method, q, dq, table, lb, ub) -> code``.
BOUNDS = f"int64(int64, {STATES}, {STATES}, {TABLE}, {STATES}, {STATES})"
#: Signature of the terms entries: the bounds' with ``lower, upper, repaired, conflict``.
TERMS = BOUNDS[:-1] + f", {TABLE}, {TABLE}, {MASK}, {MASK})"


def entry(signature: str) -> Callable[[Callable[..., Any]], Any]:
    """Decorator for an entry point called from Python, compiled for ``signature`` only."""
    return numba.njit(signature, cache=True, error_model="numpy")


def parallel_entry(signature: str) -> Callable[[Callable[..., Any]], Any]:
    """:func:`entry` for a loop split over threads with ``numba.prange``."""
    return numba.njit(signature, cache=True, error_model="numpy", parallel=True)
