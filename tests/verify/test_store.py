"""The SQLite store (verify.store)."""

from __future__ import annotations

import json
import math
import sqlite3

import pytest

from verify.sets.definition import ConfigError
from verify.store import (
    APPLICATION_ID,
    SCHEMA_VERSION,
    STORE_NAME,
    CampaignStore,
    ResultRow,
    StoreError,
    config_differences,
)

CONFIG = {"seed": 0, "samples": 3, "oracles": ["a"], "oracle_options": {"s": {"a": {"n": 4}}}}


def row(index: int, oracle: str = "a", task: str = "s#0000", lb: float = -1.0, **kw) -> ResultRow:
    values = dict(
        parameter_set="s",
        state_index=index,
        oracle=oracle,
        task_id=task,
        state={"q": 0.1 * index, "dq": 0.0},
        stratum="corner",
        region=4,
        viable=True,
        repaired=False,
        margin=0.5,
        cf_lb=-1.0,
        cf_ub=1.0,
        lb=lb,
        ub=1.0,
        lb_outer=math.nan,
        ub_outer=math.nan,
        err_lb=abs(-1.0 - lb),
        err_ub=0.0,
        status="ok",
        solve_time=0.01,
    )
    values.update(kw)
    return ResultRow(**values)


def test_rows_round_trip_with_nan(tmp_path):
    with CampaignStore.open(tmp_path, CONFIG, resume=False) as store:
        rows = [row(0), row(1, lb=math.nan, status="infeasible", err_lb=math.nan)]
        store.write_tasks([("s#0000", "s", rows)])
        back = store.rows()
    assert back[0] == rows[0]
    assert math.isnan(back[1].lb) and math.isnan(back[1].lb_outer)
    assert back[1].status == "infeasible"


def test_no_duplicated_rows(tmp_path):
    with CampaignStore.open(tmp_path, CONFIG, resume=False) as store:
        store.write_tasks([("s#0000", "s", [row(0), row(1)])])
        store.write_tasks([("s#0000", "s", [row(0, lb=-0.5), row(1)])])  # task redone
        store.write_tasks([("s#0001", "s", [row(1, task="s#0001", lb=-0.25)])])  # same key
        assert store.count_rows() == 2
        assert {r.state_index: r.lb for r in store.rows()} == {0: -0.5, 1: -0.25}
        assert store.completed_tasks() == {"s#0000", "s#0001"}
    with pytest.raises(sqlite3.IntegrityError):
        connection = sqlite3.connect(tmp_path / STORE_NAME)
        fields = (getattr(row(0), c) for c in ResultRow.__dataclass_fields__)
        values = (*(json.dumps(v) if isinstance(v, dict) else v for v in fields), "digest")
        connection.execute(f"INSERT INTO results VALUES ({', '.join('?' * len(values))})", values)


def test_resume_checks_configuration(tmp_path):
    CampaignStore.open(tmp_path, CONFIG, resume=False).close()
    CampaignStore.open(tmp_path, CONFIG, resume=True).close()
    other = {**CONFIG, "seed": 1, "oracle_options": {"s": {"a": {"n": 8}}}}
    with pytest.raises(ConfigError) as error:
        CampaignStore.open(tmp_path, other, resume=True)
    message = str(error.value)
    assert "--resume" in message and "seed: stored 0, requested 1" in message
    assert "oracle_options.s.a.n: stored 4, requested 8" in message


def test_fresh_run_replaces_store(tmp_path):
    with CampaignStore.open(tmp_path, CONFIG, resume=False) as store:
        store.write_tasks([("s#0000", "s", [row(0)])])
    with CampaignStore.open(tmp_path, {**CONFIG, "seed": 5}, resume=False) as store:
        assert store.count_rows() == 0
        assert store.config()["seed"] == 5


def test_tolerances(tmp_path):
    with CampaignStore.open(tmp_path, CONFIG, resume=False) as store:
        store.write_tasks([], [("s", "a", 1e-6, "why"), ("s", "b", math.nan, "failed")])
        store.write_tasks([], [("s", "a", 2e-6, "why now")])
        tol = store.tolerances()
    assert tol[("s", "a")] == (2e-6, "why now")
    assert math.isnan(tol[("s", "b")][0])
    with CampaignStore.open(tmp_path, CONFIG, resume=True) as store:
        # a failed build elsewhere never erases a known tolerance; a known one replaces nan
        store.write_tasks([], [("s", "a", math.nan, "failed"), ("s", "b", 3e-6, "built")])
        tol = store.tolerances()
    assert tol[("s", "a")] == (2e-6, "why now") and tol[("s", "b")] == (3e-6, "built")


