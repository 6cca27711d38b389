"""The SQLite store of a campaign: ``DIR/campaign.sqlite`` (stdlib :mod:`sqlite3`).

Tables:

* ``meta(key, value)``: the campaign configuration as JSON under ``config`` (seed, samples,
  parameter sets, oracles and their options, sampler version); ``--resume`` refuses a store
  whose configuration differs.
* ``results``: one row per (parameter set, state index, oracle) -- the primary key, so no
  row is ever duplicated -- with the state, its stratum and Fig. 3 region, the closed-form
  bounds, the oracle's inner and outer bounds, the errors, the status and the solve time.
* ``tasks``: the tasks whose rows are all written (a task's rows and its ``tasks`` row are
  committed in the same transaction, so a killed run never leaves a task half recorded).
* ``tolerances``: the tolerance (value and justification) of each oracle on each set.

Rows are written with ``INSERT OR REPLACE`` in transactions that group several tasks
(:meth:`CampaignStore.write_tasks`), so redoing a task replaces its rows.
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections.abc import Iterable
from dataclasses import dataclass, fields
from pathlib import Path

from verify.parameters import ConfigError

STORE_NAME = "campaign.sqlite"

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    key TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS results (
    parameter_set TEXT NOT NULL,
    state_index INTEGER NOT NULL,
    oracle TEXT NOT NULL,
    task_id TEXT NOT NULL,
    q REAL NOT NULL,
    dq REAL NOT NULL,
    stratum TEXT NOT NULL,
    region INTEGER NOT NULL,
    viable INTEGER NOT NULL,
    repaired INTEGER NOT NULL,
    margin REAL NOT NULL,
    cf_lb REAL NOT NULL,
    cf_ub REAL NOT NULL,
    lb REAL,
    ub REAL,
    lb_outer REAL,
    ub_outer REAL,
    err_lb REAL,
    err_ub REAL,
    status TEXT NOT NULL,
    solve_time REAL NOT NULL,
    PRIMARY KEY (parameter_set, state_index, oracle)
);
CREATE TABLE IF NOT EXISTS tasks (
    task_id TEXT PRIMARY KEY,
    parameter_set TEXT NOT NULL,
    n_rows INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS tolerances (
    parameter_set TEXT NOT NULL,
    oracle TEXT NOT NULL,
    value REAL,
    justification TEXT NOT NULL,
    PRIMARY KEY (parameter_set, oracle)
);
"""


@dataclass(frozen=True)
class ResultRow:
    """One (state, oracle) row of the ``results`` table.

    ``lb, ub`` are the oracle's inner (or only) bounds, ``lb_outer, ub_outer`` its outer ones
    (``nan`` when it has none); ``err_lb = |cf_lb - lb|`` and ``err_ub = |cf_ub - ub|`` are
    ``nan`` unless the oracle solved (status ``ok``). ``nan`` is stored as SQL ``NULL``.
    ``viable`` is :func:`core.is_viable`, ``repaired`` whether Algorithm 3's empty-interval
    policy fired, ``margin`` the signed distance to the boundary of ``Vc``
    (:func:`verify.campaign.rows.viability_margin`).
    """

    parameter_set: str
    state_index: int
    oracle: str
    task_id: str
    q: float
    dq: float
    stratum: str
    region: int
    viable: bool
    repaired: bool
    margin: float
    cf_lb: float
    cf_ub: float
    lb: float
    ub: float
    lb_outer: float
    ub_outer: float
    err_lb: float
    err_ub: float
    status: str
    solve_time: float


COLUMNS = tuple(f.name for f in fields(ResultRow))
_NULLABLE = ("lb", "ub", "lb_outer", "ub_outer", "err_lb", "err_ub")


