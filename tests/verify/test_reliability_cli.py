"""A hostile user against ``python -m verify certify``: bad options, bad configurations, bad
stores, edited rows. Every case ends with one line on stderr naming the file or option, exit
2, and nothing created; or, where the store can be repaired by redoing work, the certificate
of an untouched run.

The campaign is one parameter set (Fig. 3) and the real dense-time oracle: a second per run.
"""

from __future__ import annotations

import json
import os
import re
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from tests.verify.conftest import FIG3_TOML as FIG3
from tests.verify.conftest import forge
from verify import cli
from verify.artifacts.certificate import Certificate
from verify.store import SCHEMA_VERSION, STORE_NAME

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def config(tmp_path) -> Path:
    path = tmp_path / "fig3.toml"
    path.write_text(FIG3)
    return path


def argv(out: Path, config: Path, *extra: str) -> list[str]:
    base = ["certify", "--out", str(out), "--config", str(config), "--samples", "20"]
    return [*base, "--chunk-size", "7", "--workers", "1", "--oracles", "dense", *extra]


def error_line(capsys) -> str:
    """The single line a failed command printed on stderr (after any progress notes)."""
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.strip().splitlines()[-1]


@pytest.fixture
def certified(tmp_path, config) -> Path:
    """A finished campaign in ``tmp_path / "run"``."""
    out = tmp_path / "run"
    assert cli.main(argv(out, config)) == 0
    return out


# -- options and output directory -------------------------------------------------------------


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--chunk-size", "0"], "argument --chunk-size: must be >= 1, got 0"),
        (["--samples", "-3"], "argument --samples: must be >= 1, got -3"),
        (["--workers", "0"], "argument --workers: must be >= 1, got 0"),
        (["--seed", "-1"], "argument --seed: must be >= 0, got -1"),
        (["--samples", "many"], "argument --samples: expected a positive integer, got 'many'"),
        (["--oracles", "nope"], "unknown oracle(s) ['nope']"),
    ],
)
def test_bad_options_exit_2_and_create_nothing(tmp_path, config, capsys, extra, needle):
    out = tmp_path / "new"
    assert cli.main(argv(out, config, *extra)) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_out_is_a_file(tmp_path, config, capsys):
    out = tmp_path / "file"
    out.write_text("keep me")
    assert cli.main(argv(out, config)) == 2
    assert error_line(capsys) == (
        f"certify: error: --out {out}: exists and is not a directory; choose a directory"
    )
    assert out.read_text() == "keep me"


def test_out_under_a_file(tmp_path, config, capsys):
    (tmp_path / "file").write_text("")
    out = tmp_path / "file" / "sub" / "dir"
    assert cli.main(argv(out, config)) == 2
    assert error_line(capsys) == (
        f"certify: error: --out {out}: {tmp_path / 'file'} is a file, not a directory"
    )


def test_out_unwritable(config, capsys):
    assert cli.main(argv(Path("/proc/x"), config)) == 2
    line = error_line(capsys)
    assert line.startswith("certify: error: --out /proc/x: ") and "choose another --out" in line
    assert not Path("/proc/x").exists()


# -- configuration files ------------------------------------------------------------------------


