"""Trust in a stored campaign (verify.signature, audit --all): a forged row whose digest was
recomputed -- which the unkeyed digests cannot catch -- is caught by ``audit --all`` (it
re-solves every stored state) and, with a signing key, by ``audit`` and ``certify --resume``
without re-solving anything."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from tests.verify.conftest import FIG3_TOML, double_factory, forge
from verify import cli, signature
from verify.campaign import CampaignConfig, run_campaign
from verify.claims import paper as paper_claims
from verify.sets.definition import ConfigError
from verify.store import STORE_NAME, StoreError

KEY = "correct horse battery staple"


@pytest.fixture
def config(tmp_path) -> Path:
    path = tmp_path / "fig3.toml"
    path.write_text(FIG3_TOML)
    return path


def certify(out: Path, config: Path, *extra: str) -> int:
    argv = ["certify", "--out", str(out), "--config", str(config), "--samples", "20"]
    return cli.main([*argv, "--workers", "1", "--oracles", "dense", "--chunk-size", "7", *extra])


def audit(out: Path, *extra: str) -> int:
    return cli.main(["audit", "--out", str(out), "--no-progress", *extra])


@pytest.fixture
def signed(tmp_path, config, monkeypatch) -> Path:
    monkeypatch.setenv(signature.KEY_ENV, KEY)
    out = tmp_path / "signed"
    assert certify(out, config) == 0
    return out


def test_a_signed_campaign_audits_with_its_signature(signed, capsys):
    capsys.readouterr()
    assert audit(signed) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert (
        lines[0] == "audit: ok signature: HMAC-SHA256 of the store and certificate matches the key"
    )
    assert lines[-1] == f"audit: everything agrees ({signed})"
    data = json.loads((signed / signature.SIGNATURE_NAME).read_text())
    assert data["algorithm"] == "HMAC-SHA256" and len(data["mac"]) == 64
    assert KEY not in (signed / signature.SIGNATURE_NAME).read_text()


def test_a_forged_row_fails_audit_without_re_solving(signed, capsys, monkeypatch):
    """The case of the report: a row changed and its digest recomputed."""
    forge(signed / STORE_NAME, "lb", -1.0, 2)

    def no_re_solve(task):
        raise AssertionError("audit re-solved a state of a store the key does not vouch for")

    monkeypatch.setattr("verify.campaign.worker.run_task", no_re_solve)
    capsys.readouterr()
    assert audit(signed, "--samples", "2") == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines == [
        "audit: FAIL signature: does not match (the store changed since it was signed)",
        f"audit: DISAGREEMENT ({signed}; nothing re-solved)",
    ]


def test_a_forged_row_is_refused_by_resume(signed, config, capsys):
    forge(signed / STORE_NAME, "lb", -1.0, 2)
    assert certify(signed, config, "--resume") == 2
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith(f"certify: error: {signed / STORE_NAME}: signature: does not match")
    assert "refusing to resume" in line


def test_an_edited_certificate_fails_the_signature(signed, capsys):
    path = signed / "certificate.json"
    path.write_text(path.read_text().replace('"certified": true', '"certified": true '))
    capsys.readouterr()
    assert audit(signed) == 1
    assert capsys.readouterr().out.splitlines()[0] == (
        "audit: FAIL signature: does not match (the certificate changed since it was signed)"
    )


def test_another_key_or_no_signature_fails(signed, capsys, monkeypatch):
    monkeypatch.setenv(signature.KEY_ENV, "another key")
    assert audit(signed) == 1
    assert "another key signed it" in capsys.readouterr().out.splitlines()[0]
    (signed / signature.SIGNATURE_NAME).unlink()
    monkeypatch.setenv(signature.KEY_ENV, KEY)
    assert audit(signed) == 1
    assert "is missing (the campaign is unsigned)" in capsys.readouterr().out.splitlines()[0]


def test_without_a_key_audit_all_re_solves_every_row_and_finds_the_forgery(
    tmp_path, config, capsys
):
    out = tmp_path / "unsigned"
    assert certify(out, config, "--samples", "24") == 0
    assert not (out / signature.SIGNATURE_NAME).exists()
    with sqlite3.connect(out / STORE_NAME) as connection:
        (index,) = connection.execute(
            "SELECT state_index FROM results WHERE status = 'ok' ORDER BY state_index DESC"
        ).fetchone()
    forge(out / STORE_NAME, "ub", 123.0, index)
    assert certify(out, config, "--samples", "24", "--resume") == 1  # digests cannot tell
    capsys.readouterr()
    assert audit(out, "--all") == 1
    lines = capsys.readouterr().out.strip().splitlines()
    resolved = next(line for line in lines if "re-solve dense" in line)
    assert resolved.startswith("audit: FAIL re-solve dense: 24 states")
    assert f"1 disagree: (fig3, state {index}): |dlb| 0, |dub| " in resolved


def test_sample_and_all_exclude_each_other(tmp_path, capsys):
    assert audit(tmp_path, "--all", "--samples", "3") == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_a_key_file(tmp_path, monkeypatch):
    key_file = tmp_path / "key"
    key_file.write_bytes(b"\x00\x01secret bytes")
    monkeypatch.delenv(signature.KEY_ENV, raising=False)
    monkeypatch.setenv(signature.KEY_FILE_ENV, str(key_file))
    assert signature.load_key() == b"\x00\x01secret bytes"


@pytest.mark.parametrize(
    ("environ", "message"),
    [
        ({signature.KEY_ENV: "a", signature.KEY_FILE_ENV: "b"}, "not both"),
        ({signature.KEY_ENV: "  "}, "the key is empty"),
        ({signature.KEY_FILE_ENV: "/nonexistent/key"}, "cannot read the key file"),
    ],
)
def test_bad_keys_are_configuration_errors(environ, message):
    with pytest.raises(ConfigError, match=message):
        signature.load_key(environ)
    assert signature.load_key({}) is None


def test_bad_key_exits_2_and_creates_nothing(tmp_path, config, capsys, monkeypatch):
    monkeypatch.setenv(signature.KEY_FILE_ENV, str(tmp_path / "missing"))
    assert certify(tmp_path / "out", config) == 2
    assert "cannot read the key file" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_an_interrupted_signed_campaign_resumes_and_a_forged_one_does_not(tmp_path):
    """The signature is renewed at every commit, so a partial store is vouched for too."""
    config = CampaignConfig(parameter_sets=(paper_claims.FIG3,), samples=8, oracles=("double",))
    key = KEY.encode()
    out = tmp_path / "run"
    run_campaign(config, out, progress=False, oracle_factory=double_factory, key=key)
    run_campaign(config, out, resume=True, progress=False, oracle_factory=double_factory, key=key)
    forge(out / STORE_NAME, "ub", 5.0, 1)
    with pytest.raises(StoreError, match="the store changed since it was signed"):
        run_campaign(
            config, out, resume=True, progress=False, oracle_factory=double_factory, key=key
        )
