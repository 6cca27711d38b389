"""Campaign tasks on a ``dask.distributed`` cluster (``--executor dask --scheduler ADDR``).

:class:`DaskExecutor` implements :class:`~verify.executors.Executor` on a
:class:`distributed.Client`: every task is submitted once, under a key derived from its
identity (``run_task-<run token>-<index>-<task_id>``), and the results are yielded in
completion order through :class:`distributed.as_completed`. What the campaign relies on:

* **Task contents are not touched.** Each task object is pickled to a worker as it is; the
  deterministic partition of states into tasks stays the campaign's
  (:func:`verify.campaign.tasks.make_tasks`).
* **Each result exactly once.** A future completes once, and the iterator yields each key
  once (a repeat would be skipped). When a worker dies, the scheduler reschedules the tasks
  it was running or held results of on the other workers, so a killed worker costs time, not
  rows. A task that was on more than ``distributed.scheduler.allowed-failures`` (default 3)
  workers that died, or the loss of the scheduler, raises
  :class:`~verify.executors.ExecutorError`: the campaign keeps what it committed and
  ``--resume`` continues.
* **Oracles built once per worker and parameter set.** The task function caches the oracles
  in a module-level dict of the worker *process* (:mod:`verify.campaign.worker`), so
  with the recommended one thread per worker process (``dask worker --nthreads 1``) each
  process builds the oracles of a set once. A worker with several threads would share that
  cache and the oracle objects (a CasADi ``nlpsol``, cvxpy parameters) between threads,
  which is not safe: the executor therefore runs the task function under a per-process lock
  (:func:`run_exclusive`), i.e. one campaign task at a time per worker process, whatever
  ``--nthreads`` is. Parallelism comes from processes (``--nworkers``).
* **Progress.** The campaign's own bar counts the states of every yielded result, so it
  advances with the cluster's task completions; nothing extra is needed here.

Without a scheduler address the executor starts a :class:`distributed.LocalCluster` of
``workers`` processes with one thread each (the same code path on one machine).

The scheduler and the workers need the client's environment: this package installed (the
scheduler unpickles the submitted tasks, the workers import :mod:`verify.campaign.worker`
and this module by reference to run them) and the same solver versions. The executor checks the
import on the workers present when it connects. An ``oracle_factory`` (tests) must be
importable on the workers too: one pickled by value would be a new object in every task and
miss the per-process oracle cache, whose key includes it. Nanny-started workers get
``OMP_NUM_THREADS=1`` and friends from distributed's default
``distributed.nanny.pre-spawn-environ``, as the local pool does.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import os
import threading
import uuid
import warnings
from collections.abc import Callable, Iterator, Sequence
from functools import partial
from typing import Any

from verify.executors.base import Executor, ExecutorError

#: Seconds to wait for the scheduler to accept the connection.
CONNECT_TIMEOUT = 10.0
#: Seconds :meth:`DaskExecutor.map` waits for a first worker when the cluster has none.
WORKER_TIMEOUT = 120.0

#: How a cancelled future's result looks (distributed raises either, depending on the path).
_CANCELLED = (concurrent.futures.CancelledError, asyncio.CancelledError)

# One campaign task at a time per worker process (see the module docstring).
_TASK_LOCK = threading.Lock()


def run_exclusive(fn: Callable[[Any], Any], task: Any) -> Any:
    """``fn(task)`` under the process-wide task lock: thread safety on threaded workers."""
    with _TASK_LOCK:
        return fn(task)


def worker_environment() -> dict:
    """What a worker runs (called there by :meth:`DaskExecutor._check_workers`)."""
    import sys

    import verify

    return {
        "pid": os.getpid(),
        "python": sys.version.split()[0],
        "verify": os.path.dirname(verify.__file__),
    }


def _task_key(fn: Callable, token: str, index: int, task: Any) -> str:
    """The dask key of one task: function name, run token, position and task id."""
    name = getattr(fn, "__name__", "task")
    ident = getattr(task, "task_id", None)
    return f"{name}-{token}-{index:06d}" + ("" if ident is None else f"-{ident}")


class DaskExecutor(Executor):
    """Runs the campaign's tasks on a ``distributed`` cluster.

    Args:
        scheduler: Address of a running scheduler (``tcp://host:8786``). ``None``: start a
            local cluster of ``workers`` processes (one thread each) and close it with the
            executor.
        workers: Worker processes of the local cluster (default ``os.cpu_count()``). With
            ``scheduler`` the cluster's size is set where its workers are started
            (``dask worker ADDR --nworkers N --nthreads 1``), so giving both is an error.
        client: An existing :class:`distributed.Client` to use instead (tests, notebooks);
            it is not closed by :meth:`close`.
        connect_timeout: Seconds to wait for the scheduler (default :data:`CONNECT_TIMEOUT`).
        worker_timeout: Seconds :meth:`map` waits for a first worker on an empty cluster
            (default :data:`WORKER_TIMEOUT`).

    Raises:
        ExecutorError: the scheduler cannot be reached, the workers cannot import this
            package, or the options conflict.
    """

    name = "dask"

    def __init__(
        self,
        scheduler: str | None = None,
        workers: int | None = None,
        *,
        client=None,
        connect_timeout: float | None = None,
        worker_timeout: float | None = None,
    ) -> None:
        try:
            import distributed
        except ImportError as error:  # pragma: no cover - a dependency of the package
            raise ExecutorError(f"--executor dask needs the distributed package: {error}") from None
        connect_timeout = CONNECT_TIMEOUT if connect_timeout is None else float(connect_timeout)
        self.worker_timeout = WORKER_TIMEOUT if worker_timeout is None else float(worker_timeout)
        self._cluster = None
        self._own_client = client is None
        if client is not None:
            if scheduler is not None or workers is not None:
                raise ExecutorError("give either a client or --scheduler/--workers, not both")
            self.client = client
        elif scheduler is not None:
            if workers is not None:
                raise ExecutorError(
                    "--workers is not used with --scheduler: the cluster's workers are set "
                    "where they are started (dask worker ADDR --nworkers N --nthreads 1)"
                )
            try:
                self.client = distributed.Client(
                    scheduler, timeout=connect_timeout, set_as_default=False
                )
            except (OSError, TimeoutError, ValueError) as error:
                raise ExecutorError(
                    f"cannot connect to the dask scheduler at {scheduler!r}: {error}"
                ) from None
        else:
            n = (os.cpu_count() or 1) if workers is None else int(workers)
            if n < 1:
                raise ExecutorError(f"--workers must be >= 1, got {n}")
            try:
                self._cluster = distributed.LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0",  # any free port: no clash with other clusters
                    silence_logs=logging.ERROR,
                )
            except (OSError, RuntimeError, TimeoutError) as error:
                raise ExecutorError(f"cannot start a local dask cluster: {error}") from None
            self.client = distributed.Client(self._cluster, set_as_default=False)
        try:
            self._check_workers()
        except BaseException:
            self.close()
            raise

    # -- cluster state -------------------------------------------------------------------

    @property
    def address(self) -> str:
        return self.client.scheduler.address

    def nthreads(self) -> dict[str, int]:
        """Threads of each worker now connected (address -> threads)."""
        return dict(self.client.nthreads())

    def _check_workers(self) -> None:
        """The workers present can import this package; warn about threaded workers."""
        if not self.nthreads():
            return
        try:
            self.client.run(worker_environment)
        except Exception as error:
            raise ExecutorError(
                f"dask workers at {self.address} cannot run the campaign "
                f"({type(error).__name__}: {error}); install this package in the workers' "
                "environment"
            ) from None
        threaded = {w: n for w, n in self.nthreads().items() if n > 1}
        if threaded:
            warnings.warn(
                f"{len(threaded)} dask worker(s) have more than one thread: campaign tasks run "
                "one at a time per worker process; start workers with --nthreads 1 and "
                "--nworkers N to use N cores",
                RuntimeWarning,
                stacklevel=3,
            )

    def _wait_for_workers(self) -> None:
        if self.nthreads():
            return
        try:
            self.client.wait_for_workers(1, timeout=self.worker_timeout)
        except TimeoutError:
            raise ExecutorError(
                f"no dask worker joined the scheduler at {self.address} within "
                f"{self.worker_timeout:.0f} s (start some with: dask worker {self.address})"
            ) from None
        self._check_workers()

    # -- the interface -------------------------------------------------------------------

    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[Any]:
        """Submit every task once and yield ``fn(task)`` as the cluster completes them."""
        from distributed import KilledWorker, as_completed

        tasks = list(tasks)
        if not tasks:
            return
        self._wait_for_workers()
        token = uuid.uuid4().hex[:8]
        keys = [_task_key(fn, token, i, task) for i, task in enumerate(tasks)]
        futures = self.client.map(partial(run_exclusive, fn), tasks, key=keys, pure=False)
        pending = {future.key: future for future in futures}
        del futures
        completed = as_completed(
            list(pending.values()), with_results=True, raise_errors=False, loop=self.client.loop
        )
        try:
            for future, result in completed:
                key = future.key
                if pending.pop(key, None) is None:
                    continue  # defensive: never yield a key twice
                status = future.status
                future.release()
                if status == "error":
                    _typ, error, traceback = result
                    if isinstance(error, KilledWorker):
                        raise ExecutorError(
                            f"task {key} was on too many workers that died ({error}); "
                            "finished tasks are kept, continue with --resume"
                        ) from error
                    raise error.with_traceback(traceback)
                if status == "cancelled" or isinstance(result, _CANCELLED):
                    raise ExecutorError(
                        f"task {key} was cancelled (lost the scheduler at {self.address}?); "
                        "finished tasks are kept, continue with --resume"
                    )
                yield result
        finally:
            completed.clear()
            if pending:
                # Best effort: the scheduler may be gone already.
                with contextlib.suppress(Exception):
                    self.client.cancel(list(pending.values()))
                pending.clear()

    def close(self) -> None:
        client, cluster = getattr(self, "client", None), self._cluster
        if client is not None and self._own_client:
            client.close()
        if cluster is not None:
            cluster.close()
            self._cluster = None

    def describe(self) -> str:
        try:
            threads = self.nthreads()
            where = "local cluster" if self._cluster is not None else self.address
        except Exception:  # the scheduler is gone
            return "dask (disconnected)"
        n = len(threads)
        return (
            f"dask ({where}: {n} worker{'s' if n != 1 else ''}, "
            f"{sum(threads.values())} thread{'s' if sum(threads.values()) != 1 else ''})"
        )
