"""A certification campaign with jerk sets, end to end: real oracles, the jerk closed form,
the store's ``ddq_prev``, the certificate's ``jerk_max`` and verdicts, and the audit."""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import sqlite3

import pytest

from verify import cli
from verify.claims.paper import FIG3
from verify.models.jerk_limited.sets import fig4_jerk_parameter_set, jerk_violating_parameter_set
from verify.sets.config_file import parameter_sets_to_toml
from verify.store import row_digest

pytestmark = pytest.mark.slow


def certify(root, sets, samples: int) -> tuple[int, object, str, str]:
    """``certify --samples samples`` of ``sets`` into ``root / "out"``: exit code, output
    directory, stdout and stderr."""
    config = root / "jerk.toml"
    config.write_text(parameter_sets_to_toml(sets), encoding="utf-8")
    out = root / "out"
    argv = ["certify", "--config", str(config), "--samples", str(samples), "--out", str(out)]
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = cli.main([*argv, "--workers", "1", "--no-progress"])
    return code, out, stdout.getvalue(), stderr.getvalue()


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    sets = [fig4_jerk_parameter_set(), jerk_violating_parameter_set(), FIG3]
    return certify(tmp_path_factory.mktemp("jerk_campaign"), sets, 20)


def test_jerk_sets_are_certified_or_measured(campaign):
    code, out, stdout, stderr = campaign
    assert code == 0, stdout
    # --samples 20 checks 20 states on every set, jerk sets included, and says so.
    assert (
        "certify: 3 parameter set(s), 60 states: 20 on each of 1 nominal set(s) (--samples "
        "20); 20 on each of 2 jerk set(s) (--samples x 10 / N*, at least 20)" in stderr
    )
    cert = json.loads((out / "certificate.json").read_text())
    assert cert["certified"] is True
    for pair in cert["details"]:
        assert pair["n_states"] == 20
        if pair["condition_11"]:
            assert pair["passed"] and pair["n_compared"] >= 10
    assert "violates_jerk: violates the jerk condition; exact=" in stdout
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
    out = campaign[1]
    with sqlite3.connect(out / "campaign.sqlite") as db:
        jerk = [
            json.loads(s)
            for (s,) in db.execute("SELECT state FROM results WHERE parameter_set = 'fig4_jerk'")
        ]
        plain = [
            json.loads(s)
            for (s,) in db.execute("SELECT state FROM results WHERE parameter_set = 'fig3'")
        ]
    assert jerk and all(list(s) == ["q", "dq", "ddq_prev"] for s in jerk)
    assert 0.0 < max(abs(s["ddq_prev"]) for s in jerk) <= 12.0
    assert plain and all(list(s) == ["q", "dq"] for s in plain)


def test_audit_agrees(campaign, capsys):
    out = campaign[1]
    assert cli.main(["audit", "--out", str(out), "--no-progress"]) == 0
    assert "everything agrees" in capsys.readouterr().out


def test_a_forged_previous_command_is_refused(campaign, tmp_path, capsys):
    """``ddq_prev`` is part of the state: a row whose previous command was edited (digest
    recomputed) holds a state the sampler does not produce, and the audit refuses it."""
    out = campaign[1]
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    store = copy / "campaign.sqlite"
    with sqlite3.connect(store) as db:
        names = [c[1] for c in db.execute("PRAGMA table_info(results)")][:-1]
        key = ("fig4_jerk", 0, "socp")
        where = "parameter_set = ? AND state_index = ? AND oracle = ?"
        (state,) = db.execute(f"SELECT state FROM results WHERE {where}", key).fetchone()
        forged = {**json.loads(state), "ddq_prev": json.loads(state)["ddq_prev"] + 1.0}
        db.execute(f"UPDATE results SET state = ? WHERE {where}", (json.dumps(forged), *key))
        row = db.execute(f"SELECT {', '.join(names)} FROM results WHERE {where}", key).fetchone()
        db.execute(f"UPDATE results SET digest = ? WHERE {where}", (row_digest(row), *key))
    assert cli.main(["audit", "--out", str(copy), "--no-progress"]) != 0
    assert "sampler does not produce" in capsys.readouterr().err


def test_a_jerk_set_with_too_few_states_is_refused_saying_how_many_more(tmp_path):
    """--samples 4: 4 states of fig4_jerk, too few to compare 10; the campaign does not
    certify, and each oracle's line says how many it compared and the --samples to use."""
    code, out, stdout, stderr = certify(tmp_path, [fig4_jerk_parameter_set()], 4)
    assert code == 1
    assert "4 states: 4 on each of 1 jerk set(s) (--samples x 10 / N*, at least 4)" in stderr
    cert = json.loads((out / "certificate.json").read_text())
    assert cert["certified"] is False
    (entry,) = cert["parameter_sets"]
    assert entry["exact_support"] == min(p["n_compared"] for p in cert["details"]) <= 4
    for pair in cert["details"]:
        assert not pair["passed"] and pair["n_compared"] <= 4
        assert pair["samples_needed"] >= 10
        assert f"raise --samples to {pair['samples_needed']}" in pair["reason"]
        assert f"  fig4_jerk/{pair['oracle']}: {pair['reason']}" in stdout
    rows = [x for x in stdout.splitlines() if x.split()[:1] == ["fig4_jerk"]]
    assert len(rows) == 3 and not any(x.endswith("pass") for x in rows)
    assert "certified: false" in stdout
