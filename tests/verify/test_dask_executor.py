"""verify.executors.dask_cluster on real ``distributed.LocalCluster`` s (2 workers x 1 thread).

The functions and test-double oracles below run on the dask workers, which import this
module by reference as ``tests.verify.test_dask_executor``. LocalCluster workers are
spawned with the client's ``sys.path``, which the fixture makes include the repository root
(``tests`` is a namespace package there); ``dask scheduler`` and ``dask worker`` processes
get it through ``PYTHONPATH`` (the scheduler unpickles the tasks too). By reference matters:
the campaign caches oracles per worker process under a key that includes the factory
function, so a factory pickled by value would be a new object in every task and defeat the
cache.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import threading
import time
import warnings
from collections import Counter
from pathlib import Path

import distributed
import pytest

from tests.verify.conftest import DoubleOracle
from verify import executors
from verify.artifacts.certificate import Certificate
from verify.campaign import (
    CampaignConfig,
    make_tasks,
    run_campaign,
    worker,
)
from verify.executors import ExecutorError, SerialExecutor, dask_cluster
from verify.executors.dask_cluster import DaskExecutor
from verify.sampling.strata import sample_states
from verify.sets.definition import ParameterSet
from verify.store import STORE_NAME, CampaignStore

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
FIG3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)
SMALL = ParameterSet("small", -1.0, 1.0, 3.0, 10.0, 0.05)

# -- what runs on the workers ------------------------------------------------------------

#: Oracle builds in this process, by (parameter set, oracle name).
BUILDS: Counter = Counter()
#: Seconds each double oracle sleeps per state.
DELAYS = {"double": 0.0, "slow": 0.02}


def double_factory(name, params, **options):
    """The shared double (:mod:`tests.verify.conftest`), counting builds per process."""
    BUILDS[(params.name, name)] += 1
    return DoubleOracle(params, delay=DELAYS[name])


def worker_builds() -> dict:
    return dict(BUILDS)


def reset_worker_caches() -> None:
    BUILDS.clear()
    worker.clear_oracle_cache()


def echo(task):
    time.sleep(0.02)
    return task, os.getpid()


def slow_echo(task):
    time.sleep(0.1)
    return task, os.getpid()


def explode(task):
    raise ValueError(f"task {task} exploded")


_ACTIVE = {"now": 0, "max": 0}
_ACTIVE_LOCK = threading.Lock()


def count_concurrency(task):
    with _ACTIVE_LOCK:
        _ACTIVE["now"] += 1
        _ACTIVE["max"] = max(_ACTIVE["max"], _ACTIVE["now"])
    time.sleep(0.01)
    with _ACTIVE_LOCK:
        _ACTIVE["now"] -= 1
    return task


# -- fixtures ----------------------------------------------------------------------------


def local_cluster(**kw):
    options = dict(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    )
    options.update(kw)
    return distributed.LocalCluster(**options)


@pytest.fixture(scope="module")
def client():
    added = str(ROOT) not in sys.path
    if added:
        sys.path.insert(0, str(ROOT))
    try:
        with local_cluster() as cluster, distributed.Client(cluster, set_as_default=False) as c:
            c.wait_for_workers(2, timeout=60)
            yield c
    finally:
        if added:
            sys.path.remove(str(ROOT))


@pytest.fixture
def two_workers(client):
    """The module's client with both workers up (a test may have killed one)."""
    client.wait_for_workers(2, timeout=60)
    return client


def config(**kw) -> CampaignConfig:
    base = dict(parameter_sets=(FIG3, SMALL), samples=24, oracles=("slow",), chunk_size=4)
    base.update(kw)
    return CampaignConfig(**base)


@pytest.fixture(scope="module")
def serial_reference(tmp_path_factory):
    """The campaign of :func:`config` in this process: what every cluster run must equal."""
    out = tmp_path_factory.mktemp("serial")
    outcome = run_campaign(config(), out, oracle_factory=double_factory, progress=False)
    with CampaignStore(out / STORE_NAME) as store:
        rows = store.rows()
    return outcome.certificate.without_timing(), rows


def store_rows(directory):
    with CampaignStore(Path(directory) / STORE_NAME) as store:
        return store.rows(), store.completed_tasks()


# -- the executor itself -----------------------------------------------------------------


def test_map_yields_every_task_once_unchanged(two_workers):
    cfg = config()
    samples = {p.name: sample_states(p, cfg.samples, cfg.seed) for p in cfg.parameter_sets}
    tasks = make_tasks(cfg, samples, double_factory)
    executor = DaskExecutor(client=two_workers)
    results = list(executor.map(echo, tasks))
    assert len(results) == len(tasks)
    by_id = {task.task_id: task for task, _pid in results}
    assert len(by_id) == len(tasks)
    assert all(by_id[t.task_id] == t for t in tasks)  # contents survive the round trip
    assert len({pid for _task, pid in results}) == 2  # both workers took part
    assert executor.describe().startswith("dask (tcp://") and "2 workers" in executor.describe()
    # Plain objects, equal tasks and a second map over the same tasks: keys never collide.
    assert sorted(r for r, _ in executor.map(echo, [3, 1, 1, 2])) == [1, 1, 2, 3]
    assert sorted(r for r, _ in executor.map(echo, [3, 1, 1, 2])) == [1, 1, 2, 3]
    assert list(executor.map(echo, [])) == []