def _bad_configs(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    nested = tmp_path / "nested.toml"
    nested.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    binary = tmp_path / "binary.toml"
    binary.write_bytes(bytes(range(256)))
    latin = tmp_path / "latin1.toml"
    latin.write_bytes(FIG3.replace('"fig3"', '"fig\xe9"').encode("latin-1"))
    huge = tmp_path / "huge.toml"
    huge.write_text(FIG3.replace("0.5", "1e200").replace("2.0", "1e200").replace("10.0", "1e200"))
    tiny_dt = tmp_path / "tiny_dt.toml"
    tiny_dt.write_text(FIG3.replace("dt = 0.1", "dt = 1e-300"))
    long_horizon = tmp_path / "long_horizon.toml"
    long_horizon.write_text(FIG3.replace("dt = 0.1", "dt = 1e-5"))
    negative = tmp_path / "negative.toml"
    negative.write_text(FIG3.replace("dq_max = 2.0", "dq_max = -2.0"))
    return {
        "directory": (tmp_path, "is a directory, not a configuration file"),
        "missing": (tmp_path / "missing.toml", "configuration file not found"),
        "nested": (nested, "invalid TOML: nested too deeply"),
        "binary": (binary, "not a UTF-8 text file (byte 128)"),
        "latin1": (latin, "not a UTF-8 text file"),
        "huge": (huge, "field 'q_min' = -1e+200 is outside the supported range [-1e+06, 1e+06]"),
        "tiny_dt": (tiny_dt, "field 'dt' = 1e-300 is outside the supported range [1e-06, 10]"),
        "long_horizon": (long_horizon, "more than the horizon oracles' 10000; raise dt or ddq_max"),
        "negative": (negative, "parameter_sets[0] (name 'fig3'): field 'dq_max' must be positive"),
    }


@pytest.mark.parametrize(
    "case",
    [
        "directory",
        "missing",
        "nested",
        "binary",
        "latin1",
        "huge",
        "tiny_dt",
        "long_horizon",
        "negative",
    ],
)
def test_bad_config_exit_2_names_file_and_creates_nothing(tmp_path, capsys, case):
    path, needle = _bad_configs(tmp_path)[case]
    out = tmp_path / "new"
    horizon = ["--oracles", "ipopt"] if case == "long_horizon" else []  # N* limits them only
    assert cli.main(argv(out, path, *horizon)) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"certify: error: {path}") and needle in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("case", "args"),
    [
        ("out_is_file", None),
        ("huge_config", None),
        ("chunk_size_0", ["--chunk-size", "0"]),
    ],
)
def test_real_cli_one_line_no_traceback(tmp_path, config, case, args):
    """The same cases through a real interpreter: exit 2, one line, no traceback."""
    out = tmp_path / "out"
    if case == "out_is_file":
        out.write_text("")
    if case == "huge_config":
        config = _bad_configs(tmp_path)["huge"][0]
    command = [sys.executable, "-m", "verify", *argv(out, config, *(args or []))]
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert result.stdout == ""
    assert out.is_file() if case == "out_is_file" else not out.exists()


# -- damaged stores -----------------------------------------------------------------------------


