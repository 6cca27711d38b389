"""A pool of local worker processes (``--executor local --workers W``)."""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from verify.executors.base import Executor, ExecutorError

#: Thread pools limited to one thread in each worker process: the campaign parallelises
#: over processes, and nested thread pools on a small machine only oversubscribe it.
SINGLE_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _init_worker(parent: int) -> None:
    """Runs in each worker before any task (and so before numpy or a solver is imported).

    Limits thread pools, ignores Ctrl-C (the terminal sends it to the whole process group;
    the campaign process handles it, commits and stops the pool, without a traceback from
    every worker), and starts a watchdog that ends the worker when the campaign process
    disappears: a hard-killed run (SIGKILL) leaves no orphan workers behind (they would
    otherwise wait forever on the task queue, whose other end their siblings hold).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for name in SINGLE_THREAD_ENV:
        os.environ.setdefault(name, "1")

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


class LocalExecutor(Executor):
    """A pool of local worker processes (:class:`concurrent.futures.ProcessPoolExecutor`).

    Workers are started with the ``spawn`` method by default: the parent may hold threads
    (tqdm's monitor, solver thread pools) that ``fork`` would copy in an undefined state.
    At most ``2 * workers`` tasks are in flight, so a long task list is not pickled at once.
    """

    name = "local"

    def __init__(self, workers: int | None = None, mp_context: str = "spawn") -> None:
        workers = (os.cpu_count() or 1) if workers is None else int(workers)
        if workers < 1:
            raise ExecutorError(f"--workers must be >= 1, got {workers}")
        self.workers = workers
        self.mp_context = mp_context
        self._pool: ProcessPoolExecutor | None = None

    def _ensure_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            context = multiprocessing.get_context(self.mp_context)
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=context,
                initializer=_init_worker,
                initargs=(os.getpid(),),
            )
        return self._pool

    def map(self, fn, tasks):
        pool = self._ensure_pool()
        pending = iter(tasks)
        running = set()
        window = 2 * self.workers
        try:
            for task in pending:
                running.add(pool.submit(fn, task))
                if len(running) >= window:
                    break
            while running:
                done, running = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    try:
                        result = future.result()
                    except BrokenProcessPool as error:
                        raise ExecutorError(
                            f"a worker process died ({error}); what finished is stored, "
                            "rerun with --resume to continue"
                        ) from error
                    yield result
                    for task in pending:
                        running.add(pool.submit(fn, task))
                        break
        finally:
            for future in running:
                future.cancel()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def abort(self) -> None:
        """Kill the workers instead of waiting for their running tasks (a task can take
        seconds; an interrupted run must stop within one): they hold nothing to save, the
        campaign process stores what they returned."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        processes = list(pool._processes.values())  # the public API only waits for them
        manager = pool._executor_manager_thread
        previous = threading.excepthook

        def quiet(args) -> None:
            # A worker killed while it wrote a result leaves half a message in the result
            # pipe; the pool's manager thread may fail on it. That thread is ending anyway.
            if args.thread is not manager:
                previous(args)

        threading.excepthook = quiet
        try:
            for process in processes:
                process.kill()
            for process in processes:
                process.join()
            # The pool sees its workers gone, fails what was pending and releases its queues
            # and semaphores (else the resource tracker reports them leaked at exit).
            pool.shutdown(wait=True, cancel_futures=True)
        finally:
            threading.excepthook = previous

    def describe(self) -> str:
        return f"local ({self.workers} worker process{'es' if self.workers > 1 else ''})"
