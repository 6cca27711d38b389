"""A careful forger without the key against ``audit`` (verify.commands.audit): a real campaign
(Fig. 3, the SOCP and dense-time oracles) whose store is rewritten with ``sqlite3`` -- a forged
answer with a tolerance forged to cover it, forged outer bounds, a forged boundary slack --
every row digest recomputed and ``certificate.json`` rebuilt from the forged store, so that the
digests and the certificate agree with the forgery. ``audit --all`` recomputes the tolerances
and the slack from the rules and re-solves every row, inner and outer values, and must exit 1
naming what was forged; the same forgeries judged by the store's own numbers pass, which is
what the forger counts on."""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

import pytest

from tests.verify.conftest import FIG3_TOML
from verify import cli
from verify.campaign.rows import closed_form
from verify.campaign.runner import certificate_from_store
from verify.sampling.budget import campaign_states
from verify.sets.config_file import parse_parameter_sets
from verify.store import STORE_NAME, CampaignStore, row_digest

pytestmark = pytest.mark.slow

SAMPLES = 12


@pytest.fixture(scope="module")
def campaign(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("forgery")
    config = root / "fig3.toml"
    config.write_text(FIG3_TOML)
    out = root / "run"
    argv = ["certify", "--out", str(out), "--config", str(config), "--samples", str(SAMPLES)]
    argv += ["--workers", "1", "--oracles", "socp,dense", "--chunk-size", "4", "--no-progress"]
    assert cli.main(argv) == 0
    return out


@pytest.fixture
def copy(campaign, tmp_path) -> Path:
    out = tmp_path / "forged"
    shutil.copytree(campaign, out)
    return out


def audit(out: Path, *extra: str) -> int:
    return cli.main(["audit", "--out", str(out), "--no-progress", *extra])


def redigest(connection: sqlite3.Connection) -> None:
    """Recompute every row's digest, as :mod:`verify.store` makes them."""
    names = [c[1] for c in connection.execute("PRAGMA table_info(results)")][:-1]
    keys = ("parameter_set", "state_index", "oracle")
    for row in connection.execute(f"SELECT {', '.join(names)} FROM results").fetchall():
        key = tuple(row[names.index(k)] for k in keys)
        connection.execute(
            "UPDATE results SET digest = ? WHERE parameter_set = ? AND state_index = ? "
            "AND oracle = ?",
            (row_digest(row), *key),
        )


def rebuild_certificate(out: Path) -> None:
    """``certificate.json`` of the forged store, as ``certify`` would write it."""
    with CampaignStore(out / STORE_NAME) as store:
        config = store.config()
        sets = parse_parameter_sets({"parameter_sets": config["parameter_sets"]})
        samples = {p.name: campaign_states(p, config["samples"], config["seed"]) for p in sets}
        closed = {name: closed_form(sample) for name, sample in samples.items()}
        certificate_from_store(store, sets, samples, closed).write(out)


def forge(out: Path, *statements: tuple[str, tuple]) -> None:
    with sqlite3.connect(out / STORE_NAME) as connection:
        for sql, args in statements:
            connection.execute(sql, args)
        redigest(connection)
    rebuild_certificate(out)


def forged_answer_and_tolerance(index: int) -> tuple[tuple[str, tuple], ...]:
    """The socp answer at state ``index`` 0.5 too low, and its tolerance forged to cover it."""
    return (
        (
            "UPDATE results SET ub = ub - 0.5, err_ub = err_ub + 0.5 WHERE oracle = 'socp' "
            "AND state_index = ?",
            (index,),
        ),
        ("UPDATE tolerances SET value = 1.0 WHERE oracle = 'socp'", ()),
    )


def solved_state(out: Path, oracle: str) -> int:
    with sqlite3.connect(out / STORE_NAME) as connection:
        (index,) = connection.execute(
            "SELECT state_index FROM results WHERE oracle = ? AND status = 'ok' "
            "ORDER BY state_index LIMIT 1",
            (oracle,),
        ).fetchone()
    return index


def lines_of(capsys) -> list[str]:
    return capsys.readouterr().out.strip().splitlines()


def line(lines: list[str], start: str) -> str:
    return next(x for x in lines if x.startswith(start))


def test_the_forger_passes_every_check_that_reads_the_store(copy):
    """What the forged store says of itself: certified, every row within the (forged)
    tolerance, and the certificate the store's."""
    index = solved_state(copy, "socp")
    forge(
        copy,
        *forged_answer_and_tolerance(index),
    )
    certificate = json.loads((copy / "certificate.json").read_text())
    assert certificate["certified"] is True
    (socp,) = [d for d in certificate["details"] if d["oracle"] == "socp"]
    assert socp["tolerance"] == 1.0 and socp["max_abs_err_ub"] >= 0.5 and socp["passed"]


def test_a_forged_answer_with_a_forged_tolerance_fails_audit_all(copy, capsys):
    index = solved_state(copy, "socp")
    forge(
        copy,
        *forged_answer_and_tolerance(index),
    )
    assert audit(copy, "--all") == 1
    lines = lines_of(capsys)
    assert line(lines, "audit: FAIL tolerances: 2 recomputed by the oracles, 1 differ: ") == (
        "audit: FAIL tolerances: 2 recomputed by the oracles, 1 differ: "
        "(fig3, socp) stored 1, recomputed 2e-05"
    )
    resolved = line(lines, "audit: FAIL re-solve socp: ")
    assert f"1 disagree: (fig3, state {index}): |dlb| 0, |dub| 0.5" in resolved
    assert line(lines, "audit: ok re-solve dense: ")
    # Judged by the rules' tolerance, the stored answer is out of it: the certificate differs.
    assert line(lines, "audit: FAIL certificate: differs from the store in ")
    assert line(lines, "audit: FAIL re-solved verdicts: ")
    assert lines[-1] == f"audit: DISAGREEMENT ({copy})"
    # The tolerance is recomputed whatever is re-solved: --sample finds it too.
    assert audit(copy, "--samples", "1") == 1
    assert line(lines_of(capsys), "audit: FAIL tolerances: ")


def test_forged_outer_bounds_fail_audit_all(copy, capsys):
    """``ub_outer`` + 5 on every SOCP row: the inner answers are right, the gaps are not."""
    forge(copy, ("UPDATE results SET ub_outer = ub_outer + 5.0 WHERE oracle = 'socp'", ()))
    certificate = json.loads((copy / "certificate.json").read_text())
    (socp,) = [d for d in certificate["details"] if d["oracle"] == "socp"]
    assert socp["max_gap_ub"] >= 5.0 and certificate["certified"] is True
    with sqlite3.connect(copy / STORE_NAME) as connection:
        (forged,) = connection.execute(
            "SELECT COUNT(*) FROM results WHERE oracle = 'socp' AND ub_outer IS NOT NULL"
        ).fetchone()
    assert forged > 0
    assert audit(copy, "--all") == 1
    lines = lines_of(capsys)
    resolved = line(lines, "audit: FAIL re-solve socp: ")
    assert f"{forged} disagree: " in resolved and "ub_outer" in resolved
    verdicts = line(lines, "audit: FAIL re-solved verdicts: ")
    assert "(fig3, socp) max_gap_ub " in verdicts
    assert line(lines, "audit: ok tolerances: ")


def test_a_forged_boundary_slack_is_a_disagreement(copy, capsys):
    with sqlite3.connect(copy / STORE_NAME) as connection:
        (text,) = connection.execute("SELECT value FROM meta WHERE key = 'config'").fetchone()
    config = json.loads(text)
    config["boundary_slack"] = 0.5
    forge(copy, ("UPDATE meta SET value = ? WHERE key = 'config'", (json.dumps(config),)))
    assert audit(copy, "--samples", "1") == 1
    lines = lines_of(capsys)
    assert line(lines, "audit: FAIL configuration: ") == (
        "audit: FAIL configuration: 1 field(s) differ from the rules: boundary_slack: "
        "stored 0.5, the rules give 1e-06"
    )


def test_all_three_forged_together_fail_audit_all(copy, capsys):
    """A forged answer, the tolerance that covers it, forged outer bounds and a forged slack:
    without a key ``audit --all`` names each."""
    index = solved_state(copy, "socp")
    with sqlite3.connect(copy / STORE_NAME) as connection:
        (text,) = connection.execute("SELECT value FROM meta WHERE key = 'config'").fetchone()
    config = json.loads(text)
    config["boundary_slack"] = 0.5
    forge(
        copy,
        *forged_answer_and_tolerance(index),
        ("UPDATE results SET ub_outer = ub_outer + 5.0 WHERE oracle = 'socp'", ()),
        ("UPDATE meta SET value = ? WHERE key = 'config'", (json.dumps(config),)),
    )
    assert json.loads((copy / "certificate.json").read_text())["certified"] is True
    assert audit(copy, "--all") == 1
    lines = lines_of(capsys)
    for failed in ("configuration", "tolerances", "re-solve socp", "re-solved verdicts"):
        assert line(lines, f"audit: FAIL {failed}: ")
    assert lines[-1] == f"audit: DISAGREEMENT ({copy})"
