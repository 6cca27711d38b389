"""``python -m verify audit`` (verify.commands.audit): a finished campaign checked again.

One parameter set (Fig. 3), the real dense-time oracle, twenty states. Each disagreement is made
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
from verify.campaign.config import MAX_SAMPLES
from verify.output import OutputLock
from verify.store import STORE_NAME

pytestmark = pytest.mark.slow


@pytest.fixture
def campaign(tmp_path) -> Path:
    config = tmp_path / "fig3.toml"
    config.write_text(FIG3)
    out = tmp_path / "run"
    argv = ["certify", "--out", str(out), "--config", str(config), "--samples", "20"]
    assert cli.main([*argv, "--workers", "1", "--oracles", "dense", "--chunk-size", "7"]) == 0
    return out


def audit(out: Path, *extra: str) -> int:
    return cli.main(["audit", "--out", str(out), "--no-progress", *extra])


def test_untouched_campaign_agrees(campaign, capsys):
    assert audit(campaign) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "audit: ok closed form: 20 rows recomputed, 0 differ"
    assert lines[1].startswith("audit: ok certificate: matches the store (digest ")
    assert lines[2] == (
        "audit: ok configuration: the rules' (boundary slack 1e-06, the horizons and options "
        "of CampaignConfig)"
    )
    assert lines[3] == "audit: ok tolerances: 1 recomputed by the oracles, 0 differ"
    assert lines[4].startswith("audit: ok re-solve dense: 20 states, max |dlb| ")
    assert lines[4].endswith(", 0 disagree")
    assert lines[5] == f"audit: everything agrees ({campaign})"


def test_forged_closed_form_is_found(campaign, capsys):
    forge(campaign / STORE_NAME, "cf_lb", 999.0, 3)
    assert audit(campaign) == 1
    out = capsys.readouterr().out
    assert "audit: FAIL closed form: 20 rows recomputed, 1 differ: (fig3, state 3, dense)" in out
    assert "audit: FAIL certificate: differs from the store in provenance" in out
    assert out.strip().endswith(f"audit: DISAGREEMENT ({campaign})")


def test_forged_oracle_answer_is_found_by_re_solving(campaign, capsys):
    with sqlite3.connect(campaign / STORE_NAME) as connection:
        (index,) = connection.execute(
            "SELECT state_index FROM results WHERE status = 'ok' LIMIT 1"
        ).fetchone()
    forge(campaign / STORE_NAME, "ub", 123.0, index)
    assert audit(campaign, "--samples", "20") == 1
    out = capsys.readouterr().out
    assert "audit: FAIL re-solve dense: 20 states" in out
    assert f"1 disagree: (fig3, state {index}): |dlb| 0, |dub| " in out


def test_edited_certificate_is_found(campaign, capsys):
    path = campaign / "certificate.json"
    data = json.loads(path.read_text())
    data["oracles"]["dense"]["max_abs_err_ub"] = 0.0
    path.write_text(json.dumps(data))
    assert audit(campaign) == 1
    assert "audit: FAIL certificate: differs from the store in oracles" in capsys.readouterr().out


def store_config(out: Path, edit) -> None:
    """Rewrite the stored configuration with ``edit(config)`` (the meta row has no digest)."""
    with sqlite3.connect(out / STORE_NAME) as connection:
        (text,) = connection.execute("SELECT value FROM meta WHERE key = 'config'").fetchone()
        config = json.loads(text)
        edit(config)
        connection.execute("UPDATE meta SET value = ? WHERE key = 'config'", (json.dumps(config),))


@pytest.mark.parametrize(
    ("field", "value", "says"),
    [
        ("oracles", ["dense", "nope"], "field 'oracles' must be a non-empty list of distinct "),
        ("q_max", 10**400, "parameter_sets[0] (name 'fig3'): field 'q_max' must be finite"),
        ("boundary_slack", "1e-6", "field 'boundary_slack' must be a finite number, got "),
        ("samples", -3, f"field 'samples' must be an integer from 1 to {MAX_SAMPLES} "),
        ("samples", 10**12, f"field 'samples' must be an integer from 1 to {MAX_SAMPLES} "),
        ("samples", "6", f"field 'samples' must be an integer from 1 to {MAX_SAMPLES} "),
        ("seed", -1, "field 'seed' must be an integer >= 0, got -1"),
        ("chunk_size", 0, "field 'chunk_size' must be an integer from 1"),
        ("horizon_factor_outside_11", 2.5, "field 'horizon_factor_outside_11' must be an "),
    ],
)
def test_a_stored_configuration_no_campaign_can_have_exits_2(campaign, capsys, field, value, says):
    """One line naming the field, at once (10**12 samples would keep the sampler busy)."""

    def edit(config):
        if field == "q_max":
            config["parameter_sets"][0]["q_max"] = value
        else:
            config[field] = value

    store_config(campaign, edit)
    assert audit(campaign) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    (line,) = captured.err.strip().splitlines()
    assert line.startswith(f"audit: error: {campaign / STORE_NAME}")
    assert says in line


def test_edited_row_without_digest_exits_2(campaign, capsys):
    with sqlite3.connect(campaign / STORE_NAME) as connection:
        connection.execute("UPDATE results SET lb = 0.5 WHERE state_index = 2")
    assert audit(campaign) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"audit: error: {campaign / STORE_NAME}: 1 row(s) do not match their digest (edited "
        "outside the campaign): (fig3, state 2, dense); rerun with --force"
    )


def test_nothing_to_audit_exits_2_and_creates_nothing(tmp_path, capsys):
    out = tmp_path / "none"
    assert audit(out) == 2
    assert capsys.readouterr().err.strip() == (
        f"audit: error: {out / STORE_NAME}: no campaign store to audit; run "
        "`python -m verify certify`"
    )
    assert not out.exists()
    assert audit(tmp_path, "--samples", "0") == 2
    assert "argument --samples: must be >= 1, got 0" in capsys.readouterr().err


def test_audit_refuses_a_directory_in_use(campaign, capsys):
    with OutputLock(campaign, "certify"):
        assert audit(campaign) == 2
    assert capsys.readouterr().err.strip() == (
        f"audit: error: {campaign} is in use by process {os.getpid()} (certify); wait for it "
        "to finish or choose another --out"
    )
