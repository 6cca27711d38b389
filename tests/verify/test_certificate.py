"""Verdicts of the certificate (verify.certificate) on hand-made rows, and its JSON form."""

from __future__ import annotations

import json
import math

import pytest

from verify.artifacts.base import ArtifactError
from verify.artifacts.certificate import Certificate
from verify.certificate.aggregate import build_certificate
from verify.certificate.rules import evaluate_pair
from verify.certificate.summary import format_summary
from verify.parameter_set import ParameterSet
from verify.store import ResultRow

GOOD = ParameterSet("good", -0.5, 0.5, 2.0, 10.0, 0.1)
BAD = ParameterSet("bad", -0.05, 0.05, 0.5, 10.0, 0.1)
TOL = (1e-6, "because")


def row(
    i,
    *,
    viable=True,
    status="ok",
    margin=0.5,
    cf=(-1.0, 1.0),
    oracle=(-1.0, 1.0),
    outer=(-2.0, 2.0),
    name="good",
    oracle_name="socp",
) -> ResultRow:
    ok = status == "ok"
    lb, ub = oracle if ok else (math.nan, math.nan)
    return ResultRow(
        parameter_set=name,
        state_index=i,
        oracle=oracle_name,
        task_id=f"{name}#0000",
        q=0.0,
        dq=0.1 * i,
        stratum="vc_boundary",
        region=4,
        viable=viable,
        repaired=False,
        margin=margin,
        cf_lb=cf[0],
        cf_ub=cf[1],
        lb=lb,
        ub=ub,
        lb_outer=outer[0] if ok else math.nan,
        ub_outer=outer[1] if ok else math.nan,
        err_lb=abs(cf[0] - lb) if ok else math.nan,
        err_ub=abs(cf[1] - ub) if ok else math.nan,
        status=status,
        solve_time=0.5,
    )


def test_classification():
    rows = [
        row(0),  # compared, exact
        row(1, oracle=(-1.0, 1.0 - 5e-7)),  # compared, within tolerance
        row(2, viable=False, status="infeasible", margin=-0.1),  # agreed infeasible
        # borderline (interval one point, margin ~ 0): either answer is accepted
        row(3, status="infeasible", margin=1e-9, cf=(-10.0, -10.0)),
        row(4, viable=False, margin=-1e-9, cf=(-10.0, -10.0), oracle=(-10.0, -10.0)),
    ]
    e = evaluate_pair(GOOD, "socp", rows, 5, TOL, 1e-6)
    assert e.passed and e.failures == 0
    assert e.n_compared == 2 and abs(e.max_abs_err_ub - 5e-7) < 1e-15 and e.max_abs_err_lb == 0.0
    assert e.agreed_infeasible == 1
    assert e.borderline_infeasible == 1 and e.borderline_feasible == 1
    # margin 0 but a wide interval (a corner (q_max, 0)): not borderline
    corner = evaluate_pair(GOOD, "socp", [row(0, status="infeasible", margin=0.0)], 1, TOL, 1e-6)
    assert corner.false_infeasible == 1 and not corner.passed
    assert abs(e.max_gap_ub - 1.0) < 1e-6 and e.worst_ub.state_index == 1


def test_failures_and_tolerance():
    rows = [
        row(0, status="infeasible"),  # false infeasible
        row(1, viable=False, margin=-0.2),  # false feasible
        row(2, status="Maximum_Iterations_Exceeded"),  # solver failure
        row(3, oracle=(-1.0, 0.9)),  # out of tolerance
    ]
    e = evaluate_pair(GOOD, "socp", rows, 4, TOL, 1e-6)
    assert not e.passed
    assert (e.false_infeasible, e.false_feasible, e.solver_failures) == (1, 1, 1)
    assert e.failures == 3 and e.out_of_tolerance == 1
    assert e.status_counts == {"Maximum_Iterations_Exceeded": 1, "infeasible": 1, "ok": 2}
    assert e.first_failure.status == "Maximum_Iterations_Exceeded"
    # a missing row or a missing tolerance also fails
    assert not evaluate_pair(GOOD, "socp", [row(0)], 2, TOL, 1e-6).passed
    assert not evaluate_pair(GOOD, "socp", [row(0)], 1, (math.nan, "x"), 1e-6).passed


def twin_certificate(ipopt_rows, socp_rows, socp_steps=4):
    """A certificate of the set GOOD with both horizon oracles (3 states each)."""
    config = {
        "oracles": ["ipopt", "socp"],
        "boundary_slack": 1e-6,
        "oracle_options": {"good": {"ipopt": {"n_steps": 4}, "socp": {"n_steps": socp_steps}}},
    }
    rows = [
        row(r.state_index, status=r.status, oracle=(r.lb, r.ub), oracle_name="ipopt")
        for r in ipopt_rows
    ] + list(socp_rows)
    tolerances = {("good", o): TOL for o in ("ipopt", "socp")}
    strata = {"good": {"vc_boundary": 3}}
    return build_certificate(config, [GOOD], rows, tolerances, strata)


