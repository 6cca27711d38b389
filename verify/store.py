"""The SQLite store of a campaign: ``DIR/campaign.sqlite`` (stdlib :mod:`sqlite3`).

Tables:

* ``meta(key, value)``: the campaign configuration as JSON under ``config`` (seed, samples,
  parameter sets, oracles and their options, sampler version) and the store's schema version
  under ``schema_version``; ``--resume`` refuses a store whose configuration differs, and a
  store without its configuration is never resumed.
* ``results``: one row per (parameter set, state index, oracle) -- the primary key, so no
  row is ever duplicated -- with the state (its values by name, a JSON object), its stratum
  and Fig. 3 region, the closed-form bounds, the oracle's inner and outer bounds, the errors,
  the status, the solve time and a SHA-256 ``digest`` of the row (every column but the solve
  time), checked whenever rows are read: a row edited outside the campaign is refused, naming it.
* ``tasks``: the tasks whose rows are all written (a task's rows and its ``tasks`` row are
  committed in the same transaction, so a killed run never leaves a task half recorded). A
  task marked done whose rows are missing is not complete (:meth:`CampaignStore.complete_tasks`).
* ``tolerances``: the tolerance (value and justification) of each oracle on each set.

The file carries ``PRAGMA application_id`` (:data:`APPLICATION_ID`, marking it as a campaign
store) and ``PRAGMA user_version`` (:data:`SCHEMA_VERSION`). Anything that is not such a
store -- a directory, a truncated, zeroed or garbage file, another SQLite database, an older
schema -- raises :class:`StoreError` naming the file. Rows are written with ``INSERT OR
REPLACE`` in transactions that group several tasks (:meth:`CampaignStore.write_tasks`), so
redoing a task replaces its rows.
"""

from __future__ import annotations

import hashlib
import json
import math
import sqlite3
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, fields
from pathlib import Path

from verify.artifacts import registry
from verify.sets.definition import ConfigError

STORE_NAME = registry.STORE.file
#: The files SQLite keeps beside the store (rollback journal, write-ahead log and its index).
STORE_SUFFIXES = ("-journal", "-wal", "-shm")
#: ``PRAGMA user_version`` of the current schema; raise it whenever a table changes.
SCHEMA_VERSION = 5
#: ``PRAGMA application_id`` of a campaign store (the bytes ``"VbCs"``).
APPLICATION_ID = int.from_bytes(b"VbCs", "big")
#: The first 16 bytes of every SQLite 3 database file.
SQLITE_HEADER = b"SQLite format 3\x00"
#: How many offending rows a :class:`StoreError` names before it abbreviates.
NAMED_ROWS = 5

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
    state TEXT NOT NULL,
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
    reexamined TEXT NOT NULL,
    digest TEXT NOT NULL,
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


class StoreError(ConfigError):
    """The store is unusable (not a campaign store, corrupted, edited); the message names it."""


@dataclass(frozen=True)
class ResultRow:
    """One (state, oracle) row of the ``results`` table.

    ``lb, ub`` are the oracle's inner (or only) bounds, ``lb_outer, ub_outer`` its outer ones
    (``nan`` when it has none); ``err_lb = |cf_lb - lb|`` and ``err_ub = |cf_ub - ub|`` are
    ``nan`` unless the oracle solved (status ``ok``). ``nan`` is stored as SQL ``NULL``.
    ``viable`` is :func:`verify.sets.viability.is_viable` (``Vc``, or the robust kernel of a robust
    set), ``repaired`` whether the closed form's empty-interval
    policy fired, ``margin`` the signed distance to the boundary of ``Vc``
    (:func:`verify.sets.viability.viability_margin`). ``state`` holds the state's values by
    name (the set's model's :attr:`~verify.models.base.BoundsModel.state_names`, in that
    order), stored as a JSON object; ``viable``, ``margin`` and the closed form are the
    model's (:meth:`~verify.models.base.BoundsModel.closed_form`). ``reexamined`` is the proof
    that settled an out-of-tolerance answer (:mod:`verify.campaign.reexamine`), ``""`` if none.
    """

    parameter_set: str
    state_index: int
    oracle: str
    task_id: str
    state: dict[str, float]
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
    #: How an out-of-tolerance answer was re-examined and settled (``""``: it was not),
    #: :mod:`verify.campaign.reexamine`.
    reexamined: str = ""


