"""The interface every executor implements, and the in-process one.

An :class:`Executor` maps a picklable, module-level function over a sequence of tasks and
yields the results *in completion order* (the campaign writes each result as it arrives and
does not care about order). A new back end only has to implement :meth:`Executor.map` (and
:meth:`Executor.close` if it holds resources); the function it runs caches expensive state
(the oracles) per worker process itself, see :mod:`verify.campaign.worker`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from verify.interrupt import received


class ExecutorError(RuntimeError):
    """An executor cannot be created or lost its workers."""


class Executor(ABC):
    """Runs ``fn(task)`` for every task and yields the results as they complete."""

    name = "executor"

    @abstractmethod
    def map(self, fn: Callable[[Any], Any], tasks: Sequence[Any]) -> Iterator[Any]:
        """Yield ``fn(task)`` for each task, in completion order.

        An exception raised by ``fn`` propagates out of the iterator (the campaign's task
        function never raises for a solver failure: it records it in the result).
        """

    def close(self) -> None:  # noqa: B027 - optional hook, most executors hold nothing
        """Release workers; the executor is not used afterwards."""

    def abort(self) -> None:
        """Stop at once, abandoning running tasks (an interrupted campaign: what finished
        is stored, ``--resume`` redoes the rest); by default :meth:`close`."""
        self.close()

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, exc_type, exc, traceback) -> None:
        """:meth:`abort` when leaving on an interruption (:mod:`verify.interrupt`), else
        :meth:`close`."""
        if exc_type is not None and (issubclass(exc_type, KeyboardInterrupt) or received()):
            self.abort()
        else:
            self.close()

    def describe(self) -> str:
        return self.name


class SerialExecutor(Executor):
    """Everything in the calling process, in task order."""

    name = "serial"

    def map(self, fn, tasks):
        for task in tasks:
            yield fn(task)
