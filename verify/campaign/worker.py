"""What runs on a worker: one task's states solved by every oracle, never raising.

A worker process keeps the oracles of the last few parameter sets it saw
(:data:`ORACLE_CACHE_SIZE`), so consecutive tasks of a set build nothing: the build (a
CasADi ``nlpsol``, a cvxpy canonicalisation) is the expensive part.
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from dataclasses import dataclass

from verify import interrupt
from verify.campaign.tasks import Task
from verify.oracles import OK, build_oracle

#: Parameter sets whose oracles a worker process keeps.
ORACLE_CACHE_SIZE = 4


@dataclass(frozen=True)
class Solve:
    """One oracle result at one state, as returned by a worker."""

    oracle: str
    state_index: int
    lb: float
    ub: float
    lb_outer: float
    ub_outer: float
    status: str
    solve_time: float


@dataclass(frozen=True)
class TaskResult:
    """Every solve of one task, the oracles' tolerances and the time spent building them."""

    task_id: str
    parameter_set: str
    solves: tuple[Solve, ...]
    tolerances: tuple[tuple[str, float, str], ...]  # (oracle, value, justification)
    build_time: float


_ORACLE_CACHE: OrderedDict = OrderedDict()


def clear_oracle_cache() -> None:
    """Forget the oracles this process built (tests that count builds)."""
    _ORACLE_CACHE.clear()


def _oracle(task: Task, name: str, options: tuple):
    """The oracle of ``(params, name, options)``, built once per worker process.

    The key holds the factory actually called, so that oracles of another factory (a test
    double, or a replaced default) are never served from the cache.
    """
    factory = task.factory or build_oracle
    key = (task.params, name, options, factory)
    if key in _ORACLE_CACHE:
        _ORACLE_CACHE.move_to_end(key)
        return _ORACLE_CACHE[key], 0.0
    start = time.perf_counter()
    oracle = factory(name, task.params, **dict(options))
    elapsed = time.perf_counter() - start
    _ORACLE_CACHE[key] = oracle
    sets = {k[0] for k in _ORACLE_CACHE}
    while len(sets) > ORACLE_CACHE_SIZE:
        oldest = next(iter(_ORACLE_CACHE))[0]
        for k in [k for k in _ORACLE_CACHE if k[0] == oldest]:
            del _ORACLE_CACHE[k]
        sets = {k[0] for k in _ORACLE_CACHE}
    return oracle, elapsed


def _error_text(error: BaseException) -> str:
    text = f"{type(error).__name__}: {error}".replace("\n", " ")
    return text[:300]


def run_task(task: Task) -> TaskResult:
    """Solve every state of ``task`` with every oracle; never raises for a solver problem.

    A failure to build an oracle, an exception in ``solve`` or a non-finite "ok" result is
    recorded as the status ``error: ...`` of the affected rows: it is counted, not dropped.
    """
    solves: list[Solve] = []
    tolerances = []
    build_time = 0.0
    for name, options in task.oracles:
        try:
            oracle, elapsed = _oracle(task, name, options)
            build_time += elapsed
            tolerance = oracle.tolerance()
            tolerances.append((name, float(tolerance.value), str(tolerance.justification)))
        except Exception as error:
            status = f"error: building the oracle failed: {_error_text(error)}"
            tolerances.append((name, math.nan, status))
            solves.extend(
                Solve(name, i, math.nan, math.nan, math.nan, math.nan, status, 0.0)
                for i in task.indices
            )
            continue
        for i, state in zip(task.indices, task.states, strict=True):
            interrupt.check()  # a signal a library swallowed (in-process runs)
            start = time.perf_counter()
            try:
                r = oracle.solve(*state)
                lb, ub = float(r.lb), float(r.ub)
                lb_outer, ub_outer = float(r.lb_outer), float(r.ub_outer)
                status = str(r.status)
                solve_time = float(r.solve_time) or time.perf_counter() - start
                if status == OK and not (math.isfinite(lb) and math.isfinite(ub)):
                    status = f"error: status ok with non-finite bounds ({lb}, {ub})"
            except Exception as error:
                lb = ub = lb_outer = ub_outer = math.nan
                status = f"error: solve raised {_error_text(error)}"
                solve_time = time.perf_counter() - start
            solves.append(Solve(name, i, lb, ub, lb_outer, ub_outer, status, solve_time))
    return TaskResult(task.task_id, task.params.name, tuple(solves), tuple(tolerances), build_time)