def test_a_solver_failure_is_covered_only_by_an_agreeing_twin_on_the_same_horizon():
    failed = [row(0), row(1, status="Maximum_Iterations_Exceeded"), row(2)]
    cert = twin_certificate(failed, [row(0), row(1), row(2)])
    ipopt, socp = cert.details
    assert ipopt.passed and ipopt.failures == 0
    assert (ipopt.solver_failures, ipopt.covered_by_twin) == (1, 1)
    assert [s.state_index for s in ipopt.covered_states] == [1]
    assert socp.passed and socp.covered_by_twin == 0 and cert.certified
    assert cert.oracles["ipopt"].covered_by_twin == 1
    assert "good/ipopt state 1: Maximum_Iterations_Exceeded" in format_summary(cert)
    # The twin disagrees there (out of tolerance): the failure stands, and so does the twin's.
    wrong = twin_certificate(failed, [row(0), row(1, oracle=(-1.0, 0.5)), row(2)])
    assert [e.passed for e in wrong.details] == [False, False]
    assert wrong.details[0].failures == 1 and wrong.details[0].covered_by_twin == 0
    # Both fail at the same state: neither covers the other.
    both = twin_certificate(failed, [row(0), row(1, status="optimal_inaccurate"), row(2)])
    assert [e.failures for e in both.details] == [1, 1] and not both.certified
    # A twin with another horizon solves another program: no cover.
    other = twin_certificate(failed, [row(0), row(1), row(2)], socp_steps=8)
    assert other.details[0].failures == 1 and not other.certified
    # An agreed infeasible answer of the twin covers too.
    outside = [row(0, viable=False, margin=-0.2, status="error: x")]
    cover = twin_certificate(
        [*outside, row(1), row(2)],
        [row(0, viable=False, margin=-0.2, status="infeasible"), row(1), row(2)],
    )
    assert cover.details[0].passed and cover.details[0].covered_by_twin == 1


CONFIG = {
    "oracles": ["socp", "dense"],
    "boundary_slack": 1e-6,
    "oracle_options": {
        "good": {"socp": {"n_steps": 4}, "dense": {}},
        "bad": {"socp": {"n_steps": 12}, "dense": {}},
    },
}


def certificate(rows_bad):
    rows = [row(i, oracle_name=o) for i in range(3) for o in ("dense", "socp")] + rows_bad
    tolerances = {(s, o): TOL for s in ("good", "bad") for o in ("socp", "dense")}
    strata = {"good": {"vc_boundary": 3, "corner": 0}, "bad": {"vc_boundary": 3, "corner": 0}}
    return build_certificate(CONFIG, [GOOD, BAD], rows, tolerances, strata, {"wall_time_s": 1.0})


def bad_rows(socp_rows):
    dense = [row(i, name="bad", oracle_name="dense") for i in range(3)]
    return dense + list(socp_rows)


def test_set_outside_11_is_measured_not_certified():
    socp = [
        row(0, name="bad"),
        row(1, name="bad", oracle=(-1.0, 0.7)),  # closed form admits 0.3 too much
        row(2, name="bad", status="infeasible"),  # viable by Vc, no horizon can save
    ]
    typed = certificate(bad_rows(socp))
    cert = typed.to_json()
    assert cert["certified"] is True  # only the set satisfying (11) is certified
    good, bad = cert["parameter_sets"]
    assert good["exact"] is True and good["condition_11"] is True
    assert bad["exact"] is False and bad["condition_11"] is False
    measured = bad["outside_11"]
    assert abs(measured["ub_excess"] - 0.3) < 1e-12
    assert measured["lb_excess"] == 0.0
    assert measured["no_horizon_can_save"] == 1
    assert cert["oracles"]["socp"]["n_states"] == 3  # scope: sets satisfying (11)
    assert cert["scope"] == {"certified_sets": ["good"], "measured_only_sets": ["bad"]}
    assert cert["regions"] == {"vc_boundary": 6, "corner": 0}
    assert "violates (11); exact=false" in format_summary(typed)


def test_set_outside_11_exact_when_oracle_agrees():
    cert = certificate(bad_rows([row(i, name="bad") for i in range(3)]))
    assert cert.parameter_sets[1].exact is True


def test_contract_fields_and_json(tmp_path):
    cert = certificate(bad_rows([row(i, name="bad") for i in range(3)]))
    path = cert.write(tmp_path)
    assert path.name == "certificate.json"
    back = json.loads(path.read_text())
    assert isinstance(back["certified"], bool)
    for o in back["oracles"].values():
        assert {"n_states", "max_abs_err_lb", "max_abs_err_ub", "tolerance", "failures"} <= set(o)
    for p in back["parameter_sets"]:
        assert {
            "name",
            "q_min",
            "q_max",
            "dq_max",
            "ddq_max",
            "dt",
            "condition_11",
            "exact",
        } <= set(p)
    assert isinstance(back["regions"], dict)
    assert "NaN" not in path.read_text()


def test_json_round_trip(tmp_path):
    socp = [row(0, name="bad"), row(1, name="bad", status="infeasible")]
    cert = certificate(bad_rows(socp))
    cert.write(tmp_path)
    back = Certificate.read(tmp_path)
    assert back.to_json() == cert.to_json()
    assert back.parameter_sets[1].outside_11 is not None
    assert back.parameter_set("bad").outside_11.no_horizon_can_save == 1


def test_another_schema_version_is_refused_with_the_command(tmp_path):
    data = certificate(bad_rows([])).to_json()
    data["schema_version"] = 0
    (tmp_path / "certificate.json").write_text(json.dumps(data))
    with pytest.raises(ArtifactError, match="python -m verify certify"):
        Certificate.read(tmp_path)
    with pytest.raises(ArtifactError, match="missing: run `python -m verify certify`"):
        Certificate.read(tmp_path / "elsewhere")