COLUMNS = tuple(f.name for f in fields(ResultRow))
_NULLABLE = ("lb", "ub", "lb_outer", "ub_outer", "err_lb", "err_ub")
#: The columns a row's digest covers: all but the solve time, which no two runs share.
DIGEST_COLUMNS = tuple(c for c in COLUMNS if c != "solve_time")
_DIGESTED = tuple(COLUMNS.index(c) for c in DIGEST_COLUMNS)


def _to_sql(value):
    if isinstance(value, dict):  # the state's named values
        return json.dumps(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else value
    if isinstance(value, bool):
        return int(value)
    return value


def _canonical(value):
    # As SQLite returns a REAL: ints widened, -0.0 read back as 0.0.
    if isinstance(value, float):
        return value + 0.0
    return value


def row_digest(values: tuple) -> str:
    """SHA-256 of a row's SQL values (in :data:`COLUMNS` order, solve time excluded).

    Floats are written with ``repr`` (shortest round-trip form) after the conversions SQLite
    applies to a REAL (``-0.0`` becomes ``0.0``), so a row read back gives the digest it was
    written with.
    """
    digested = [_canonical(values[i]) for i in _DIGESTED]
    return hashlib.sha256(json.dumps(digested).encode()).hexdigest()


def _from_sql(values: tuple) -> ResultRow:
    data = dict(zip(COLUMNS, values, strict=True))
    for name in _NULLABLE:
        if data[name] is None:
            data[name] = math.nan
    data["state"] = json.loads(data["state"])
    data["viable"] = bool(data["viable"])
    data["repaired"] = bool(data["repaired"])
    return ResultRow(**data)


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


def _name_rows(keys: list[tuple[str, int, str]]) -> str:
    named = ", ".join(f"({s}, state {i}, {o})" for s, i, o in keys[:NAMED_ROWS])
    more = f" and {len(keys) - NAMED_ROWS} more" if len(keys) > NAMED_ROWS else ""
    return named + more


def check_store_file(path: Path) -> None:
    """Refuse what cannot be a campaign store before SQLite opens it (and maybe writes it)."""
    if path.is_symlink():  # SQLite would write through it
        raise StoreError(
            f"{path}: a symlink, not a store of its own; remove it or choose another --out"
        )
    if not path.exists():
        return
    if not path.is_file():
        raise StoreError(f"{path}: not a regular file; remove it or choose another --out")
    try:
        with path.open("rb") as file:
            header = file.read(len(SQLITE_HEADER))
    except OSError as error:
        raise StoreError(f"{path}: cannot read the store ({error.strerror})") from None
    if header != SQLITE_HEADER:
        what = "an empty file" if not header else "not an SQLite database"
        raise StoreError(
            f"{path}: {what} (truncated, zeroed or foreign), not a campaign store; "
            "rerun with --force to start over"
        )


class CampaignStore:
    """``DIR/campaign.sqlite``: create it, check its configuration, write and read rows.

    Every :class:`sqlite3.Error` of the methods below becomes a :class:`StoreError` naming
    the file.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        check_store_file(self.path)
        with self._errors("open"):
            self.connection = sqlite3.connect(self.path)
            new = not self.connection.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()[0]
            if new:
                self.connection.executescript(
                    f"PRAGMA application_id = {APPLICATION_ID};"
                    f"PRAGMA user_version = {SCHEMA_VERSION};" + SCHEMA
                )
                self.connection.execute(
                    "INSERT INTO meta (key, value) VALUES ('schema_version', ?)",
                    (str(SCHEMA_VERSION),),
                )
                self.connection.commit()
            else:
                self._check_schema()

    @contextmanager
    def _errors(self, action: str) -> Iterator[None]:
        """An :class:`sqlite3.Error` inside the block becomes a :class:`StoreError`."""
        try:
            yield
        except sqlite3.Error as error:
            raise StoreError(
                f"{self.path}: cannot {action} the store ({error}); "
                "rerun with --force to start over"
            ) from None

    def _check_schema(self) -> None:
        pragma = lambda name: self.connection.execute(f"PRAGMA {name}").fetchone()[0]  # noqa: E731
        if pragma("quick_check") != "ok":
            raise StoreError(
                f"{self.path}: the database is corrupted (integrity check failed); "
                "rerun with --force to start over"
            )
        tables = {r[0] for r in self.connection.execute("SELECT name FROM sqlite_master")}
        if pragma("application_id") != APPLICATION_ID and {"meta", "results"} <= tables:
            raise StoreError(
                f"{self.path}: a campaign store of an older, unversioned schema; "
                "rerun with --force to start over"
            )
        if pragma("application_id") != APPLICATION_ID:
            raise StoreError(
                f"{self.path}: an SQLite database that is not a campaign store; "
                "remove it or choose another --out"
            )
        version = pragma("user_version")
        if version != SCHEMA_VERSION:
            raise StoreError(
                f"{self.path}: store schema version {version}, this code reads "
                f"{SCHEMA_VERSION}; rerun with --force to start over"
            )
        # A dropped table is recreated empty: its tasks then have no rows and are redone.
        self.connection.executescript(SCHEMA)

    @classmethod
    def open(cls, directory: str | Path, config: dict, *, resume: bool) -> CampaignStore:
        """Open ``directory/campaign.sqlite`` for a campaign with ``config``.

        Without ``resume`` an existing store is replaced. With ``resume`` an existing store
        must be a campaign store of this schema holding the same configuration, else
        :class:`StoreError` says why (and lists the differences).
        """
        path = Path(directory) / STORE_NAME
        if not resume:
            for suffix in ("", *STORE_SUFFIXES):
                try:
                    Path(f"{path}{suffix}").unlink(missing_ok=True)
                except OSError as error:
                    raise StoreError(
                        f"{path}{suffix}: cannot replace it ({error.strerror}); "
                        "remove it or choose another --out"
                    ) from None
        existed = path.exists()
        store = cls(path)
        try:
            stored = store.config()
            if stored is None and existed:
                raise StoreError(
                    f"{path}: the store has no campaign configuration (meta row 'config'), "
                    "so nothing in it can be trusted to match; rerun with --force"
                )
            if stored is None:
                store.set_config(config)
            elif stored != config:
                differences = "; ".join(config_differences(stored, config))
                raise StoreError(
                    f"{path}: --resume with a different campaign configuration ({differences}); "
                    "rerun with --force to start over, or with the original options"
                )
        except BaseException:
            store.close()
            raise
        return store

    def close(self) -> None:
        self.connection.close()

    def __enter__(self) -> CampaignStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- configuration -------------------------------------------------------------------

    def config(self) -> dict | None:
        with self._errors("read the configuration of"):
            row = self.connection.execute("SELECT value FROM meta WHERE key = 'config'").fetchone()
        if row is None:
            return None
        try:
            config = json.loads(row[0])
        except (TypeError, ValueError, RecursionError):
            config = None
        if not isinstance(config, dict):
            raise StoreError(
                f"{self.path}: the stored configuration is not a JSON object; rerun with --force"
            )
        return config

    def set_config(self, config: dict) -> None:
        with self._errors("write the configuration to"), self.connection:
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
        ``tolerances`` are ``(parameter_set, oracle, value, justification)`` with ``nan`` where
        the oracle could not be built; they go in the same transaction, so a task marked done
        always has the tolerances of its oracles. A known (finite) tolerance is never
        replaced by ``nan`` (one worker failing to build an oracle that another built), so
        the outcome does not depend on task order.
        """
        columns = (*COLUMNS, "digest")
        placeholders = ", ".join("?" * len(columns))
        insert = f"INSERT OR REPLACE INTO results ({', '.join(columns)}) VALUES ({placeholders})"
        with self._errors("write rows to"), self.connection:
            self._write_tolerances(tolerances)
            for task_id, parameter_set, rows in tasks:
                values = [tuple(_to_sql(getattr(r, c)) for c in COLUMNS) for r in rows]
                self.connection.execute("DELETE FROM results WHERE task_id = ?", (task_id,))
                self.connection.executemany(insert, [(*v, row_digest(v)) for v in values])
                self.connection.execute(
                    "INSERT OR REPLACE INTO tasks (task_id, parameter_set, n_rows) "
                    "VALUES (?, ?, ?)",
                    (task_id, parameter_set, len(rows)),
                )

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
        """The tasks marked done (whether or not their rows are all still there)."""
        with self._errors("read"):
            return {row[0] for row in self.connection.execute("SELECT task_id FROM tasks")}

    def complete_tasks(self, expected: dict[str, int]) -> tuple[set[str], list[str]]:
        """``(complete, broken)``: the tasks of ``expected`` (task -> number of rows) marked
        done that hold exactly that many rows, and those marked done that do not."""
        with self._errors("read"):
            marked = self.completed_tasks()
            counts = dict(
                self.connection.execute("SELECT task_id, COUNT(*) FROM results GROUP BY task_id")
            )
        complete = {t for t in marked if t in expected and counts.get(t, 0) == expected[t]}
        broken = sorted(t for t in marked if t in expected and t not in complete)
        return complete, broken

    def _select(self, where: str = "", args: tuple = ()) -> list[tuple]:
        query = f"SELECT {', '.join(COLUMNS)}, digest FROM results {where} "
        query += "ORDER BY parameter_set, state_index, oracle"
        with self._errors("read rows of"):
            return self.connection.execute(query, args).fetchall()

    def _refuse_tampered(self, selected: list[tuple]) -> None:
        tampered = [(r[0], r[1], r[2]) for r in selected if row_digest(r[:-1]) != r[-1]]
        if tampered:
            raise StoreError(
                f"{self.path}: {len(tampered)} row(s) do not match their digest (edited "
                f"outside the campaign): {_name_rows(tampered)}; rerun with --force"
            )

    def check_digests(self, task_ids: Iterable[str]) -> None:
        """Refuse the store if a row of ``task_ids`` does not match its digest."""
        wanted = set(task_ids)
        task = COLUMNS.index("task_id")
        self._refuse_tampered([r for r in self._select() if r[task] in wanted])

    def rows(self, parameter_set: str | None = None) -> list[ResultRow]:
        """Result rows ordered by (parameter set, state index, oracle), digests checked."""
        where, args = ("WHERE parameter_set = ?", (parameter_set,)) if parameter_set else ("", ())
        selected = self._select(where, args)
        self._refuse_tampered(selected)
        return [_from_sql(r[:-1]) for r in selected]

    def tolerances(self) -> dict[tuple[str, str], tuple[float, str]]:
        out = {}
        with self._errors("read tolerances of"):
            entries = self.connection.execute(
                "SELECT parameter_set, oracle, value, justification FROM tolerances"
            ).fetchall()
        for s, o, v, j in entries:
            out[(s, o)] = (math.nan if v is None else v, j)
        return out

    def count_rows(self) -> int:
        with self._errors("read"):
            return self.connection.execute("SELECT COUNT(*) FROM results").fetchone()[0]

    def digest(self) -> str:
        """SHA-256 of what the certificate is built from: configuration, rows, tolerances.

        Solve times are left out, so a resumed run and an uninterrupted one share it.
        """
        h = hashlib.sha256(json.dumps(self.config(), sort_keys=True).encode())
        for r in self._select():
            h.update(r[-1].encode())
        for key, (value, justification) in sorted(self.tolerances().items()):
            h.update(json.dumps([*key, _to_sql(value), justification]).encode())
        return h.hexdigest()
