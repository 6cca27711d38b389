"""Verdicts of the certificate (verify.certificate) on hand-made rows, and its JSON form."""

from __future__ import annotations

import json
import math

import pytest

from tests.verify.certificate_rows import row
from verify.artifacts.base import ArtifactError
from verify.artifacts.certificate import MIN_COMPARED, Certificate
from verify.certificate.aggregate import build_certificate
from verify.certificate.rules import evaluate_pair
from verify.certificate.summary import format_summary
from verify.sets.definition import ParameterSet

GOOD = ParameterSet("good", -0.5, 0.5, 2.0, 10.0, 0.1)
BAD = ParameterSet("bad", -0.05, 0.05, 0.5, 10.0, 0.1)
TOL = (1e-6, "because")


def test_classification():
    rows = [
        row(0),  # compared, exact
        row(1, oracle=(-1.0, 1.0 - 5e-7)),  # compared, within tolerance
        row(2, viable=False, status="infeasible", margin=-0.1),  # agreed infeasible
        # borderline (interval one point, margin ~ 0): either answer is accepted
        row(3, status="infeasible", margin=1e-9, cf=(-10.0, -10.0)),
        row(4, viable=False, margin=-1e-9, cf=(-10.0, -10.0), oracle=(-10.0, -10.0)),
    ]
    e = evaluate_pair(GOOD, "socp", rows, 5, TOL, 1e-6, samples=5)
    assert e.agrees and e.failures == 0
    # Two compared states agree, but that is too few to pass: at the same share of compared
    # states (2 of 5) a nominal set needs 25 states, i.e. --samples 25.
    assert not e.passed and not e.enough_evidence and e.samples_needed == 25
    assert e.reason == "2 compared states, at least 10 needed: raise --samples to 25"
    assert e.n_compared == 2 and abs(e.max_abs_err_ub - 5e-7) < 1e-15 and e.max_abs_err_lb == 0.0
    assert e.agreed_infeasible == 1
    assert e.borderline_infeasible == 1 and e.borderline_feasible == 1
    # margin 0 but a wide interval (a corner (q_max, 0)): not borderline
    corner = evaluate_pair(
        GOOD, "socp", [row(0, status="infeasible", margin=0.0)], 1, TOL, 1e-6, samples=1
    )
    assert corner.false_infeasible == 1 and not corner.passed and not corner.agrees
    assert abs(e.max_gap_ub - 1.0) < 1e-6 and e.worst_ub.state_index == 1


def test_failures_and_tolerance():
    rows = [
        row(0, status="infeasible"),  # false infeasible
        row(1, viable=False, margin=-0.2),  # false feasible
        row(2, status="Maximum_Iterations_Exceeded"),  # solver failure
        row(3, oracle=(-1.0, 0.9)),  # out of tolerance
    ]
    e = evaluate_pair(GOOD, "socp", rows, 4, TOL, 1e-6, samples=4)
    assert not e.passed and not e.agrees
    assert (e.false_infeasible, e.false_feasible, e.solver_failures) == (1, 1, 1)
    assert e.failures == 3 and e.out_of_tolerance == 1
    assert e.status_counts == {"Maximum_Iterations_Exceeded": 1, "infeasible": 1, "ok": 2}
    assert e.first_failure.status == "Maximum_Iterations_Exceeded"
    # a missing row or a missing tolerance also fails
    assert not evaluate_pair(GOOD, "socp", [row(0)], 2, TOL, 1e-6, samples=2).agrees
    assert not evaluate_pair(GOOD, "socp", [row(0)], 1, (math.nan, "x"), 1e-6, samples=1).agrees


def test_a_pair_passes_on_enough_compared_states_only():
    """Agreement on MIN_COMPARED compared states passes; one fewer, or none, does not."""
    enough = [row(i) for i in range(MIN_COMPARED)]
    passed = evaluate_pair(GOOD, "socp", enough, MIN_COMPARED, TOL, 1e-6, samples=MIN_COMPARED)
    assert passed.passed and passed.reason is None and passed.samples_needed is None
    short = evaluate_pair(GOOD, "socp", enough[1:], MIN_COMPARED - 1, TOL, 1e-6, samples=9)
    assert short.agrees and not short.passed and short.samples_needed == 10
    # No state compared (all outside the kernel and agreed infeasible): no pass, and the
    # suggestion is more than twice as many states.
    outside = [row(i, viable=False, margin=-0.1, status="infeasible") for i in range(4)]
    none = evaluate_pair(GOOD, "socp", outside, 4, TOL, 1e-6, samples=4)
    assert none.n_compared == 0 and none.agrees and not none.passed
    assert none.samples_needed == 20 and "0 compared states" in none.reason