def _to_sql(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else value
    if isinstance(value, bool):
        return int(value)
    return value


def _from_sql(row: sqlite3.Row) -> ResultRow:
    values = dict(zip(COLUMNS, row, strict=True))
    for name in _NULLABLE:
        if values[name] is None:
            values[name] = math.nan
    values["viable"] = bool(values["viable"])
    values["repaired"] = bool(values["repaired"])
    return ResultRow(**values)


def config_differences(stored: dict, wanted: dict, prefix: str = "") -> list[str]:
    """Human-readable list of the keys whose values differ between two configurations."""
    out = []
    for key in sorted(set(stored) | set(wanted)):
        a, b = stored.get(key, "<absent>"), wanted.get(key, "<absent>")
        if isinstance(a, dict) and isinstance(b, dict):
            out.extend(config_differences(a, b, f"{prefix}{key}."))
        elif a != b:
            show = lambda v: json.dumps(v) if len(json.dumps(v)) <= 80 else "<...>"  # noqa: E731
            out.append(f"{prefix}{key}: stored {show(a)}, requested {show(b)}")
    return out


class CampaignStore:
    """``DIR/campaign.sqlite``: create it, check its configuration, write and read rows."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.connection = sqlite3.connect(self.path)
        self.connection.executescript(SCHEMA)
        self.connection.commit()

    @classmethod
    def open(cls, directory: str | Path, config: dict, *, resume: bool) -> CampaignStore:
        """Open ``directory/campaign.sqlite`` for a campaign with ``config``.

        Without ``resume`` an existing store is replaced. With ``resume`` an existing store
        must hold the same configuration, else :class:`ConfigError` lists the differences.
        """
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / STORE_NAME
        if not resume:
            for suffix in ("", "-journal", "-wal", "-shm"):
                Path(f"{path}{suffix}").unlink(missing_ok=True)
        store = cls(path)
        stored = store.config()
        if stored is None:
            store.set_config(config)
        elif stored != config:
            store.close()
            differences = "; ".join(config_differences(stored, config))
            raise ConfigError(
                f"{path}: --resume with a different campaign configuration ({differences}); "
                "rerun without --resume to start over, or with the original options"
            )
        return store

    def close(self) -> None:
        self.connection.close()

    def __enter__(self) -> CampaignStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- configuration -------------------------------------------------------------------

    def config(self) -> dict | None:
        row = self.connection.execute("SELECT value FROM meta WHERE key = 'config'").fetchone()
        return None if row is None else json.loads(row[0])

    def set_config(self, config: dict) -> None:
        with self.connection:
            self.connection.execute(
                "INSERT OR REPLACE INTO meta (key, value) VALUES ('config', ?)",
                (json.dumps(config, sort_keys=True),),
            )

    # -- writing -------------------------------------------------------------------------

    def write_tasks(
        self,
        tasks: Iterable[tuple[str, str, list[ResultRow]]],
        tolerances: Iterable[tuple[str, str, float, str]] = (),
    ) -> None:
        """Write the rows of several finished tasks and mark them done, in one transaction.

        ``tasks`` yields ``(task_id, parameter_set, rows)``. Rows replace any earlier row with
        the same key (a task redone after a kill), so the table never holds duplicates.
        ``tolerances`` (see :meth:`write_tolerances`) go in the same transaction, so a task
        marked done always has the tolerances of its oracles.
        """
        placeholders = ", ".join("?" * len(COLUMNS))
        insert = f"INSERT OR REPLACE INTO results ({', '.join(COLUMNS)}) VALUES ({placeholders})"
        with self.connection:
            self._write_tolerances(tolerances)
            for task_id, parameter_set, rows in tasks:
                self.connection.execute("DELETE FROM results WHERE task_id = ?", (task_id,))
                self.connection.executemany(
                    insert, [tuple(_to_sql(getattr(r, c)) for c in COLUMNS) for r in rows]
                )
                self.connection.execute(
                    "INSERT OR REPLACE INTO tasks (task_id, parameter_set, n_rows) "
                    "VALUES (?, ?, ?)",
                    (task_id, parameter_set, len(rows)),
                )

    def write_tolerances(self, entries: Iterable[tuple[str, str, float, str]]) -> None:
        """``(parameter_set, oracle, value, justification)``; ``nan`` if the oracle failed.

        A known (finite) tolerance is never replaced by ``nan`` (one worker failing to build
        an oracle that another built), so the outcome does not depend on task order.
        """
        with self.connection:
            self._write_tolerances(entries)

    def _write_tolerances(self, entries) -> None:
        self.connection.executemany(
            "INSERT INTO tolerances (parameter_set, oracle, value, justification) "
            "VALUES (?, ?, ?, ?) ON CONFLICT (parameter_set, oracle) DO UPDATE SET "
            "value = excluded.value, justification = excluded.justification "
            "WHERE excluded.value IS NOT NULL OR tolerances.value IS NULL",
            [(s, o, _to_sql(float(v)), j) for s, o, v, j in entries],
        )

    # -- reading -------------------------------------------------------------------------

    def completed_tasks(self) -> set[str]:
        return {row[0] for row in self.connection.execute("SELECT task_id FROM tasks")}

    def rows(self, parameter_set: str | None = None) -> list[ResultRow]:
        """Result rows ordered by (parameter set, state index, oracle)."""
        query = f"SELECT {', '.join(COLUMNS)} FROM results"
        args: tuple = ()
        if parameter_set is not None:
            query += " WHERE parameter_set = ?"
            args = (parameter_set,)
        query += " ORDER BY parameter_set, state_index, oracle"
        return [_from_sql(row) for row in self.connection.execute(query, args)]

    def tolerances(self) -> dict[tuple[str, str], tuple[float, str]]:
        out = {}
        for s, o, v, j in self.connection.execute(
            "SELECT parameter_set, oracle, value, justification FROM tolerances"
        ):
            out[(s, o)] = (math.nan if v is None else v, j)
        return out

    def count_rows(self) -> int:
        return self.connection.execute("SELECT COUNT(*) FROM results").fetchone()[0]