def test_an_exception_in_the_task_function_propagates(two_workers):
    executor = DaskExecutor(client=two_workers)
    with pytest.raises(ValueError, match="task 2 exploded"):
        list(executor.map(explode, [2]))


def test_abandoned_map_cancels_what_is_left(two_workers):
    executor = DaskExecutor(client=two_workers)
    iterator = executor.map(slow_echo, list(range(12)))
    next(iterator)
    iterator.close()  # what the campaign's loop does when it is interrupted

    def task_keys(dask_scheduler):
        return [str(key) for key in dask_scheduler.tasks]

    deadline = time.monotonic() + 10
    while two_workers.run_on_scheduler(task_keys) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert two_workers.run_on_scheduler(task_keys) == []


def test_killed_worker_costs_no_result(two_workers):
    """SIGKILL a worker while it runs tasks: they are redone elsewhere, each yielded once."""
    executor = DaskExecutor(client=two_workers)
    pids = two_workers.run(os.getpid)
    tasks = list(range(16))
    iterator = executor.map(slow_echo, tasks)
    results = [next(iterator)]
    processing = {w: keys for w, keys in two_workers.processing().items() if keys}
    victim, lost_keys = next(iter(processing.items()))
    os.kill(pids[victim], signal.SIGKILL)
    results.extend(iterator)
    assert sorted(task for task, _pid in results) == tasks
    lost = {int(str(key).split("-")[2]) for key in lost_keys}
    redone = {task for task, pid in results if task in lost and pid != pids[victim]}
    assert redone, "no task of the killed worker was rescheduled"
    assert pids[victim] not in two_workers.run(os.getpid).values()


def test_threaded_worker_runs_one_task_at_a_time():
    """A worker with several threads shares the oracle cache: tasks are serialised."""
    _ACTIVE.update(now=0, max=0)
    with (
        local_cluster(n_workers=1, threads_per_worker=3, processes=False) as cluster,
        distributed.Client(cluster, set_as_default=False) as c,
    ):
        with pytest.warns(RuntimeWarning, match="more than one thread"):
            executor = DaskExecutor(client=c)
        assert sorted(executor.map(count_concurrency, list(range(12)))) == list(range(12))
    assert _ACTIVE["max"] == 1


def test_own_local_cluster_without_scheduler():
    with DaskExecutor(workers=1) as executor:
        assert executor.describe() == "dask (local cluster: 1 worker, 1 thread)"
        assert sorted(r for r, _ in executor.map(echo, [1, 2, 3])) == [1, 2, 3]
        cluster = executor._cluster
    assert executor._cluster is None and cluster.status.name == "closed"


def test_configuration_errors():
    with pytest.raises(ExecutorError, match="--workers is not used with --scheduler"):
        DaskExecutor("tcp://127.0.0.1:8786", 2)
    with pytest.raises(ExecutorError, match="cannot connect to the dask scheduler"):
        DaskExecutor("tcp://127.0.0.1:9", connect_timeout=0.5)
    with pytest.raises(ExecutorError, match=">= 1"):
        DaskExecutor(workers=0)


def test_no_worker_times_out():
    with (
        local_cluster(n_workers=0, processes=False) as cluster,
        distributed.Client(cluster, set_as_default=False) as c,
    ):
        executor = DaskExecutor(client=c, worker_timeout=0.5)
        with pytest.raises(ExecutorError, match="no dask worker joined"):
            list(executor.map(echo, [1]))


def test_lost_scheduler_raises_executor_error(tmp_path):
    """The README's commands (``dask scheduler``, ``dask worker``); then the scheduler dies."""
    dask = str(Path(sys.executable).with_name("dask"))
    scheduler_file = tmp_path / "scheduler.json"
    # Scheduler and worker unpickle the tasks: both must import this module (see docstring).
    path = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "PYTHONPATH": path}
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT, env=env)
    scheduler = subprocess.Popen(
        [
            dask,
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--dashboard-address",
            ":0",
            "--scheduler-file",
            str(scheduler_file),
        ],
        **quiet,
    )
    worker = None
    try:
        deadline = time.monotonic() + 30
        while not scheduler_file.is_file() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        worker = subprocess.Popen(
            [
                dask,
                "worker",
                address,
                "--nworkers",
                "1",
                "--nthreads",
                "1",
                "--dashboard-address",
                ":0",
            ],
            **quiet,
        )
        with DaskExecutor(address, worker_timeout=30) as executor:
            iterator = executor.map(slow_echo, list(range(20)))
            assert next(iterator)[0] in range(20)
            scheduler.kill()
            with pytest.raises(ExecutorError, match="lost the scheduler"):
                list(iterator)
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
        for process in (worker, scheduler):
            if process is not None:
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()


