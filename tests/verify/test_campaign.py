"""The campaign runner (verify.campaign, verify.executors), with test-double oracles.

The doubles return the closed form itself (or fail on purpose): they test the machinery
(partition, store, resume, failure accounting), not the mathematics; the real oracles are
exercised at the end when the registry provides them.
"""

from __future__ import annotations

import math
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tests.verify.conftest import double_factory
from verify.campaign import (
    CampaignConfig,
    make_tasks,
    run_campaign,
    run_task,
)
from verify.executors import ExecutorError, LocalExecutor, SerialExecutor, make_executor
from verify.sampling.strata import sample_states
from verify.sets.config_file import violating_parameter_set
from verify.sets.definition import ParameterSet
from verify.store import STORE_NAME, CampaignStore

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
FIG3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)
SMALL = ParameterSet("small", -1.0, 1.0, 3.0, 10.0, 0.05)


def config(**kw) -> CampaignConfig:
    base = dict(parameter_sets=(FIG3, SMALL), samples=30, oracles=("double", "other"), chunk_size=7)
    base.update(kw)
    return CampaignConfig(**base)


def run(tmp_path, cfg=None, **kw):
    kw.setdefault("oracle_factory", double_factory)
    kw.setdefault("progress", False)
    return run_campaign(cfg or config(), tmp_path, **kw)


def test_partition_is_deterministic_and_complete():
    cfg = config()
    samples = {p.name: sample_states(p, cfg.samples, cfg.seed) for p in cfg.parameter_sets}
    tasks = make_tasks(cfg, samples)
    assert [t.task_id for t in tasks] == [t.task_id for t in make_tasks(cfg, samples)]
    for params in cfg.parameter_sets:
        mine = [t for t in tasks if t.params == params]
        assert sorted(i for t in mine for i in t.indices) == list(range(cfg.samples))
        assert all(len(t.indices) <= 7 for t in mine)
    assert len({t.task_id for t in tasks}) == len(tasks) == 2 * math.ceil(30 / 7)


def test_horizon_option():
    cfg = config(oracles=("ipopt", "dense"))
    bad = violating_parameter_set()
    assert cfg.options_for(FIG3, "ipopt") == {"n_steps": FIG3.stopping_steps}
    assert cfg.options_for(bad, "ipopt") == {"n_steps": 4 * bad.stopping_steps}
    assert cfg.options_for(FIG3, "dense") == {}
    assert cfg.as_dict()["oracle_options"]["fig3"]["ipopt"] == {"n_steps": FIG3.stopping_steps}


def test_campaign_with_exact_double_is_certified(tmp_path):
    outcome = run(tmp_path)
    cert = outcome.certificate.to_json()
    assert cert["certified"] is True
    assert (tmp_path / "certificate.json").is_file() and (tmp_path / STORE_NAME).is_file()
    with CampaignStore(tmp_path / STORE_NAME) as store:
        assert store.count_rows() == 2 * 30 * 2
    for name in ("double", "other"):
        o = cert["oracles"][name]
        assert o["n_states"] == 60 and o["failures"] == 0 and o["max_abs_err_ub"] == 0.0
        assert o["agreed_infeasible"] > 0  # the "outside" stratum
    assert sum(cert["regions"].values()) == 60
    assert [p["name"] for p in cert["parameter_sets"]] == ["fig3", "small"]
    assert all(p["exact"] is True for p in cert["parameter_sets"])


def test_solver_failures_are_counted_not_dropped(tmp_path):
    cfg = config(oracles=("double", "flaky", "raising", "broken"))
    cert = run(tmp_path, cfg).certificate.to_json()
    at_limit = cert["regions"]["velocity_limit"]
    assert at_limit > 0
    assert cert["oracles"]["double"]["passed"] is True
    flaky = cert["oracles"]["flaky"]
    assert flaky["n_states"] == 60 and flaky["failures"] == at_limit and not flaky["passed"]
    raising = cert["oracles"]["raising"]
    assert raising["failures"] == 2  # the exact corner (q_max, 0) of each set
    broken = cert["oracles"]["broken"]
    assert broken["failures"] == 60 and broken["tolerance"] is None
    assert cert["certified"] is False
    detail = next(d for d in cert["details"] if d["oracle"] == "raising")
    assert detail["first_failure"]["status"].startswith("error: solve raised ZeroDivisionError")
    with CampaignStore(tmp_path / STORE_NAME) as store:
        assert store.count_rows() == 2 * 30 * 4


