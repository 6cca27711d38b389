"""The compilation settings of the kernel.

``error_model="numpy"``: floating-point division by zero gives ``inf`` (IEEE 754) instead
of raising, as in numpy; Algorithm 1 relies on it at ``d = 0``. ``cache=True``: machine code
is stored on disk and reused by later processes. No ``fastmath``: the formulas are
evaluated exactly in the order written, so results do not depend on the compiler.

Scalar functions (:func:`kernel`) are compiled for the types their callers pass and inlined
into them at numba's IR level, so the loops run without calls. A few large functions that
their callers evaluate more than once (one side of the jerk-limited problem: twice per joint)
are :func:`shared` instead: compiled once and called, which keeps the machine code of every
caller small and its compilation short.

The entry points called from Python (:func:`entry`) are compiled for one explicit signature
on their first call (:class:`Entry`), not when their module is imported: a process pays only
for the entries it calls. Each compiles nothing else: a call with other argument types raises
``TypeError`` instead of silently compiling a new specialisation.

numba invalidates a cached function when its own source file changes, not when a function
it calls (and inlines) does. The cache of every function of :mod:`core` is therefore
stamped with a hash of all the package's sources, so that editing any of them recompiles
everything that could depend on it. The cache is in ``NUMBA_CACHE_DIR`` if set and writable,
else beside the sources, else in the user's cache directory, else (nothing writable: a
read-only install and ``HOME``) in a directory of the process that is removed at its exit.
"""

from __future__ import annotations

import atexit
import hashlib
import logging
import os
import shutil
import tempfile
from collections.abc import Callable
from functools import cache, cached_property
from pathlib import Path
from typing import Any

import numba
from numba.core import caching

_PACKAGE = Path(__file__).resolve().parents[1]
LOG = logging.getLogger("core")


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


class UserWideLocator(_PackageStamp, caching.UserWideCacheLocator):
    """In the user's cache directory (under ``HOME``) when the package cannot be written."""


@cache
def _process_cache_dir() -> str:
    """A new directory of this process in the system's temporary directory, removed at exit."""
    path = tempfile.mkdtemp(prefix="viability-bounds-numba-")
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


class ProcessLocator(_PackageStamp, caching.UserWideCacheLocator):
    """In :func:`_process_cache_dir` when none of the above can be written (a read-only
    package and an unwritable ``HOME`` or ``NUMBA_CACHE_DIR``): the kernel is then compiled in
    each process instead of numba refusing to compile it at all."""

    def __init__(self, py_func: Callable[..., Any], py_file: str) -> None:
        super().__init__(py_func, py_file)
        self._cache_path = os.path.join(
            _process_cache_dir(), self.get_suitable_cache_subpath(py_file)
        )


caching.CacheImpl._locator_classes[:0] = [
    UserDirLocator,
    InTreeLocator,
    UserWideLocator,
    ProcessLocator,
]

#: Decorator for the scalar functions and the loops called from compiled code.
kernel = numba.njit(cache=True, error_model="numpy", inline="always")

#: Decorator for a large scalar function called more than once per joint: compiled once.
shared = numba.njit(cache=True, error_model="numpy")

#: Argument types of the entry points.
STATES = "float64[::1]"  # flat joint-states (q, dq, lb, ub)
TABLE = "float64[:, ::1]"  # the limit table, or per-constraint bounds (4, size)
MASK = "boolean[::1]"
#: Signature of the bounds entries: ``(method, q, dq, table, lb, ub) -> code``.
BOUNDS = f"int64(int64, {STATES}, {STATES}, {TABLE}, {STATES}, {STATES})"
#: Signature of the terms entries: the bounds' with ``lower, upper, repaired, conflict``.
TERMS = BOUNDS[:-1] + f", {TABLE}, {TABLE}, {MASK}, {MASK})"


class Entry:
    """An entry point compiled for one signature on its first call (or :attr:`dispatcher`).

    Calling it calls the compiled function; a caller on a hot path keeps
    :attr:`dispatcher` itself, which skips this object's Python-level call.
    """

    def __init__(self, py_func: Callable[..., Any], signature: str, parallel: bool) -> None:
        self.py_func = py_func
        self.signature = signature
        self.parallel = parallel
        self.__doc__ = py_func.__doc__
        self.__name__ = py_func.__name__

    @cached_property
    def dispatcher(self) -> Any:
        """The numba dispatcher, compiled (or loaded from the cache) on first access.

        A compilation (no machine code for this package's sources in the cache) is announced
        first by one line on the ``core`` logger.
        """
        if not self.is_cached():
            LOG.warning(
                "core: compiling %s for this machine (a few seconds, once: cached in %s)",
                self.__name__,
                caching.FunctionCache(self.py_func).cache_path,
            )
        compile_for = numba.njit(
            self.signature, cache=True, error_model="numpy", parallel=self.parallel
        )
        return compile_for(self.py_func)

    def __call__(self, *args: Any) -> Any:
        return self.dispatcher(*args)

    def is_cached(self) -> bool:
        """Whether the disk cache holds machine code of this entry for the current sources."""
        try:
            return bool(caching.FunctionCache(self.py_func)._cache_file._load_index())
        except (OSError, RuntimeError):  # no usable cache directory: numba compiles
            return False


def entry(signature: str) -> Callable[[Callable[..., Any]], Entry]:
    """Decorator for an entry point called from Python, compiled for ``signature`` only."""
    return lambda py_func: Entry(py_func, signature, parallel=False)


def parallel_entry(signature: str) -> Callable[[Callable[..., Any]], Entry]:
    """:func:`entry` for a loop split over threads with ``numba.prange``."""
    return lambda py_func: Entry(py_func, signature, parallel=True)
