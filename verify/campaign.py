"""The certification campaign: sample states, run the oracles, store the rows, certify.

Data flow (DESIGN): parameter sets -> :mod:`verify.sampler` -> states -> closed form
(:func:`core.acc_bounds_with_info`) and oracle bounds -> SQLite rows
(:mod:`verify.store`) -> ``certificate.json`` (:mod:`verify.certificate`).

The work is partitioned deterministically into :class:`Task` s, each a chunk of
``chunk_size`` consecutive states of one parameter set, with every oracle. A task builds
each oracle once for its parameter set (the build is the expensive part) and solves all its
states; a worker process keeps the oracles of the last few parameter sets it saw
(:data:`ORACLE_CACHE_SIZE`), so consecutive tasks of a set build nothing. Tasks run on an
:class:`~verify.executors.Executor` and their results are committed to the store in
batches; ``resume`` skips the tasks the store marks complete and redoes the others, so an
interrupted run resumed gives the certificate of an uninterrupted one.
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections import OrderedDict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import core
import core.paper
from verify.certificate import CERTIFICATE_NAME, build_certificate, write_certificate
from verify.executors import Executor, SerialExecutor
from verify.parameters import ConfigError, ParameterSet
from verify.sampler import SAMPLER_VERSION, StateSample, sample_states
from verify.store import CampaignStore, ResultRow

#: The oracles of a default campaign (names of ``verify.oracles.ORACLES``).
DEFAULT_ORACLES = ("ipopt", "socp", "dense")
#: Oracles that solve the truncated problem (4) and take the horizon option.
HORIZON_ORACLES = ("ipopt", "socp")
#: Name of the horizon-length option of the horizon oracles.
HORIZON_OPTION = "n_steps"
#: Horizon outside condition (11), in multiples of ``N*``: ``N*`` is only guaranteed to be
#: long enough to stop under (11), so sets violating it get a longer inner horizon.
HORIZON_FACTOR_OUTSIDE_11 = 4
#: States per task.
DEFAULT_CHUNK_SIZE = 20
#: Parameter sets whose oracles a worker process keeps.
ORACLE_CACHE_SIZE = 4
#: Commit to the store at least this often [s] (and at the end).
COMMIT_SECONDS = 2.0

CONFIG_VERSION = 1

OracleFactory = Callable[..., object]


def default_oracle_factory(name: str, params: ParameterSet, **options):
    """``verify.oracles.build_oracle``, imported only where an oracle is built."""
    from verify.oracles import build_oracle

    return build_oracle(name, params, **options)


def available_oracles() -> tuple[str, ...] | None:
    """Names in ``verify.oracles.ORACLES``, or ``None`` if the registry cannot be imported."""
    try:
        from verify.oracles import ORACLES
    except ImportError:
        return None
    return tuple(ORACLES)


@dataclass(frozen=True)
class CampaignConfig:
    """Everything that determines the rows of a campaign (and nothing that does not).

    Attributes:
        parameter_sets: The sets to certify (unique names).
        samples: States per parameter set.
        seed: Seed of the sampler.
        oracles: Oracle names.
        oracle_options: Extra options per oracle name, passed to ``build_oracle``.
        chunk_size: States per task.
        horizon_factor: Horizon of the horizon oracles outside (11), in multiples of ``N*``.
        boundary_slack: States whose viability margin (:func:`viability_margin`, in units of
            ``dq_max``) is below this, and whose interval is (nearly) one point, are
            *borderline*: an oracle may call them feasible or infeasible without failing, see
            :func:`verify.certificate.is_borderline`.
    """

    parameter_sets: tuple[ParameterSet, ...]
    samples: int
    seed: int = 0
    oracles: tuple[str, ...] = DEFAULT_ORACLES
    oracle_options: dict = field(default_factory=dict)
    chunk_size: int = DEFAULT_CHUNK_SIZE
    horizon_factor: int = HORIZON_FACTOR_OUTSIDE_11
    boundary_slack: float = 1e-6

    def __post_init__(self) -> None:
        object.__setattr__(self, "parameter_sets", tuple(self.parameter_sets))
        object.__setattr__(self, "oracles", tuple(self.oracles))
        if not self.parameter_sets:
            raise ConfigError("a campaign needs at least one parameter set")
        names = [p.name for p in self.parameter_sets]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ConfigError(f"duplicate parameter set names: {duplicates}")
        if self.samples < 1:
            raise ConfigError(f"--samples must be >= 1, got {self.samples}")
        if self.chunk_size < 1:
            raise ConfigError(f"chunk size must be >= 1, got {self.chunk_size}")
        if not self.oracles or len(set(self.oracles)) != len(self.oracles):
            raise ConfigError(f"oracles must be distinct and non-empty, got {self.oracles}")

    def options_for(self, params: ParameterSet, oracle: str) -> dict:
        """Options of ``oracle`` on ``params``: the horizon for horizon oracles, then extras.

        Under (11) the horizon is ``N* = params.stopping_steps`` (DESIGN §2: the inner value
        is exact from there on); outside (11) ``horizon_factor * N*``.
        """
        options = {}
        if oracle in HORIZON_ORACLES:
            n_star = params.stopping_steps
            options[HORIZON_OPTION] = (
                n_star if params.condition_11 else self.horizon_factor * n_star
            )
        options.update(self.oracle_options.get(oracle, {}))
        return options

    def as_dict(self) -> dict:
        """JSON-able form, stored in the campaign's ``meta`` table and the certificate."""
        return {
            "version": CONFIG_VERSION,
            "sampler_version": SAMPLER_VERSION,
            "seed": self.seed,
            "samples": self.samples,
            "chunk_size": self.chunk_size,
            "horizon_factor_outside_11": self.horizon_factor,
            "boundary_slack": self.boundary_slack,
            "oracles": list(self.oracles),
            "parameter_sets": [p.to_dict() for p in self.parameter_sets],
            "oracle_options": {
                p.name: {o: self.options_for(p, o) for o in self.oracles}
                for p in self.parameter_sets
            },
        }


