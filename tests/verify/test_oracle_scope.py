"""Oracles that do not apply to a kind of set (verify.oracles.not_applicable): the campaign
leaves them out of that set, the certificate names them with the reason, and the verdicts
read the others.

The kinds of set without an oracle are made here by monkeypatching the registries (the jerk
settle sets, the real case, need the jerk settling bounds of ``core``).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from types import SimpleNamespace
from typing import ClassVar

import pytest

from tests.verify.conftest import FIG3_TOML, DoubleOracle
from verify import cli, oracles
from verify.campaign import CampaignConfig, run_campaign
from verify.certificate.summary import format_summary
from verify.models import MODELS
from verify.models.nominal.model import NominalModel
from verify.oracles import ORACLES
from verify.report.sections.certification import detail_table, oracle_table
from verify.sets.definition import ConfigError, ParameterSet
from verify.store import CampaignStore

FIG3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)
SMALL = ParameterSet("small", -1.0, 1.0, 3.0, 10.0, 0.05)
ALL = ("ipopt", "socp", "dense")
WHY = "no variant of this kind, made by the test"


def test_an_oracle_applies_exactly_where_its_model_has_a_variant():
    """The models are the single source: ``not_applicable`` is ``None`` exactly where
    ``oracle_class`` builds a class, and a one-line reason where it refuses."""
    for model in MODELS.values():
        kind = SimpleNamespace(model=model)
        for name in oracles.ORACLES:
            why = oracles.not_applicable(name, kind)
            try:
                oracles.oracle_class(name, model)
            except KeyError as error:
                assert why is not None and "\n" not in why
                assert why in str(error)
            else:
                assert why is None


def test_dense_does_not_apply_to_a_jerk_settle_set_and_says_why():
    jerk_settle = SimpleNamespace(model=MODELS["jerk settle"])
    why = oracles.not_applicable("dense", jerk_settle)
    assert why is not None and "greedy braking" in why and "settling problem" in why
    assert oracles.not_applicable("ipopt", jerk_settle) is None
    assert oracles.not_applicable("dense", FIG3) is None
    # A name no registry knows is a test double's: the factory decides, not the registry.
    assert oracles.not_applicable("double", jerk_settle) is None


def test_the_built_in_oracles_judge_the_jerk_settle_sets_without_dense():
    """The real jerk settle sets with the default oracles: dense does not apply, ipopt and
    socp do."""
    from verify.campaign import DEFAULT_ORACLES
    from verify.models.settle.sets import jerk_settle_parameter_sets

    sets = tuple(jerk_settle_parameter_sets())
    config = CampaignConfig(parameter_sets=sets, samples=30, oracles=DEFAULT_ORACLES)
    for p in sets:
        assert config.applicable(p) == ("ipopt", "socp")
        assert set(config.not_applicable(p)) == {"dense"}
        assert set(config.as_dict()["oracle_options"][p.name]) == {"ipopt", "socp"}


@pytest.fixture
def small_lacks_ipopt(monkeypatch):
    """The set ``small`` is of a registered model that has no ``ipopt``."""
    nominal = MODELS["nominal"]
    applies = nominal.applies
    monkeypatch.setattr(nominal, "applies", lambda p: applies(p) and p.name != "small")
    monkeypatch.setitem(MODELS, "scoped", ScopedModel())


class ScopedModel(NominalModel):
    """The nominal model of the set ``small`` only, without ``ipopt``."""

    name = "scoped"
    oracles: ClassVar[Mapping[str, str]] = {k: v for k, v in ORACLES.items() if k != "ipopt"}
    not_applicable: ClassVar[Mapping[str, str]] = {"ipopt": WHY}

    def applies(self, params):
        return params.name == "small"


def scoped_factory(name, params, **options):
    """The exact double, except ``ipopt`` on ``small``, which cannot be built: if the
    campaign ran it there, the set would fail."""
    broken = name == "ipopt" and params.name == "small"
    return DoubleOracle(params, "broken" if broken else "exact", **options)


def test_a_campaign_runs_only_the_applicable_oracles(tmp_path, small_lacks_ipopt):
    config = CampaignConfig(parameter_sets=(FIG3, SMALL), samples=30, oracles=ALL)
    assert config.applicable(SMALL) == ("socp", "dense")
    assert config.not_applicable(SMALL) == {"ipopt": WHY}
    assert "ipopt" not in config.as_dict()["oracle_options"]["small"]
    outcome = run_campaign(config, tmp_path, oracle_factory=scoped_factory, progress=False)
    with CampaignStore(outcome.store_path) as store:
        ran = {(r.parameter_set, r.oracle) for r in store.rows()}
    assert ran == {("fig3", o) for o in ALL} | {("small", "socp"), ("small", "dense")}

    cert = outcome.certificate
    small, fig3 = cert.parameter_set("small"), cert.parameter_set("fig3")
    assert small.not_applicable == {"ipopt": WHY} and fig3.not_applicable is None
    assert set(small.passed) == {"socp", "dense"} and small.exact and small.decided
    assert [e.oracle for e in cert.pairs("small")] == ["socp", "dense"]
    assert cert.certified
    # Each oracle's summary counts the sets it applies to.
    assert {name: o.n_sets for name, o in cert.oracles.items()} == {
        "ipopt": 1,
        "socp": 2,
        "dense": 2,
    }
    assert cert.oracles["ipopt"].n_states == fig3.n_states
    assert cert.not_applicable_to("ipopt") == ["small"]
    written = json.loads(outcome.certificate_path.read_text())
    entries = {e["name"]: e for e in written["parameter_sets"]}
    assert entries["small"]["not_applicable"] == {"ipopt": WHY}
    assert "not_applicable" not in entries["fig3"]  # optional: old certificates stay valid

    text = format_summary(cert)
    assert f"  small/ipopt: {WHY}" in text
    assert "(not applicable to 1 other sets)" in text
    rows = [r for r in detail_table(cert).rows if r[0] == "small"]
    assert [r[2] for r in rows] == ["socp", "dense", "ipopt"]
    assert rows[-1][-1] == f"not applicable: {WHY}"
    assert [r[-1] for r in oracle_table(cert).rows] == ["pass"] * 3


def test_the_verdict_reads_the_applicable_oracles(tmp_path, small_lacks_ipopt):
    def biased_dense(name, params, **options):
        """``dense`` off by 1e-3 on ``small``, as if the closed form were wrong there."""
        if name == "dense" and params.name == "small":
            return DoubleOracle(params, "biased", **options)
        return scoped_factory(name, params, **options)

    config = CampaignConfig(parameter_sets=(FIG3, SMALL), samples=30, oracles=ALL)
    cert = run_campaign(config, tmp_path, oracle_factory=biased_dense, progress=False).certificate
    small = cert.parameter_set("small")
    assert not small.exact and small.passed == {"socp": True, "dense": False}
    assert not cert.certified


def test_a_set_with_fewer_than_two_applicable_oracles_is_refused(small_lacks_ipopt):
    with pytest.raises(ConfigError, match=r"'small': 1 of the oracles .* apply to it") as error:
        CampaignConfig(parameter_sets=(FIG3, SMALL), samples=30, oracles=("ipopt", "socp"))
    assert WHY in str(error.value)
    with pytest.raises(ConfigError, match=r"'small': 0 of the oracles"):
        CampaignConfig(parameter_sets=(SMALL,), samples=30, oracles=("ipopt",))
    # One oracle asked for, and it applies: a campaign of one oracle, as before.
    assert CampaignConfig(parameter_sets=(SMALL,), samples=30, oracles=("dense",))


def test_audit_rebuilds_a_campaign_with_an_oracle_that_does_not_apply(
    tmp_path, monkeypatch, capsys
):
    """Real oracles: the nominal model without ``ipopt``; certify with all three, then
    ``audit --all`` re-solves every row and rebuilds the same certificate and verdicts."""
    nominal = MODELS["nominal"]
    registry = {k: v for k, v in oracles.ORACLES.items() if k != "ipopt"}
    monkeypatch.setattr(nominal, "oracles", registry)
    monkeypatch.setattr(nominal, "not_applicable", {"ipopt": WHY})
    config, out = tmp_path / "fig3.toml", tmp_path / "run"
    config.write_text(FIG3_TOML)
    argv = ["certify", "--out", str(out), "--config", str(config), "--samples", "20"]
    assert cli.main([*argv, "--workers", "1", "--no-progress", "--executor", "local"]) == 0
    assert f"fig3/ipopt: {WHY}" in capsys.readouterr().out
    written = json.loads((out / "certificate.json").read_text())
    assert written["parameter_sets"][0]["not_applicable"] == {"ipopt": WHY}
    assert [e["oracle"] for e in written["details"]] == ["socp", "dense"]
    assert cli.main(["audit", "--out", str(out), "--no-progress", "--all"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "audit: ok re-solve ipopt: 0 states" in "\n".join(lines)
    assert any(line.startswith("audit: ok re-solved verdicts: 2 (set, oracle)") for line in lines)
    assert lines[-1] == f"audit: everything agrees ({out})"