#: States added to the three of a hand-made pair so that it compares enough to pass.
PAD = range(3, 3 + MIN_COMPARED)


def twin_certificate(ipopt_rows, socp_rows, socp_steps=4):
    """A certificate of the set GOOD with both horizon oracles (3 states each, then PAD)."""
    config = {
        "samples": 3 + len(PAD),
        "oracles": ["ipopt", "socp"],
        "boundary_slack": 1e-6,
        "oracle_options": {"good": {"ipopt": {"n_steps": 4}, "socp": {"n_steps": socp_steps}}},
    }
    rows = [
        row(r.state_index, status=r.status, oracle=(r.lb, r.ub), oracle_name="ipopt")
        for r in [*ipopt_rows, *map(row, PAD)]
    ] + [*socp_rows, *map(row, PAD)]
    tolerances = {("good", o): TOL for o in ("ipopt", "socp")}
    strata = {"good": {"vc_boundary": 3 + len(PAD)}}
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
    "samples": 3 + len(PAD),
    "oracles": ["socp", "dense"],
    "boundary_slack": 1e-6,
    "oracle_options": {
        "good": {"socp": {"n_steps": 4}, "dense": {}},
        "bad": {"socp": {"n_steps": 12}, "dense": {}},
    },
}


def certificate(rows_bad, n_bad=3):
    """GOOD with 3 + len(PAD) agreeing states, BAD (outside (11)) with ``n_bad``."""
    good = range(3 + len(PAD))
    rows = [row(i, oracle_name=o) for i in good for o in ("dense", "socp")] + rows_bad
    tolerances = {(s, o): TOL for s in ("good", "bad") for o in ("socp", "dense")}
    strata = {
        "good": {"vc_boundary": len(good), "corner": 0},
        "bad": {"vc_boundary": n_bad, "corner": 0},
    }
    return build_certificate(CONFIG, [GOOD, BAD], rows, tolerances, strata, {"wall_time_s": 1.0})


def bad_rows(socp_rows, n_bad=3):
    dense = [row(i, name="bad", oracle_name="dense") for i in range(n_bad)]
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
    assert cert["oracles"]["socp"]["n_states"] == 13  # scope: sets satisfying (11)
    assert cert["scope"] == {"certified_sets": ["good"], "measured_only_sets": ["bad"]}
    assert cert["regions"] == {"vc_boundary": 16, "corner": 0}
    # A counterexample decides, however few states were compared (2 here).
    assert bad["exact_support"] == 2 and typed.parameter_set("bad").decided
    assert "violates (11); exact=false on 2 compared states (ub" in format_summary(typed)


def test_set_outside_11_exact_when_oracle_agrees():
    """Agreement outside (11) on 3 compared states decides nothing; on MIN_COMPARED it does."""
    thin = certificate(bad_rows([row(i, name="bad") for i in range(3)]))
    bad = thin.parameter_sets[1]
    assert bad.exact is True and bad.exact_support == 3 and not bad.decided
    # The hand-made set has 3 states where --samples 13 would give 13: the suggestion is
    # never below the current --samples + 1.
    assert (
        "bad: violates (11); exact=true on 3 compared states (too few to decide, at least 10 "
        "needed: raise --samples to 14)" in format_summary(thin)
    )
    n = MIN_COMPARED
    enough = certificate(bad_rows([row(i, name="bad") for i in range(n)], n), n)
    assert enough.parameter_sets[1].exact_support == n and enough.parameter_sets[1].decided


def test_no_row_passes_with_no_state_compared():
    """The SOCP answers every state, but each is outside the kernel (agreed infeasible): the
    pair compared 0 states, its row says so and does not read "pass", and nothing is
    certified."""
    n = 3 + len(PAD)
    outside = [
        row(i, viable=False, margin=-0.1, status="infeasible", oracle_name=o)
        for i in range(n)
        for o in ("socp", "dense")
    ]
    config = {**CONFIG, "oracle_options": {"good": CONFIG["oracle_options"]["good"]}}
    strata = {"good": {"outside": n}}
    cert = build_certificate(
        config, [GOOD], outside, {("good", o): TOL for o in ("socp", "dense")}, strata
    )
    socp = cert.pairs("good")[0]
    assert socp.n_compared == 0 and socp.agrees and not socp.passed and not cert.certified
    table = format_summary(cert)
    (line,) = [x for x in table.splitlines() if x.startswith("good") and " socp " in x]
    assert line.split()[3:5] == [str(n), "0"] and line.endswith("too few")
    assert "  good/socp: 0 compared states, at least 10 needed: raise --samples to 26" in table
    assert "certified: false" in table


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
            "exact_support",
        } <= set(p)
    for d in back["details"]:
        assert {"n_compared", "passed", "agrees", "enough_evidence", "reason"} <= set(d)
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
