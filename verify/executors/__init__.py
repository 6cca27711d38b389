"""Where campaign tasks run: one small interface (:mod:`~verify.executors.base`), several
back ends.

* :class:`~verify.executors.base.SerialExecutor`: in this process, in order (``--workers 1``,
  tests, debugging);
* :class:`~verify.executors.local.LocalExecutor`: a
  :class:`concurrent.futures.ProcessPoolExecutor` with ``--workers`` processes;
* :class:`~verify.executors.dask_cluster.DaskExecutor`: a ``distributed`` cluster at
  ``--scheduler ADDR`` (or a local cluster of ``--workers`` processes without it), imported
  only by :func:`make_executor` so that local runs never import ``distributed``.
"""

from __future__ import annotations

import os

from verify.executors.base import Executor, ExecutorError, SerialExecutor
from verify.executors.local import LocalExecutor

EXECUTORS = ("local", "dask")


def make_executor(
    kind: str = "local", workers: int | None = None, scheduler: str | None = None
) -> Executor:
    """The executor for ``--executor KIND --workers W --scheduler ADDR``.

    ``local`` with one worker runs in this process (:class:`SerialExecutor`): same code path,
    no process start-up.
    """
    if kind == "local":
        if scheduler is not None:
            raise ExecutorError("--scheduler is only meaningful with --executor dask")
        n = (os.cpu_count() or 1) if workers is None else int(workers)
        if n < 1:
            raise ExecutorError(f"--workers must be >= 1, got {n}")
        return SerialExecutor() if n == 1 else LocalExecutor(n)
    if kind == "dask":
        from verify.executors.dask_cluster import DaskExecutor

        return DaskExecutor(scheduler, workers)
    raise ExecutorError(f"unknown executor {kind!r}; choose from {', '.join(EXECUTORS)}")


__all__ = [
    "EXECUTORS",
    "Executor",
    "ExecutorError",
    "LocalExecutor",
    "SerialExecutor",
    "make_executor",
]
