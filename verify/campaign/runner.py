"""The campaign runner: sample states, run the tasks on an executor, store the rows, certify.

The data flow: parameter sets -> :mod:`verify.sampling.strata` -> states -> closed form and oracle
bounds (:mod:`verify.campaign.worker`) -> SQLite rows (:mod:`verify.store`) ->
``certificate.json`` (:mod:`verify.certificate`). Tasks run on an
:class:`~verify.executors.base.Executor` and their results are committed to the store in
batches; ``resume`` skips the tasks the store marks complete *and* holds every row of, and
redoes the others, so an interrupted run resumed gives the certificate of an uninterrupted one.
The output directory is locked for the whole run (:class:`verify.output.OutputLock`), and the
certificate is built from the stored oracle answers re-joined with the sampler's states and
the current closed form (:func:`verify.campaign.rows.rejoined_rows`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from verify import interrupt, signature
from verify.artifacts.certificate import Certificate
from verify.artifacts.registry import CERTIFICATE
from verify.campaign.config import CampaignConfig
from verify.campaign.progress import Progress
from verify.campaign.rows import ClosedForm, closed_form, rejoined_rows, result_rows
from verify.campaign.tasks import OracleFactory, make_tasks
from verify.campaign.worker import run_task
from verify.certificate.aggregate import build_certificate
from verify.certificate.provenance import provenance
from verify.executors.base import Executor, SerialExecutor
from verify.oracles import ORACLES
from verify.output import OutputLock, make_out_dir
from verify.sampling.budget import campaign_states
from verify.sampling.strata import StateSample
from verify.sets.definition import ConfigError, ParameterSet
from verify.store import STORE_NAME, CampaignStore, ResultRow, StoreError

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


def certificate_from_store(
    store: CampaignStore,
    parameter_sets: Sequence[ParameterSet],
    samples: dict[str, StateSample],
    closed: dict[str, ClosedForm],
    timing: dict | None = None,
) -> Certificate:
    """The certificate of ``store``: its oracle answers (digests checked) re-joined with the
    sampler's states and the current closed form, its tolerances, and its provenance."""
    config = store.config()
    if config is None:
        raise StoreError(f"{store.path}: the store has no campaign configuration")
    return build_certificate(
        config,
        parameter_sets,
        rejoined_rows(store.rows(), samples, closed, store.path, store.tolerances()),
        store.tolerances(),
        {p.name: samples[p.name].counts() for p in parameter_sets},
        timing=timing,
        provenance=provenance(store.digest()),
    )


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
    key: bytes | None = None,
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
        key: Sign the store at every commit and the certificate with this key
            (:mod:`verify.signature`); a resumed store must carry a valid signature.

    Raises:
        ConfigError: bad configuration, unknown oracle, or a resumed store that differs.
        verify.store.StoreError: the store is not a campaign store, is corrupted or was
            edited (a subclass of ``ConfigError``).
        verify.output.OutputError: ``out_dir`` cannot be created, or another run holds its
            lock (a subclass of ``ConfigError``).
    """
    log = log or (lambda _message: None)
    start = time.perf_counter()
    _check_oracle_names(config, oracle_factory)
    out_dir = Path(out_dir)
    sets = config.parameter_sets
    samples = {p.name: campaign_states(p, config.samples, config.seed) for p in sets}
    closed = {name: closed_form(sample) for name, sample in samples.items()}
    tasks = make_tasks(config, samples, oracle_factory)
    executor = executor or SerialExecutor()
    expected = {t.task_id: len(t.indices) * len(t.oracles) for t in tasks}
    interrupt.check()  # a signal swallowed while compiling: stop before anything is written
    with (
        OutputLock(make_out_dir(out_dir), "certify", log),
        CampaignStore.open(out_dir, config.as_dict(), resume=resume) as store,
    ):
        if not resume:  # the previous campaign's certificate and signature go with its store
            signature.remove(out_dir)
            (out_dir / CERTIFICATE.file).unlink(missing_ok=True)
        elif key is not None:
            verdict = signature.check(out_dir, key, store.digest(), finished=False)
            if not verdict.ok:
                raise StoreError(
                    f"{store.path}: {verdict.line}; refusing to resume a store the key does "
                    "not vouch for (rerun with --force to start afresh)"
                )
        done, broken = store.complete_tasks(expected)
        if broken:
            log(f"resume: {len(broken)} task(s) marked done lack rows, redoing them: {broken[:5]}")
        store.check_digests(done)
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
                if key is not None:
                    signature.sign(out_dir, key, store.digest())
            last_commit = time.monotonic()

        try:
            interrupt.check()  # a signal swallowed while compiling the closed form
            for result in executor.map(run_task, pending):
                interrupt.check()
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
                bar.update(len({r.state_index for r in rows}), result.parameter_set)
                if time.monotonic() - last_commit >= commit_seconds:
                    flush()
        finally:
            # Interrupted or not, what has finished is kept: --resume picks it up.
            flush()
            bar.close()
        wall_time = time.perf_counter() - start
        certificate = certificate_from_store(
            store,
            config.parameter_sets,
            samples,
            closed,
            timing={
                "wall_time_s": wall_time,
                "executor": executor.describe(),
                "tasks": len(tasks),
                "tasks_resumed_from_store": skipped,
            },
        )
        path = certificate.write(out_dir)
        if key is not None:
            signature.sign(out_dir, key, store.digest(), path)
    return CampaignOutcome(certificate, path, out_dir / STORE_NAME, len(tasks), skipped, wall_time)