def _damage(store: Path, case: str) -> None:
    data = store.read_bytes()
    if case == "truncated":
        store.write_bytes(data[: len(data) // 2])
    elif case == "garbage":
        store.write_bytes(os.urandom(len(data)))
    elif case == "zeroed":
        store.write_bytes(bytes(len(data)))
    elif case == "text":
        store.write_text("results: none\n")
    elif case == "empty":
        store.write_bytes(b"")
    elif case == "directory":
        store.unlink()
        store.mkdir()
    elif case == "foreign":
        store.unlink()
        with sqlite3.connect(store) as connection:
            connection.execute("CREATE TABLE results (x)")
    elif case == "unversioned":  # the tables of a store written before schema versions
        store.unlink()
        with sqlite3.connect(store) as connection:
            connection.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
            connection.execute("CREATE TABLE results (parameter_set TEXT, state_index INTEGER)")
            connection.execute("INSERT INTO meta VALUES ('config', '{}')")
    elif case == "old_schema":
        with sqlite3.connect(store) as connection:
            connection.execute("PRAGMA user_version = 1")


@pytest.mark.parametrize(
    ("case", "needle"),
    [
        ("truncated", "cannot open the store (database disk image is malformed)"),
        ("garbage", "not an SQLite database"),
        ("zeroed", "not an SQLite database"),
        ("text", "not an SQLite database"),
        ("empty", "an empty file"),
        ("directory", "not a regular file"),
        ("foreign", "an SQLite database that is not a campaign store"),
        ("unversioned", "a campaign store of an older, unversioned schema"),
        ("old_schema", f"store schema version 1, this code reads {SCHEMA_VERSION}"),
    ],
)
def test_resume_on_a_damaged_store_exit_2(certified, config, capsys, case, needle):
    store = certified / STORE_NAME
    _damage(store, case)
    (certified / "certificate.json").unlink()
    assert cli.main(argv(certified, config, "--resume")) == 2
    line = error_line(capsys)
    assert line.startswith(f"certify: error: {store}: ") and needle in line
    assert not (certified / "certificate.json").exists()


def _sql(store: Path, *statements: str) -> None:
    with sqlite3.connect(store) as connection:
        for statement in statements:
            connection.execute(statement)


@pytest.mark.parametrize(
    ("statement", "redone"),
    [
        ("DROP TABLE results", 3),
        ("DELETE FROM results WHERE task_id = 'fig3#0001'", 1),
        ("DELETE FROM results WHERE task_id = 'fig3#0002' AND state_index = 15", 1),
    ],
)
def test_resume_redoes_tasks_whose_rows_are_missing(certified, config, capsys, statement, redone):
    before = Certificate.read(certified).without_timing()
    _sql(certified / STORE_NAME, statement)
    assert cli.main(argv(certified, config, "--resume")) == 0
    captured = capsys.readouterr()
    assert f"{redone} task(s) marked done lack rows, redoing them" in captured.err
    assert f"(3 tasks, {3 - redone} resumed" in captured.out
    assert Certificate.read(certified).without_timing() == before


def test_edited_row_is_refused_naming_it(certified, config, capsys):
    store = certified / STORE_NAME
    _sql(store, "UPDATE results SET cf_lb = 999 WHERE state_index = 3")
    assert cli.main(argv(certified, config, "--resume")) == 2
    assert error_line(capsys) == (
        f"certify: error: {store}: 1 row(s) do not match their digest (edited outside the "
        "campaign): (fig3, state 3, dense); rerun with --force"
    )


def test_forged_closed_form_never_reaches_the_certificate(certified, config):
    before = Certificate.read(certified).without_timing()
    forge(certified / STORE_NAME, "cf_lb", 999.0, 3)
    assert cli.main(argv(certified, config, "--resume")) == 0
    after = Certificate.read(certified).without_timing()
    assert "999" not in json.dumps(after)
    # only the store digest moved: every number is recomputed from the current code
    before["provenance"].pop("store_digest"), after["provenance"].pop("store_digest")
    assert after == before


def test_store_without_meta_row_is_never_resumed(certified, tmp_path, capsys):
    store = certified / STORE_NAME
    _sql(store, "DELETE FROM meta WHERE key = 'config'")
    changed = tmp_path / "changed.toml"
    changed.write_text(FIG3.replace("ddq_max = 10.0", "ddq_max = 9.0"))
    for path in (changed, tmp_path / "fig3.toml"):
        assert cli.main(argv(certified, path, "--resume")) == 2
        assert error_line(capsys) == (
            f"certify: error: {store}: the store has no campaign configuration (meta row "
            "'config'), so nothing in it can be trusted to match; rerun with --force"
        )


def test_certificate_records_provenance(certified):
    data = json.loads((certified / "certificate.json").read_text())
    provenance = data["provenance"]
    assert provenance["project"] == "viability-bounds" and provenance["version"] == "0.1.0"
    assert {"casadi", "cvxpy", "clarabel", "numpy", "ipopt"} <= set(provenance["solvers"])
    assert re.fullmatch(r"\d+\.\d+\.\d+", provenance["solvers"]["ipopt"])
    import numpy

    assert provenance["solvers"]["numpy"] == numpy.__version__
    head = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=False
    )
    if head.returncode == 0:
        assert provenance["commit"] == head.stdout.strip()
    else:
        assert "commit" not in provenance
    assert len(provenance["store_digest"]) == 64
