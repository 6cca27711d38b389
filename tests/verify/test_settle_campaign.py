"""A certification campaign with a settle set, end to end: the settle oracles, the settling
closed form, the certificate's ``settle`` and ``settle_check``, the audit, and a campaign
whose closed form is Algorithm 3's passed off as the settling bounds."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

import core
from verify import cli
from verify.models.settle.sets import settle_parameter_sets
from verify.sets import viability as viability_set
from verify.sets.config_file import parameter_sets_to_toml

pytestmark = pytest.mark.slow

FIG4_SETTLE = settle_parameter_sets()[0]


def certify(root, samples: int) -> tuple[int, object, str]:
    """``certify --samples samples`` of ``fig4_settle`` into ``root / "out"`` (one worker, in
    this process): exit code, output directory, stdout."""
    config = root / "settle.toml"
    config.write_text(parameter_sets_to_toml([FIG4_SETTLE]), encoding="utf-8")
    out = root / "out"
    argv = ["certify", "--config", str(config), "--samples", str(samples), "--out", str(out)]
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
        code = cli.main([*argv, "--workers", "1", "--no-progress"])
    return code, out, stdout.getvalue()


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    return certify(tmp_path_factory.mktemp("settle_campaign"), 20)


def test_a_settle_set_is_certified_with_its_checks(campaign):
    code, out, stdout = campaign
    assert code == 0, stdout
    cert = json.loads((out / "certificate.json").read_text())
    assert cert["certified"] is True
    (entry,) = cert["parameter_sets"]
    assert entry["name"] == "fig4_settle" and entry["settle"] is True and entry["exact"]
    check = entry["settle_check"]
    assert check["passed"] and check["n_checked"] >= 10
    assert check["endpoints_proven"] == check["n_checked"] and check["endpoint_failures"] == 0
    for pair in cert["details"]:
        assert pair["passed"] and pair["n_compared"] >= 10 and pair["failures"] == 0
    assert "fig4_settle: settling interval on " in stdout and stdout.count(": pass") >= 1


def test_audit_agrees(campaign, capsys):
    assert cli.main(["audit", "--out", str(campaign[1]), "--no-progress"]) == 0
    assert "everything agrees" in capsys.readouterr().out


def test_algorithm_3_passed_off_as_the_settling_bounds_is_not_certified(tmp_path, monkeypatch):
    """The closed form of the settle set replaced by Algorithm 3's exact interval: the settle
    oracles disagree at the states of the boundary layer, and the exact endpoint check of
    ``settle_check`` fails there too."""
    exact = core.acc_bounds_with_info

    def algorithm_3(q, dq, limits, dt, settle=False):
        return exact(q, dq, limits, dt)

    monkeypatch.setattr(viability_set.core, "acc_bounds_with_info", algorithm_3)
    code, out, stdout = certify(tmp_path, 20)
    assert code == 1 and "certified: false" in stdout
    cert = json.loads((out / "certificate.json").read_text())
    (entry,) = cert["parameter_sets"]
    assert cert["certified"] is False and not entry["exact"]
    assert entry["settle_check"]["endpoint_failures"] > 0 and not entry["settle_check"]["passed"]
    assert all(not pair["passed"] for pair in cert["details"])
