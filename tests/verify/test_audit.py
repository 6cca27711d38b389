"""``python -m verify audit`` (verify.commands.audit): a finished campaign checked again.

One parameter set (Fig. 3), the real dense-time oracle, six states. Each disagreement is made
by hand -- a forged closed form, a forged oracle answer (both with their digest recomputed,
as a careful forger would), an edited certificate -- and audit must name it and exit 1.
"""

from __future__ import annotations

import json
import os
import sqlite3
from pathlib import Path

import pytest

from tests.verify.conftest import FIG3_TOML as FIG3
from tests.verify.conftest import forge
from verify import cli
from verify.output import OutputLock
from verify.store import STORE_NAME


@pytest.fixture
def campaign(tmp_path) -> Path:
    config = tmp_path / "fig3.toml"
    config.write_text(FIG3)
    out = tmp_path / "run"
    argv = ["certify", "--out", str(out), "--config", str(config), "--samples", "6"]
    assert cli.main([*argv, "--workers", "1", "--oracles", "dense", "--chunk-size", "2"]) == 0
    return out


def audit(out: Path, *extra: str) -> int:
    return cli.main(["audit", "--out", str(out), "--no-progress", *extra])


def test_untouched_campaign_agrees(campaign, capsys):
    assert audit(campaign) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "audit: ok closed form: 6 rows recomputed, 0 differ"
    assert lines[1].startswith("audit: ok certificate: matches the store (digest ")
    assert lines[2].startswith("audit: ok re-solve dense: 6 states, max |dlb| ")
    assert lines[2].endswith(", 0 disagree")
    assert lines[3] == f"audit: everything agrees ({campaign})"


def test_forged_closed_form_is_found(campaign, capsys):
    forge(campaign / STORE_NAME, "cf_lb", 999.0, 3)
    assert audit(campaign) == 1
    out = capsys.readouterr().out
    assert "audit: FAIL closed form: 6 rows recomputed, 1 differ: (fig3, state 3, dense)" in out
    assert "audit: FAIL certificate: differs from the store in provenance" in out
    assert out.strip().endswith(f"audit: DISAGREEMENT ({campaign})")


def test_forged_oracle_answer_is_found_by_re_solving(campaign, capsys):
    with sqlite3.connect(campaign / STORE_NAME) as connection:
        (index,) = connection.execute(
            "SELECT state_index FROM results WHERE status = 'ok' LIMIT 1"
        ).fetchone()
    forge(campaign / STORE_NAME, "ub", 123.0, index)
    assert audit(campaign, "--sample", "6") == 1
    out = capsys.readouterr().out
    assert "audit: FAIL re-solve dense: 6 states" in out
    assert f"1 disagree: (fig3, state {index}): |dlb| 0, |dub| " in out


def test_edited_certificate_is_found(campaign, capsys):
    path = campaign / "certificate.json"
    data = json.loads(path.read_text())
    data["oracles"]["dense"]["max_abs_err_ub"] = 0.0
    path.write_text(json.dumps(data))
    assert audit(campaign) == 1
    assert "audit: FAIL certificate: differs from the store in oracles" in capsys.readouterr().out


def test_edited_row_without_digest_exits_2(campaign, capsys):
    with sqlite3.connect(campaign / STORE_NAME) as connection:
        connection.execute("UPDATE results SET lb = 0.5 WHERE state_index = 2")
    assert audit(campaign) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"audit: error: {campaign / STORE_NAME}: 1 row(s) do not match their digest (edited "
        "outside the campaign): (fig3, state 2, dense); rerun without --resume"
    )


def test_nothing_to_audit_exits_2_and_creates_nothing(tmp_path, capsys):
    out = tmp_path / "none"
    assert audit(out) == 2
    assert capsys.readouterr().err.strip() == (
        f"audit: error: {out / STORE_NAME}: no campaign store to audit; run "
        "`python -m verify certify`"
    )
    assert not out.exists()
    assert audit(tmp_path, "--sample", "0") == 2
    assert "argument --sample: must be >= 1, got 0" in capsys.readouterr().err


def test_audit_refuses_a_directory_in_use(campaign, capsys):
    with OutputLock(campaign, "certify"):
        assert audit(campaign) == 2
    assert capsys.readouterr().err.strip() == (
        f"audit: error: {campaign} is in use by process {os.getpid()} (certify); wait for it "
        "to finish or choose another --out"
    )
