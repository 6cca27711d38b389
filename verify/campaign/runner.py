"""The campaign runner: sample states, run the tasks on an executor, store the rows, certify.

The data flow: parameter sets -> :mod:`verify.sampler` -> states -> closed form and oracle
bounds (:mod:`verify.campaign.worker`) -> SQLite rows (:mod:`verify.store`) ->
``certificate.json`` (:mod:`verify.certificate`). Tasks run on an
:class:`~verify.executors.base.Executor` and their results are committed to the store in
batches; ``resume`` skips the tasks the store marks complete and redoes the others, so an
interrupted run resumed gives the certificate of an uninterrupted one.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from verify.artifacts.certificate import Certificate
from verify.campaign.config import CampaignConfig
from verify.campaign.progress import Progress
from verify.campaign.rows import closed_form, result_rows
from verify.campaign.tasks import OracleFactory, make_tasks
from verify.campaign.worker import run_task
from verify.certificate.aggregate import build_certificate
from verify.executors.base import Executor, SerialExecutor
from verify.oracles import ORACLES
from verify.parameters import ConfigError
from verify.sampler import sample_states
from verify.store import STORE_NAME, CampaignStore, ResultRow

#: Commit to the store at least this often [s] (and at the end).
COMMIT_SECONDS = 2.0


@dataclass
class CampaignOutcome:
    """What :func:`run_campaign` returns: the certificate and where it was written."""

    certificate: Certificate
    certificate_path: Path
    store_path: Path
    tasks_total: int
    tasks_skipped: int
    wall_time: float


def _check_oracle_names(config: CampaignConfig, factory: OracleFactory | None) -> None:
    if factory is not None:
        return
    unknown = [o for o in config.oracles if o not in ORACLES]
    if unknown:
        raise ConfigError(f"unknown oracle(s) {unknown}; available: {list(ORACLES)}")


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
        bar = Progress(sum(len(t.indices) for t in pending), progress)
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
    path = certificate.write(out_dir)
    return CampaignOutcome(certificate, path, out_dir / STORE_NAME, len(tasks), skipped, wall_time)