@dataclass(frozen=True)
class Task:
    """A chunk of states of one parameter set, to be solved by every oracle.

    Picklable; ``factory`` must be a module-level callable (``None``: the registry).
    """

    task_id: str
    params: ParameterSet
    oracles: tuple[tuple[str, tuple[tuple[str, object], ...]], ...]
    indices: tuple[int, ...]
    q: tuple[float, ...]
    dq: tuple[float, ...]
    factory: OracleFactory | None = None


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
    task_id: str
    parameter_set: str
    solves: tuple[Solve, ...]
    tolerances: tuple[tuple[str, float, str], ...]  # (oracle, value, justification)
    build_time: float


# -- worker side -------------------------------------------------------------------------

_ORACLE_CACHE: OrderedDict = OrderedDict()


def _oracle(task: Task, name: str, options: tuple):
    """The oracle of ``(params, name, options)``, built once per worker process.

    The key holds the factory actually called, so that oracles of another factory (a test
    double, or a replaced default) are never served from the cache.
    """
    factory = task.factory or default_oracle_factory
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
    solves = []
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
        for i, q, dq in zip(task.indices, task.q, task.dq, strict=True):
            start = time.perf_counter()
            try:
                r = oracle.solve(q, dq)
                lb, ub = float(r.lb), float(r.ub)
                lb_outer, ub_outer = float(r.lb_outer), float(r.ub_outer)
                status = str(r.status)
                solve_time = float(r.solve_time) or time.perf_counter() - start
                if status == "ok" and not (math.isfinite(lb) and math.isfinite(ub)):
                    status = f"error: status ok with non-finite bounds ({lb}, {ub})"
            except Exception as error:
                lb = ub = lb_outer = ub_outer = math.nan
                status = f"error: solve raised {_error_text(error)}"
                solve_time = time.perf_counter() - start
            solves.append(Solve(name, i, lb, ub, lb_outer, ub_outer, status, solve_time))
    return TaskResult(task.task_id, task.params.name, tuple(solves), tuple(tolerances), build_time)


# -- campaign side -----------------------------------------------------------------------


@dataclass(frozen=True)
class ClosedForm:
    """Algorithm 3 on the states of one set, with what the certificate needs to know."""

    lb: np.ndarray
    ub: np.ndarray
    viable: np.ndarray
    repaired: np.ndarray
    margin: np.ndarray