def test_out_of_tolerance_fails(tmp_path):
    cert = run(tmp_path, config(oracles=("biased",))).certificate.to_json()
    o = cert["oracles"]["biased"]
    assert o["failures"] == 0 and o["out_of_tolerance"] == o["n_compared"] > 0
    assert o["max_abs_err_ub"] == pytest.approx(1e-3)
    assert cert["certified"] is False


class Killed(Exception):
    pass


class DyingExecutor(SerialExecutor):
    """Runs ``after`` tasks, then dies as a killed run would."""

    def __init__(self, after: int) -> None:
        self.after = after

    def map(self, fn, tasks):
        for k, task in enumerate(tasks):
            if k == self.after:
                raise Killed
            yield fn(task)


def test_resume_after_interrupt_equals_uninterrupted_run(tmp_path):
    cfg = config()
    full = run(tmp_path / "full", cfg).certificate
    with pytest.raises(Killed):
        run(tmp_path / "killed", cfg, executor=DyingExecutor(3), commit_seconds=0.0)
    store_path = tmp_path / "killed" / STORE_NAME
    with CampaignStore(store_path) as store:
        assert len(store.completed_tasks()) == 3
        assert store.count_rows() == 3 * 7 * 2
    # A task half written by some earlier run (rows but no completion mark) is redone.
    with sqlite3.connect(store_path) as connection:
        connection.execute("UPDATE results SET lb = 99.0 WHERE task_id = 'fig3#0002'")
        connection.execute("DELETE FROM tasks WHERE task_id = 'fig3#0002'")
    resumed = run(tmp_path / "killed", cfg, resume=True)
    assert resumed.tasks_skipped == 2
    with CampaignStore(store_path) as store:
        assert store.count_rows() == 2 * 30 * 2
        assert all(r.lb != 99.0 for r in store.rows())
    assert resumed.certificate.without_timing() == full.without_timing()
    assert resumed.certificate.timing["tasks_resumed_from_store"] == 2


def test_resume_refuses_other_configuration(tmp_path):
    run(tmp_path, config())
    from verify.sets.definition import ConfigError

    with pytest.raises(ConfigError, match="seed: stored 0, requested 1"):
        run(tmp_path, config(seed=1), resume=True)


def test_killed_subprocess_resumes(tmp_path):
    """SIGKILL a real run mid-way (whatever it had not committed is lost), then resume."""
    out = tmp_path / "run"
    script = textwrap.dedent(
        f"""
        import importlib.util, sys
        spec = importlib.util.spec_from_file_location("doubles", {__file__!r})
        doubles = importlib.util.module_from_spec(spec)
        sys.modules["doubles"] = doubles
        spec.loader.exec_module(doubles)
        from verify.campaign import CampaignConfig, run_campaign
        from verify.sets.definition import ParameterSet
        cfg = CampaignConfig(
            parameter_sets=(ParameterSet(**{FIG3.to_dict()!r}),),
            samples=40, oracles=("slow",), chunk_size=2)
        run_campaign(cfg, {str(out)!r}, oracle_factory=doubles.double_factory, progress=False,
                     commit_seconds=0.0)
        """
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, env=env)
    store_path = out / STORE_NAME
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline:
            time.sleep(0.05)
            if process.poll() is not None:
                break
            try:
                # read-only: polling must never create the file the run is about to create
                with sqlite3.connect(f"file:{store_path}?mode=ro", uri=True) as connection:
                    done = connection.execute("SELECT COUNT(*) FROM tasks").fetchone()[0]
            except sqlite3.Error:
                continue
            if done >= 4:
                break
        process.send_signal(signal.SIGKILL)
    finally:
        process.wait()
    assert process.returncode == -signal.SIGKILL, "the run finished before it was killed"
    cfg = CampaignConfig(parameter_sets=(FIG3,), samples=40, oracles=("slow",), chunk_size=2)
    resumed = run(out, cfg, resume=True)
    assert 4 <= resumed.tasks_skipped < resumed.tasks_total
    full = run(tmp_path / "full", cfg)
    assert resumed.certificate.without_timing() == full.certificate.without_timing()
    with CampaignStore(store_path) as store:
        assert store.count_rows() == 40


