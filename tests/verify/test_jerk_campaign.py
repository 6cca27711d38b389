"""A certification campaign with jerk sets, end to end: real oracles, the jerk closed form,
the store's ``ddq_prev``, the certificate's ``jerk_max`` and verdicts, and the audit."""

from __future__ import annotations

import json
import shutil
import sqlite3

import pytest

from verify import cli
from verify.jerk_sets import fig4_jerk_parameter_set, jerk_violating_parameter_set
from verify.paper_claims import FIG3
from verify.parameter_sets import parameter_sets_to_toml
from verify.store import row_digest


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp("jerk_campaign")
    config = root / "jerk.toml"
    sets = [fig4_jerk_parameter_set(), jerk_violating_parameter_set(), FIG3]
    config.write_text(parameter_sets_to_toml(sets), encoding="utf-8")
    out = root / "out"
    argv = ["certify", "--config", str(config), "--samples", "40", "--out", str(out)]
    code = cli.main([*argv, "--workers", "1", "--no-progress"])
    return code, out


def test_jerk_sets_are_certified_or_measured(campaign):
    code, out = campaign
    assert code == 0
    cert = json.loads((out / "certificate.json").read_text())
    assert cert["certified"] is True
    sets = {p["name"]: p for p in cert["parameter_sets"]}
    assert sets["fig4_jerk"]["jerk_max"] == 500.0 and sets["fig3"]["jerk_max"] is None
    assert sets["fig4_jerk"]["condition_11"] and sets["fig4_jerk"]["exact"]
    # Outside the jerk condition: flagged, measured, not certified.
    assert not sets["violates_jerk"]["condition_11"]
    assert "violates_jerk" in cert["scope"]["measured_only_sets"]
    assert "violates_jerk" not in cert["scope"]["certified_sets"]
    assert set(sets["fig4_jerk"]["regions"]) <= {
        "jerk_boundary",
        "corner",
        "outside",
        "jerk_window",
        "acceleration_limit",
        "step0_position",
        "peak_velocity",
        "peak_position",
    }
    for oracle in ("ipopt", "socp", "dense"):
        assert cert["oracles"][oracle]["failures"] == 0


def test_store_holds_the_previous_command(campaign):
    _, out = campaign
    with sqlite3.connect(out / "campaign.sqlite") as db:
        jerk = db.execute(
            "SELECT COUNT(*), MAX(ABS(ddq_prev)) FROM results WHERE parameter_set = 'fig4_jerk'"
        ).fetchone()
        plain = db.execute(
            "SELECT MAX(ABS(ddq_prev)) FROM results WHERE parameter_set = 'fig3'"
        ).fetchone()
    assert jerk[0] > 0 and 0.0 < jerk[1] <= 12.0
    assert plain[0] == 0.0


def test_audit_agrees(campaign, capsys):
    _, out = campaign
    assert cli.main(["audit", "--out", str(out), "--no-progress"]) == 0
    assert "everything agrees" in capsys.readouterr().out


def test_a_forged_previous_command_is_refused(campaign, tmp_path, capsys):
    """``ddq_prev`` is part of the state: a row whose previous command was edited (digest
    recomputed) holds a state the sampler does not produce, and the audit refuses it."""
    _, out = campaign
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    store = copy / "campaign.sqlite"
    with sqlite3.connect(store) as db:
        names = [c[1] for c in db.execute("PRAGMA table_info(results)")][:-1]
        key = ("fig4_jerk", 0, "socp")
        where = "parameter_set = ? AND state_index = ? AND oracle = ?"
        db.execute(f"UPDATE results SET ddq_prev = ddq_prev + 1.0 WHERE {where}", key)
        row = db.execute(f"SELECT {', '.join(names)} FROM results WHERE {where}", key).fetchone()
        db.execute(f"UPDATE results SET digest = ? WHERE {where}", (row_digest(row), *key))
    assert cli.main(["audit", "--out", str(copy), "--no-progress"]) != 0
    assert "sampler does not produce" in capsys.readouterr().err