# -- through the campaign ----------------------------------------------------------------


def test_campaign_on_the_cluster_equals_a_local_run(tmp_path, two_workers, serial_reference):
    certificate, rows = serial_reference
    two_workers.run(reset_worker_caches)
    executor = DaskExecutor(client=two_workers)
    outcome = run_campaign(
        config(), tmp_path, executor=executor, oracle_factory=double_factory, progress=False
    )
    assert outcome.certificate.without_timing() == certificate
    assert outcome.certificate.timing["executor"].startswith("dask (tcp://")
    stored, done = store_rows(tmp_path)
    assert stored == rows and len(done) == outcome.tasks_total == 12
    # Oracles built once per worker process and parameter set, not per task or state.
    builds = two_workers.run(worker_builds)
    assert all(n == 1 for counts in builds.values() for n in counts.values()), builds
    built = Counter(key for counts in builds.values() for key in counts)
    assert set(built) == {("fig3", "slow"), ("small", "slow")}
    assert sum(built.values()) <= 2 * len(built) < outcome.tasks_total


class KillingDaskExecutor(DaskExecutor):
    """Kills one busy worker process (SIGKILL) after the first result arrives."""

    killed_pid = None

    def map(self, fn, tasks):
        for k, result in enumerate(super().map(fn, tasks)):
            if k == 0:
                pids = self.client.run(os.getpid)
                busy = [w for w, keys in self.client.processing().items() if keys]
                self.killed_pid = pids[busy[0]]
                os.kill(self.killed_pid, signal.SIGKILL)
            yield result


def test_campaign_survives_a_killed_worker(tmp_path, two_workers, serial_reference):
    certificate, rows = serial_reference
    executor = KillingDaskExecutor(client=two_workers)
    outcome = run_campaign(
        config(), tmp_path, executor=executor, oracle_factory=double_factory, progress=False
    )
    assert executor.killed_pid is not None
    assert outcome.certificate.without_timing() == certificate
    stored, done = store_rows(tmp_path)
    assert stored == rows and len(done) == 12  # every row, once (the key forbids more)


def test_resume_on_the_cluster_after_a_partial_local_run(tmp_path, two_workers, serial_reference):
    """A store begun locally is finished on the cluster: same store, same certificate."""

    class Interrupted(Exception):
        pass

    class StopAfter(SerialExecutor):
        def map(self, fn, tasks):
            for k, task in enumerate(tasks):
                if k == 5:
                    raise Interrupted
                yield fn(task)

    with pytest.raises(Interrupted):
        run_campaign(
            config(),
            tmp_path,
            executor=StopAfter(),
            oracle_factory=double_factory,
            progress=False,
            commit_seconds=0.0,
        )
    outcome = run_campaign(
        config(),
        tmp_path,
        executor=DaskExecutor(client=two_workers),
        oracle_factory=double_factory,
        progress=False,
        resume=True,
    )
    assert outcome.tasks_skipped == 5
    assert outcome.certificate.without_timing() == serial_reference[0]
    assert store_rows(tmp_path)[0] == serial_reference[1]


# -- the command line --------------------------------------------------------------------


@pytest.fixture
def quick_connect_timeout(monkeypatch):
    """``--executor dask`` as wired in :func:`verify.executors.make_executor`, quick to fail."""
    monkeypatch.setattr(dask_cluster, "CONNECT_TIMEOUT", 0.5)


def test_make_executor_gives_the_dask_executor(quick_connect_timeout):
    with pytest.raises(ExecutorError, match="cannot connect to the dask scheduler"):
        executors.make_executor("dask", scheduler="tcp://127.0.0.1:9")


def test_certify_cli_reports_an_unreachable_scheduler(tmp_path, capsys, quick_connect_timeout):
    from verify.cli import main

    argv = ["certify", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9"]
    code = main([*argv, "--out", str(tmp_path)])
    assert code == 2
    assert "cannot connect to the dask scheduler" in capsys.readouterr().err


def test_certify_cli_on_a_cluster_equals_a_local_run(tmp_path, two_workers, quick_connect_timeout):
    """``certify --executor dask --scheduler ADDR`` with the real oracles = a local run."""
    from verify.cli import main

    toml = tmp_path / "sets.toml"
    toml.write_text(
        "[[parameter_sets]]\n"
        'name = "fig3"\nq_min = -0.5\nq_max = 0.5\ndq_max = 2.0\nddq_max = 10.0\ndt = 0.1\n'
    )
    common = ["certify", "--config", str(toml), "--samples", "8", "--no-progress"]
    address = two_workers.scheduler.address
    local = main([*common, "--workers", "1", "--out", str(tmp_path / "local")])
    dask = main([*common, "--executor", "dask", "--scheduler", address, "--out", str(tmp_path)])
    assert dask == local  # the verdict is the oracles' business; equality is ours

    def certificate(directory):
        return Certificate.read(directory).without_timing()

    assert certificate(tmp_path) == certificate(tmp_path / "local")


def test_no_warning_on_single_threaded_workers(two_workers):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        DaskExecutor(client=two_workers)