def viability_margin(q, dq, params: ParameterSet) -> np.ndarray:
    """Signed distance to the boundary of ``Vc`` in velocity units, divided by ``dq_max``.

    The smallest of ``dq_VM(q) - dq``, ``dq - dq_Vm(q)`` (eqs. (8)-(9)), ``dq_max - |dq|``
    and the position margins ``(q_max - q) / dt``, ``(q - q_min) / dt``; positive inside
    ``Vc``, negative outside.
    """
    q = np.asarray(q, dtype=float)
    dq = np.asarray(dq, dtype=float)
    limits = params.limits
    terms = np.stack(
        [
            core.paper.max_viable_velocity(q, limits) - dq,
            dq - core.paper.min_viable_velocity(q, limits),
            params.dq_max - np.abs(dq),
            (params.q_max - q) / params.dt,
            (q - params.q_min) / params.dt,
        ]
    )
    return terms.min(axis=0) / params.dq_max


def closed_form(sample: StateSample) -> ClosedForm:
    p = sample.params
    q, dq = sample.q[:, None], sample.dq[:, None]
    info = core.acc_bounds_with_info(q, dq, p.limits, p.dt)
    viable = core.is_viable(q, dq, p.limits)[:, 0]
    return ClosedForm(
        info.lb[:, 0],
        info.ub[:, 0],
        viable,
        info.repaired[:, 0],
        viability_margin(sample.q, sample.dq, p),
    )


def make_tasks(
    config: CampaignConfig,
    samples: dict[str, StateSample],
    factory: OracleFactory | None = None,
) -> list[Task]:
    """The deterministic partition: per set, chunks of ``chunk_size`` consecutive states."""
    tasks = []
    for params in config.parameter_sets:
        sample = samples[params.name]
        oracles = tuple(
            (name, tuple(sorted(config.options_for(params, name).items())))
            for name in config.oracles
        )
        for chunk, start in enumerate(range(0, len(sample), config.chunk_size)):
            stop = min(start + config.chunk_size, len(sample))
            tasks.append(
                Task(
                    f"{params.name}#{chunk:04d}",
                    params,
                    oracles,
                    tuple(range(start, stop)),
                    tuple(float(x) for x in sample.q[start:stop]),
                    tuple(float(x) for x in sample.dq[start:stop]),
                    factory,
                )
            )
    return tasks


def result_rows(
    result: TaskResult, sample: StateSample, cf: ClosedForm, task_id: str
) -> list[ResultRow]:
    """Store rows of one task: the worker's solves joined with the state and closed form."""
    rows = []
    for s in result.solves:
        i = s.state_index
        ok = s.status == "ok"
        rows.append(
            ResultRow(
                parameter_set=result.parameter_set,
                state_index=i,
                oracle=s.oracle,
                task_id=task_id,
                q=float(sample.q[i]),
                dq=float(sample.dq[i]),
                stratum=sample.stratum[i],
                region=int(sample.region[i]),
                viable=bool(cf.viable[i]),
                repaired=bool(cf.repaired[i]),
                margin=float(cf.margin[i]),
                cf_lb=float(cf.lb[i]),
                cf_ub=float(cf.ub[i]),
                lb=s.lb,
                ub=s.ub,
                lb_outer=s.lb_outer,
                ub_outer=s.ub_outer,
                err_lb=abs(float(cf.lb[i]) - s.lb) if ok else math.nan,
                err_ub=abs(float(cf.ub[i]) - s.ub) if ok else math.nan,
                status=s.status,
                solve_time=s.solve_time,
            )
        )
    return rows