def test_config_differences():
    assert config_differences({"a": 1}, {"a": 1}) == []
    assert config_differences({"a": 1}, {"b": 1}) == [
        'a: stored 1, requested "<absent>"',
        'b: stored "<absent>", requested 1',
    ]


def test_schema_version_and_application_id(tmp_path):
    CampaignStore.open(tmp_path, CONFIG, resume=False).close()
    with sqlite3.connect(tmp_path / STORE_NAME) as connection:
        assert connection.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION
        assert connection.execute("PRAGMA application_id").fetchone()[0] == APPLICATION_ID
        meta = dict(connection.execute("SELECT key, value FROM meta"))
    assert meta["schema_version"] == str(SCHEMA_VERSION)


def test_a_store_of_the_fixed_state_columns_is_refused_naming_both_versions(tmp_path):
    """A store of schema 4 (the state as the columns q, dq, ddq_prev) is refused, the
    message naming the version found and the version this code reads."""
    CampaignStore.open(tmp_path, CONFIG, resume=False).close()
    with sqlite3.connect(tmp_path / STORE_NAME) as connection:
        connection.execute("PRAGMA user_version = 4")
    with pytest.raises(
        StoreError, match=f"store schema version 4, this code reads {SCHEMA_VERSION}"
    ):
        CampaignStore.open(tmp_path, CONFIG, resume=True)
    assert SCHEMA_VERSION == 5


def test_rows_keep_the_state_by_name(tmp_path):
    """A row's state is stored as its named values and read back exactly, whatever names
    the model's state has."""
    state = {"q": 0.1, "dq": -0.0, "ddq_prev": 1e-300}
    with CampaignStore.open(tmp_path, CONFIG, resume=False) as store:
        store.write_tasks([("s#0000", "s", [row(0, state=state)])])
        (back,) = store.rows("s")
    assert back.state == state and list(back.state) == ["q", "dq", "ddq_prev"]


def test_complete_tasks_needs_every_row(tmp_path):
    with CampaignStore.open(tmp_path, CONFIG, resume=False) as store:
        store.write_tasks(
            [("s#0000", "s", [row(0), row(1)]), ("s#0001", "s", [row(2, task="s#0001")])]
        )
        assert store.complete_tasks({"s#0000": 2, "s#0001": 1}) == ({"s#0000", "s#0001"}, [])
        # a configuration that expects more rows per task (another oracle) completes nothing
        assert store.complete_tasks({"s#0000": 4, "s#0001": 2}) == (set(), ["s#0000", "s#0001"])
        store.connection.execute("DELETE FROM results WHERE state_index = 1")
        assert store.complete_tasks({"s#0000": 2, "s#0001": 1}) == ({"s#0001"}, ["s#0000"])


def test_edited_rows_are_named(tmp_path):
    with CampaignStore.open(tmp_path, CONFIG, resume=False) as store:
        store.write_tasks([("s#0000", "s", [row(i) for i in range(8)])])
        store.connection.execute("UPDATE results SET ub = 2.0 WHERE state_index >= 1")
        store.connection.execute("UPDATE results SET solve_time = 9.0 WHERE state_index = 0")
        with pytest.raises(StoreError) as error:
            store.rows()
    assert str(error.value) == (
        f"{tmp_path / STORE_NAME}: 7 row(s) do not match their digest (edited outside the "
        "campaign): (s, state 1, a), (s, state 2, a), (s, state 3, a), (s, state 4, a), "
        "(s, state 5, a) and 2 more; rerun with --force"
    )


def test_store_digest_ignores_solve_times_only(tmp_path):
    digests = []
    for k, (time, lb) in enumerate([(0.01, -1.0), (5.0, -1.0), (0.01, -0.5)]):
        (tmp_path / str(k)).mkdir()
        with CampaignStore.open(tmp_path / str(k), CONFIG, resume=False) as store:
            store.write_tasks([("s#0000", "s", [row(0, lb=lb, solve_time=time), row(1)])])
            digests.append(store.digest())
    assert digests[0] == digests[1] != digests[2]
