"""``python -m verify certify`` end to end (verify.commands.certify)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import verify.campaign
import verify.commands
import verify.oracles
from tests.verify.conftest import FIG3_TOML, double_factory
from verify import cli

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]

TINY = (
    FIG3_TOML
    + """
[[parameter_sets]]
name = "violates_11"
q_min = -0.05
q_max = 0.05
dq_max = 0.5
ddq_max = 10.0
dt = 0.1
"""
)


@pytest.fixture
def cli_with_doubles(monkeypatch):
    """``cli.main`` with only the certify command and the doubles as the oracle registry."""
    monkeypatch.setattr(
        verify.commands, "COMMANDS", {"certify": verify.commands.COMMANDS["certify"]}
    )
    monkeypatch.setattr(verify.campaign.worker, "build_oracle", double_factory)
    monkeypatch.setitem(verify.oracles.ORACLES, "flaky", "tests.verify.conftest:double_factory")
    return cli.main


@pytest.fixture
def tiny(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    return path


def certify(main, tmp_path, tiny, *extra, samples=20):
    argv = ["certify", "--out", str(tmp_path / "out"), "--config", str(tiny)]
    return main([*argv, "--samples", str(samples), "--workers", "1", "--no-progress", *extra])


def test_end_to_end_with_doubles(cli_with_doubles, tmp_path, tiny, capsys):
    assert certify(cli_with_doubles, tmp_path, tiny) == 0
    out = capsys.readouterr().out
    assert "certified: true" in out and "violates_11" in out
    cert = json.loads((tmp_path / "out" / "certificate.json").read_text())
    assert cert["certified"] is True
    assert set(cert["oracles"]) == {"ipopt", "socp", "dense"}
    assert [p["name"] for p in cert["parameter_sets"]] == ["fig3", "violates_11"]
    assert cert["parameter_sets"][1]["oracle_options"]["ipopt"] == {"n_steps": 12}
    assert sum(cert["regions"].values()) == 40
    assert (tmp_path / "out" / "campaign.sqlite").is_file()
    # resume of a finished run redoes nothing and certifies the same
    assert certify(cli_with_doubles, tmp_path, tiny, "--resume") == 0
    captured = capsys.readouterr()
    assert "resume: 2 of 2 tasks already complete" in captured.err
    assert "(2 tasks, 2 resumed" in captured.out


def test_too_few_compared_states_is_not_certified_and_says_how_to_get_more(
    cli_with_doubles, tmp_path, tiny, capsys
):
    """6 states per set: the exact doubles agree everywhere, but no pair compared the 10
    states it needs; each says how many it compared and the --samples that would do."""
    assert certify(cli_with_doubles, tmp_path, tiny, samples=6) == 1
    captured = capsys.readouterr()
    assert (
        "certify: 2 parameter set(s), 12 states: 6 on each of 2 nominal set(s) (--samples 6)"
        in (captured.err)
    )
    cert = json.loads((tmp_path / "out" / "certificate.json").read_text())
    assert cert["certified"] is False
    for pair in cert["details"]:
        assert pair["agrees"] and not pair["passed"] and pair["n_compared"] < 10
        assert pair["samples_needed"] > 6
        assert pair["reason"] == (
            f"{pair['n_compared']} compared states, at least 10 needed: "
            f"raise --samples to {pair['samples_needed']}"
        )
        if pair["condition_11"]:
            assert f"  fig3/{pair['oracle']}: {pair['reason']}" in captured.out
    fig3 = [line for line in captured.out.splitlines() if line.startswith("fig3 ")]
    assert len(fig3) == 3 and all(line.endswith("too few") for line in fig3)
    totals = [line for line in captured.out.splitlines() if " compared) on 1 sets " in line]
    assert len(totals) == 3 and all(line.endswith(": too few") for line in totals)
    assert "certified: false" in captured.out
    # The suggested --samples does give every pair enough compared states.
    needed = max(pair["samples_needed"] for pair in cert["details"] if pair["condition_11"])
    assert certify(cli_with_doubles, tmp_path, tiny, "--force", samples=needed) == 0


def test_not_certified_exits_1(cli_with_doubles, tmp_path, tiny, capsys):
    assert certify(cli_with_doubles, tmp_path, tiny, "--oracles", "flaky") == 1
    assert "certified: false" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--scheduler", "tcp://127.0.0.1:8786"], "only meaningful with --executor dask"),
        (["--oracles", "nope"], "unknown oracle(s) ['nope']"),
        (["--samples", "0"], "argument --samples: must be >= 1"),
        (["--samples", "1000000000000"], "--samples must be between 1 and 100000, got "),
    ],
)
def test_errors_exit_2(cli_with_doubles, tmp_path, tiny, capsys, extra, message):
    assert certify(cli_with_doubles, tmp_path, tiny, *extra) == 2
    assert message in capsys.readouterr().err


def test_bad_config_and_resume_mismatch(cli_with_doubles, tmp_path, tiny, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.replace("dq_max = 2.0", "dq_max = -2.0"))
    assert certify(cli_with_doubles, tmp_path, bad) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "parameter_sets[0] (name 'fig3')" in err and "dq_max" in err
    assert certify(cli_with_doubles, tmp_path, tiny) == 0
    assert certify(cli_with_doubles, tmp_path, tiny, "--resume", "--seed", "3") == 2
    assert "seed: stored 0, requested 3" in capsys.readouterr().err


def test_real_cli_tiny_campaign(tmp_path, tiny):
    one = tmp_path / "one.toml"
    one.write_text(FIG3_TOML)
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "verify",
            "certify",
            "--out",
            str(tmp_path / "out"),
            "--config",
            str(one),
            "--samples",
            "20",
            "--workers",
            "1",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    cert = json.loads((tmp_path / "out" / "certificate.json").read_text())
    assert cert["certified"] is True