class _Progress:
    """tqdm on stderr (disabled when stderr is not a terminal), counting states."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.bar = None
        if enabled and total:
            from tqdm import tqdm

            self.bar = tqdm(
                total=total,
                unit="state",
                file=sys.stderr,
                disable=not sys.stderr.isatty(),
                desc="certify",
                dynamic_ncols=True,
            )

    def update(self, n: int, label: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(label, refresh=False)
            self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


@dataclass
class CampaignOutcome:
    """What :func:`run_campaign` returns: the certificate and where it was written."""

    certificate: dict
    certificate_path: Path
    store_path: Path
    tasks_total: int
    tasks_skipped: int
    wall_time: float


def _check_oracle_names(config: CampaignConfig, factory: OracleFactory | None) -> None:
    if factory is not None:
        return
    names = available_oracles()
    if names is None:
        raise ConfigError("the oracle registry verify.oracles.ORACLES is not available")
    unknown = [o for o in config.oracles if o not in names]
    if unknown:
        raise ConfigError(f"unknown oracle(s) {unknown}; available: {list(names)}")


def run_campaign(
    config: CampaignConfig,
    out_dir: str | Path,
    *,
    executor: Executor | None = None,
    resume: bool = False,
    progress: bool = True,
    oracle_factory: OracleFactory | None = None,
    commit_seconds: float = COMMIT_SECONDS,
    log: Callable[[str], None] | None = None,
) -> CampaignOutcome:
    """Run (or resume) a campaign into ``out_dir`` and write ``certificate.json``.

    Args:
        config: The campaign configuration.
        out_dir: Output directory (``campaign.sqlite`` and ``certificate.json``).
        executor: Where tasks run (default: in this process).
        resume: Continue the store in ``out_dir`` (same configuration required) instead of
            replacing it.
        progress: Show a tqdm bar on stderr (when it is a terminal).
        oracle_factory: ``factory(name, params, **options) -> Oracle`` instead of the
            registry (tests); a module-level callable if the executor uses processes.
        commit_seconds: Commit finished tasks at least this often.
        log: Where to print progress notes (default: nowhere).

    Raises:
        ConfigError: bad configuration, unknown oracle, or a resumed store that differs.
    """
    log = log or (lambda _message: None)
    start = time.perf_counter()
    _check_oracle_names(config, oracle_factory)
    out_dir = Path(out_dir)
    samples = {p.name: sample_states(p, config.samples, config.seed) for p in config.parameter_sets}
    closed = {name: closed_form(sample) for name, sample in samples.items()}
    tasks = make_tasks(config, samples, oracle_factory)
    executor = executor or SerialExecutor()
    with CampaignStore.open(out_dir, config.as_dict(), resume=resume) as store:
        done = store.completed_tasks()
        pending = [t for t in tasks if t.task_id not in done]
        skipped = len(tasks) - len(pending)
        if resume:
            log(f"resume: {skipped} of {len(tasks)} tasks already complete")
        bar = _Progress(sum(len(t.indices) for t in pending), progress)
        buffer: list[tuple[str, str, list[ResultRow]]] = []
        tolerances: dict[tuple[str, str], tuple[str, str, float, str]] = {}
        last_commit = time.monotonic()

        def flush() -> None:
            nonlocal last_commit
            if buffer or tolerances:
                store.write_tasks(buffer, tolerances.values())
                buffer.clear()
                tolerances.clear()
            last_commit = time.monotonic()

        try:
            for result in executor.map(run_task, pending):
                sample = samples[result.parameter_set]
                rows = result_rows(result, sample, closed[result.parameter_set], result.task_id)
                buffer.append((result.task_id, result.parameter_set, rows))
                for oracle, value, justification in result.tolerances:
                    tolerances[(result.parameter_set, oracle)] = (
                        result.parameter_set,
                        oracle,
                        value,
                        justification,
                    )
                bar.update(len(rows) // max(len(config.oracles), 1), result.parameter_set)
                if time.monotonic() - last_commit >= commit_seconds:
                    flush()
        finally:
            # Interrupted or not, what has finished is kept: --resume picks it up.
            flush()
            bar.close()
        wall_time = time.perf_counter() - start
        certificate = build_certificate(
            config.as_dict(),
            config.parameter_sets,
            store.rows(),
            store.tolerances(),
            {p.name: samples[p.name].counts() for p in config.parameter_sets},
            timing={
                "wall_time_s": wall_time,
                "executor": executor.describe(),
                "tasks": len(tasks),
                "tasks_resumed_from_store": skipped,
            },
        )
    path = write_certificate(certificate, out_dir / CERTIFICATE_NAME)
    return CampaignOutcome(
        certificate, path, out_dir / "campaign.sqlite", len(tasks), skipped, wall_time
    )


def certificate_without_timing(certificate: dict) -> dict:
    """The certificate minus every timing field (what two equivalent runs share)."""
    stripped = json.loads(json.dumps(certificate))
    stripped.pop("timing", None)
    for entry in stripped.get("details", []):
        entry.pop("timing", None)
    for entry in stripped.get("oracles", {}).values():
        entry.pop("timing", None)
    return stripped


def iter_rows_by(rows: Iterable[ResultRow], *keys: str):
    """Group rows by the given attributes (rows sorted by the store already)."""
    groups: dict[tuple, list[ResultRow]] = {}
    for row in rows:
        groups.setdefault(tuple(getattr(row, k) for k in keys), []).append(row)
    return groups
