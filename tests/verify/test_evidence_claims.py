"""Claims judged on a certificate decide nothing on too few compared states: the exactness
claim and the claims about the sets outside (11) and outside the jerk condition say "not
enough evidence" on a thin sample, and a counterexample decides however thin."""

from __future__ import annotations

from tests.verify.certificate_rows import row
from verify.artifacts.certificate import MIN_COMPARED
from verify.certificate.aggregate import build_certificate
from verify.certificate.summary import format_summary
from verify.claims import paper as paper_claims
from verify.formatting import UNDECIDED
from verify.models.jerk_limited import claims as jerk_claims
from verify.models.jerk_limited.sets import jerk_violating_parameter_set
from verify.sets.definition import ParameterSet

GOOD = ParameterSet("good", -0.5, 0.5, 2.0, 10.0, 0.1)
BAD = ParameterSet("bad", -0.05, 0.05, 0.5, 10.0, 0.1)
JERK = jerk_violating_parameter_set()
TOL = (1e-6, "because")


def certificate(states: dict[ParameterSet, list]):
    """Each set with its hand-made SOCP rows (one per state)."""
    n = max(len(rows) for rows in states.values())
    config = {
        "samples": n,
        "oracles": ["socp"],
        "boundary_slack": 1e-6,
        "oracle_options": {p.name: {"socp": {"n_steps": 4}} for p in states},
    }
    rows = [r for rows in states.values() for r in rows]
    tolerances = {(p.name, "socp"): TOL for p in states}
    strata = {p.name: {"vc_boundary": len(rows)} for p, rows in states.items()}
    return build_certificate(config, list(states), rows, tolerances, strata)


def agreeing(params: ParameterSet, n: int) -> list:
    return [row(i, name=params.name) for i in range(n)]


def judge(claims, judge_function, cert) -> str:
    (claim,) = [c for c in claims if c.judge is judge_function]
    return claim.verdict(paper_claims.Evidence(certificate=cert)).verdict


def exact_verdict(cert) -> str:
    return judge(paper_claims.CLAIMS, paper_claims._exact, cert)


def outside_11_verdict(cert) -> str:
    return judge(paper_claims.CLAIMS, paper_claims._outside_11, cert)


def outside_jerk_verdict(cert) -> str:
    return judge(jerk_claims.CLAIMS, jerk_claims._outside_jerk_condition, cert)


def test_exactness_on_too_few_states_is_undecided():
    assert exact_verdict(certificate({GOOD: agreeing(GOOD, 3)})) == UNDECIDED
    assert exact_verdict(certificate({GOOD: agreeing(GOOD, MIN_COMPARED)})) == "reproduced"
    # A disagreement is a failure however few states were compared.
    wrong = [*agreeing(GOOD, 2), row(2, status="infeasible")]
    assert exact_verdict(certificate({GOOD: wrong})) == "not reproduced"


def test_agreement_outside_11_on_too_few_states_is_undecided():
    assert outside_11_verdict(certificate({BAD: agreeing(BAD, 3)})) == UNDECIDED
    many = certificate({BAD: agreeing(BAD, MIN_COMPARED)})
    assert outside_11_verdict(many) == "not reproduced"
    # The closed form admits 0.3 too much at one of three states: not exact, reproduced.
    counterexample = [*agreeing(BAD, 2), row(2, name="bad", oracle=(-1.0, 0.7))]
    assert outside_11_verdict(certificate({BAD: counterexample})) == "reproduced"


def test_the_jerk_set_outside_its_condition_has_its_own_claim():
    """``all --quick`` used to turn 3 agreeing states of violates_jerk into "not reproduced"
    for the claim about (11), which is no jerk set's condition."""
    robust = ParameterSet("robust", -2.0, 2.0, 2.0, 12.0, 0.01, accel_error=0.6)
    cert = certificate(
        {BAD: agreeing(BAD, MIN_COMPARED), JERK: agreeing(JERK, 3), robust: agreeing(robust, 3)}
    )
    assert cert.parameter_set("violates_jerk").condition == "the jerk condition"
    assert cert.parameter_set("bad").condition == "(11)"
    assert cert.parameter_set("robust").condition == "the robust condition"
    printed = format_summary(cert)
    assert "bad: violates (11); exact=true on 10 compared states (ub" in printed
    assert (
        "violates_jerk: violates the jerk condition; exact=true on 3 compared states (too few "
        "to decide, at least 10 needed: raise --samples to 11)"
    ) in printed
    assert "violates (11)" not in printed.split("violates_jerk:")[1]
    assert outside_jerk_verdict(cert) == UNDECIDED
    assert outside_11_verdict(cert) == "not reproduced"  # judged on `bad` alone
    jerk_off = [*agreeing(JERK, 2), row(2, name="violates_jerk", oracle=(-1.0, 0.7))]
    assert outside_jerk_verdict(certificate({JERK: jerk_off})) == "reproduced"
    assert outside_11_verdict(certificate({JERK: jerk_off})) == "not measured"