def test_local_process_pool_matches_serial(tmp_path):
    cfg = config(samples=12, chunk_size=3)
    serial = run(tmp_path / "serial", cfg).certificate
    with LocalExecutor(2, mp_context="fork") as executor:
        pooled = run(tmp_path / "pool", cfg, executor=executor).certificate
    assert pooled.without_timing() == serial.without_timing()
    assert pooled.timing["executor"].startswith("local (2 worker")


def test_run_task_builds_each_oracle_once_per_worker():
    cfg = config(samples=14, oracles=("double",), chunk_size=7)
    samples = {p.name: sample_states(p, cfg.samples) for p in cfg.parameter_sets}
    tasks = [t for t in make_tasks(cfg, samples, double_factory) if t.params == FIG3]
    results = [run_task(t) for t in tasks]
    assert len(results) == 2
    assert all(len(r.solves) == 7 for r in results)
    assert (
        results[0].tolerances == results[1].tolerances == (("double", 1e-9, "test double (exact)"),)
    )


def test_executor_choices():
    assert isinstance(make_executor("local", 1), SerialExecutor)
    assert isinstance(make_executor("local", 2), LocalExecutor)
    with pytest.raises(ExecutorError, match="only meaningful with --executor dask"):
        make_executor("local", 2, "tcp://x")
    with pytest.raises(ExecutorError, match=">= 1"):
        make_executor("local", 0)


# -- the real oracles --------------------------------------------------------------------


def test_real_oracles_set_outside_11_is_not_exact(tmp_path):
    bad = violating_parameter_set()
    cfg = CampaignConfig(parameter_sets=(bad,), samples=14, oracles=("socp", "dense"))
    cert = run_campaign(cfg, tmp_path, progress=False).certificate.to_json()
    entry = cert["parameter_sets"][0]
    assert entry["condition_11"] is False
    assert entry["exact"] is False
    measured = entry["outside_11"]
    assert measured["no_horizon_can_save"] > 0 or (measured["ub_excess"] or 0) > 0
    assert entry["oracle_options"]["socp"]["n_steps"] == 4 * bad.stopping_steps
    # the dense-time oracle solves (12), which the closed form solves exactly even here
    dense = next(d for d in cert["details"] if d["oracle"] == "dense")
    assert dense["out_of_tolerance"] == 0


def test_real_oracles_certify_a_small_campaign(tmp_path):
    cfg = CampaignConfig(parameter_sets=(FIG3,), samples=14)
    cert = run_campaign(cfg, tmp_path, progress=False).certificate.to_json()
    assert cert["certified"] is True, [
        (d["oracle"], d["failures"], d["out_of_tolerance"], d["first_failure"])
        for d in cert["details"]
    ]
    for name in ("ipopt", "socp", "dense"):
        assert cert["oracles"][name]["n_states"] == 14


def test_real_oracles_resume_equals_uninterrupted(tmp_path):
    cfg = CampaignConfig(parameter_sets=(FIG3,), samples=12, chunk_size=3)
    full = run_campaign(cfg, tmp_path / "full", progress=False).certificate
    with pytest.raises(Killed):
        run_campaign(cfg, tmp_path / "cut", executor=DyingExecutor(2), progress=False)
    resumed = run_campaign(cfg, tmp_path / "cut", resume=True, progress=False)
    assert resumed.tasks_skipped == 2
    assert resumed.certificate.without_timing() == full.without_timing()
