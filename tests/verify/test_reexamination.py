"""Re-examination of out-of-tolerance rows: exact endpoint checks of the jerk closed form.

The references are independent of the code under test: the greedy-braking oracle's interval
(a float simulation with bisection, ``verify.models.jerk_limited.greedy``), hand sequences, and the
state where the jerk SOCP in SI units was off by 3.66e-5 rad/s^2 (Panda joint 5, seed 11).
"""

from __future__ import annotations

import dataclasses
import math
from fractions import Fraction

import numpy as np
import pytest

from core import acc_bounds, is_viable
from verify.artifacts.certificate import MIN_COMPARED
from verify.campaign import CampaignConfig, run_campaign
from verify.campaign.reexamine import endpoint_proof, reexamine
from verify.certificate.rules import OUT_OF_TOLERANCE, REEXAMINED, classify, evaluate_pair
from verify.models.jerk_limited.endpoint import (
    ExactJoint,
    admissible,
    beyond_upper_end,
    broken_limit,
)
from verify.models.jerk_limited.greedy import GreedyBrakingOracle
from verify.models.jerk_limited.model import JERK_STATE_STEPS
from verify.models.jerk_limited.sampler import sample_jerk_states
from verify.models.jerk_limited.sets import fig4_jerk_parameter_set, franka_parameter_sets
from verify.oracles import OK
from verify.sets.config_file import default_parameter_sets
from verify.store import STORE_NAME, CampaignStore, ResultRow

pytestmark = pytest.mark.slow

PANDA_5 = next(p for p in franka_parameter_sets() if p.name == "panda_joint5_jerk")
FIG4_JERK = fig4_jerk_parameter_set()
#: State 0 of ``panda_joint5_jerk`` at ``--samples 40 --seed 11`` (jerk boundary, 6.5e-6 rad
#: from q_min): a one-point interval at ~12.9383324284 rad/s^2, whose lower end the SOCP in SI
#: units put at 12.938295794809559.
STATE = (-2.8972935073740356, -0.0129617738618208, 5.438332428586911)
SI_SOCP_LB = 12.938295794809559


@pytest.fixture(scope="module")
def greedy_interval():
    r = GreedyBrakingOracle(PANDA_5).solve(*STATE)
    assert r.status == OK
    return r.lb, r.ub


def test_the_state_is_the_campaigns():
    # Two states: the set's share of --samples 40 before every set got at least twenty.
    s = sample_jerk_states(PANDA_5, 40 * JERK_STATE_STEPS // PANDA_5.stopping_steps, 11)
    assert (float(s.q[0]), float(s.dq[0]), float(s.ddq_prev[0])) == STATE


def test_jerk_socp_on_the_formerly_failing_state(greedy_interval):
    """Regression: in SI units the SOCP's lower end was 3.66e-5 below greedy braking's."""
    from verify.models.jerk_limited.socp import JerkSocpHorizonOracle

    socp = JerkSocpHorizonOracle(PANDA_5)
    r = socp.solve(*STATE)
    tol = socp.tolerance().value
    assert r.status == OK
    lb, ub = greedy_interval
    assert abs(r.lb - lb) <= tol / 100 and abs(r.ub - ub) <= tol / 100
    assert lb - SI_SOCP_LB > tol  # what the old answer missed by


def test_hand_sequences_against_every_limit():
    joint = ExactJoint.of(FIG4_JERK)  # J dt = 5, ddq_max 12, dt 0.01, q in [-2, 2]
    assert broken_limit(joint, 0.0, 0.0, 0.0, []) is None  # at rest, command 0
    # +2.5 then -2.5: velocity 0.025 then 0 again, jumps of 2.5 and 5 <= J dt.
    two = [Fraction(5, 2), Fraction(-5, 2)]
    assert broken_limit(joint, 0.0, 0.0, 0.0, two) is None
    assert broken_limit(joint, 0.0, 0.0, 0.0, [Fraction(3), Fraction(-3)]) == "jerk at step 1"
    assert broken_limit(joint, 0.0, 0.0, 10.0, two) == "jerk at step 0"
    assert broken_limit(joint, 0.0, 0.0, 0.0, [Fraction(5, 2)]) == "not at rest at the end"
    # From 1e-6 below q_max at 0.01 rad/s the joint passes q_max after 1e-4 s with a = 0.
    assert broken_limit(joint, 2.0 - 1e-6, 0.01, 0.0, [Fraction(0)]) == "q_max in step 0"
    # Braking at -2 it turns inside the step (t = 5 ms), 2.5e-5 rad beyond q - q_max = -1e-6,
    # and ends where it started: only the apex breaks the limit.
    assert broken_limit(joint, 2.0 - 1e-6, 0.01, 0.0, [Fraction(-2)]) == "q_max in step 0"
    assert broken_limit(joint, 2.0 - 1e-3, 0.01, 0.0, [Fraction(-2)]) == "not at rest at the end"


@pytest.mark.parametrize("margin", [1e-9, 1e-6, 1e-3])
def test_endpoint_checks_bracket_greedy_braking(greedy_interval, margin):
    """Inside the greedy interval by ``margin``: admissible; outside it: inadmissible."""
    lb, ub = greedy_interval
    assert beyond_upper_end(PANDA_5, *STATE, ub + margin) is not None
    assert beyond_upper_end(PANDA_5, *STATE, -(lb - margin), mirrored=True) is not None
    assert beyond_upper_end(PANDA_5, *STATE, -(lb + margin), mirrored=True) is None
    assert admissible(PANDA_5, *STATE, (lb + ub) / 2) is not None
    assert admissible(PANDA_5, *STATE, lb - margin) is None
    assert admissible(PANDA_5, *STATE, ub + margin) is None


@pytest.mark.parametrize("state", [(1.9, 1.0, 6.0), (-1.97, -0.6, 3.0), (0.0, 0.0, 0.0)])
def test_endpoint_checks_on_fig4_jerk_states(state):
    r = GreedyBrakingOracle(FIG4_JERK).solve(*state)
    lb, ub = r.lb, r.ub
    for a0 in (lb + 1e-6, (lb + ub) / 2, ub - 1e-6):
        assert admissible(FIG4_JERK, *state, a0) is not None, a0
    assert beyond_upper_end(FIG4_JERK, *state, ub + 1e-6) is not None
    assert beyond_upper_end(FIG4_JERK, *state, -(lb - 1e-6), mirrored=True) is not None


def _row(oracle: str, cf: tuple[float, float], answer: tuple[float, float]) -> ResultRow:
    return ResultRow(
        parameter_set=PANDA_5.name,
        state_index=0,
        oracle=oracle,
        task_id="t",
        state=dict(zip(("q", "dq", "ddq_prev"), STATE, strict=True)),
        stratum="jerk_boundary",
        region=0,
        viable=True,
        repaired=False,
        margin=0.0,
        cf_lb=cf[0],
        cf_ub=cf[1],
        lb=answer[0],
        ub=answer[1],
        lb_outer=math.nan,
        ub_outer=math.nan,
        err_lb=abs(cf[0] - answer[0]),
        err_ub=abs(cf[1] - answer[1]),
        status=OK,
        solve_time=0.0,
    )


TOL = {"socp": 3e-5, "ipopt": 1e-5, "dense": 1e-6}


def _kinds(rows):
    return {
        r.oracle: classify(PANDA_5, r, TOL[r.oracle], boundary_slack=0.0)
        for r in reexamine(PANDA_5, rows, TOL)
    }


def test_a_forged_answer_beyond_the_tolerance_is_reexamined(greedy_interval):
    cf = greedy_interval  # the closed form, right
    rows = [
        _row("socp", cf, (SI_SOCP_LB, cf[1])),  # the old SI answer, 3.66e-5 too low
        _row("ipopt", cf, cf),
        _row("dense", cf, cf),
    ]
    out = reexamine(PANDA_5, rows, TOL)
    assert out[0].reexamined.startswith("endpoint: lb: ")
    assert "inadmissible, greedy braking crosses the position limit" in out[0].reexamined
    assert [r.reexamined for r in out[1:]] == ["", ""]
    assert _kinds(rows)["socp"] == REEXAMINED
    verdict = evaluate_pair(PANDA_5, "socp", out[:1], 1, (3e-5, "t"), 0.0, samples=40)
    assert verdict.agrees and verdict.reexamined == 1 and verdict.n_compared == 0
    assert verdict.reexamined_states[0].proof == out[0].reexamined
    # An answer narrower than the closed form: a command inside is shown admissible.
    narrow = reexamine(PANDA_5, [_row("socp", cf, (cf[0], cf[1] - 1e-4)), *rows[1:]], TOL)
    assert "admissible, a continuation of" in narrow[0].reexamined


def test_a_wrong_closed_form_still_fails(greedy_interval):
    """The closed form 1e-4 off the truth, two oracles forged to agree with it, the third
    right: no proof exists, the row stays out of tolerance and the pair fails."""
    truth = greedy_interval
    for shift in (1e-4, -1e-4):
        wrong = (truth[0] + shift, truth[1] + shift)
        rows = [
            _row("socp", wrong, truth),
            _row("ipopt", wrong, wrong),
            _row("dense", wrong, wrong),
        ]
        out = reexamine(PANDA_5, rows, TOL)
        assert out[0].reexamined == ""
        assert _kinds(rows)["socp"] == OUT_OF_TOLERANCE
        verdict = evaluate_pair(PANDA_5, "socp", out[:1], 1, (3e-5, "t"), 0.0, samples=40)
        assert not verdict.agrees
        assert endpoint_proof(PANDA_5, rows[0], 3e-5) == ""


def test_no_reexamination_unless_the_others_agree(greedy_interval):
    cf = greedy_interval
    bad = (SI_SOCP_LB, cf[1])
    rows = [_row("socp", cf, bad), _row("ipopt", cf, bad), _row("dense", cf, cf)]
    assert [r.reexamined for r in reexamine(PANDA_5, rows, TOL)] == ["", "", ""]
    failed = dataclasses.replace(rows[2], status="error: x", err_lb=math.nan, err_ub=math.nan)
    rows = [_row("socp", cf, bad), failed]
    assert [r.reexamined for r in reexamine(PANDA_5, rows, TOL)] == ["", ""]
    assert reexamine(PANDA_5, rows[:1], TOL)[0].reexamined == ""  # no other oracle


class ShiftedGreedy(GreedyBrakingOracle):
    """Greedy braking with its lower end moved by ``shift`` (a forged oracle answer)."""

    def __init__(self, params, shift: float) -> None:
        super().__init__(params)
        self.shift = shift

    def solve(self, *state):
        r = super().solve(*state)
        return dataclasses.replace(r, lb=r.lb + self.shift) if r.status == OK else r


def shifted_factory(name, params, **options):
    """``forged``: the lower end 1e-4 too low (beyond its tolerance); ``greedy``: honest."""
    return ShiftedGreedy(params, -1e-4 if name == "forged" else 0.0)


def test_a_campaign_records_and_counts_the_reexamination(tmp_path):
    cfg = CampaignConfig(
        parameter_sets=(PANDA_5,), samples=40, seed=11, oracles=("forged", "greedy")
    )
    outcome = run_campaign(cfg, tmp_path, oracle_factory=shifted_factory, progress=False)
    cert = outcome.certificate
    assert cert.certified
    forged = next(e for e in cert.details if e.oracle == "forged")
    # Every viable state's forged lower end is beyond the tolerance and proven wrong, and the
    # proofs are the pair's evidence (no state was compared within the tolerance).
    viable = forged.n_states - forged.agreed_infeasible - forged.agreed_empty
    assert forged.reexamined == viable >= MIN_COMPARED and forged.n_compared == 0
    assert forged.out_of_tolerance == 0
    assert cert.oracles["forged"].reexamined == forged.reexamined
    with CampaignStore(tmp_path / STORE_NAME) as store:
        rows = [r for r in store.rows() if r.oracle == "forged" and r.reexamined]
        stored = {r.state_index: r.reexamined for r in rows}
    assert stored == {r.state.state_index: r.proof for r in forged.reexamined_states}
    assert all(proof.startswith("endpoint: lb: ") for proof in stored.values())


#: A nominal set (problem (4), no jerk limit) and a state 5 cm from q_max at 1 rad/s, where
#: Algorithm 3's upper bound is the position constraint's (it must already brake).
FIG4 = next(p for p in default_parameter_sets() if p.name == "fig4")
NOMINAL_STATE = (1.95, 1.0)


def _nominal_row(oracle: str, cf: tuple[float, float], answer: tuple[float, float]) -> ResultRow:
    row = _row(oracle, cf, answer)
    return dataclasses.replace(
        row, parameter_set=FIG4.name, state=dict(zip(("q", "dq"), NOMINAL_STATE, strict=True))
    )


def test_a_nominal_sets_endpoints_are_reexamined_exactly_too():
    """Problem (4) is the jerk model with the whole acceleration range as jerk step: a forged
    answer beyond the tolerance is proven wrong against Algorithm 3, a shifted closed form is
    not proven, and a robust set is never re-examined."""
    lb, ub = (
        float(x[0])
        for x in acc_bounds([NOMINAL_STATE[0]], [NOMINAL_STATE[1]], FIG4.limits, FIG4.dt)
    )
    assert -12.0 < ub < 0.0  # braking toward q_max: a binding kinematic constraint
    cf = (lb, ub)
    for forged in ((lb, ub - 1e-4), (lb, ub + 1e-4), (lb - 1e-4, ub)):
        rows = [_nominal_row("socp", cf, forged), _nominal_row("ipopt", cf, cf)]
        out = reexamine(FIG4, rows, TOL)
        assert out[0].reexamined.startswith("endpoint: "), forged
        assert out[1].reexamined == ""
    for shift in (1e-4, -1e-4):
        wrong = (lb, ub + shift)
        rows = [_nominal_row("socp", wrong, cf), _nominal_row("ipopt", wrong, wrong)]
        assert reexamine(FIG4, rows, TOL)[0].reexamined == ""
    robust = dataclasses.replace(FIG4, name="fig4_robust", accel_error=0.5)
    rows = [_nominal_row("socp", cf, (lb, ub - 1e-4)), _nominal_row("ipopt", cf, cf)]
    assert endpoint_proof(robust, rows[0], TOL["socp"]) == ""


@pytest.mark.parametrize("name", ["fig3", "fig4"])
def test_exact_checks_bracket_algorithm_3_on_viable_states(name):
    """Algorithm 3's ends, under (11), within 1e-6 of the exact problem (4): beyond each end
    by 1e-6 a command is proven inadmissible, inside it by 1e-6 proven admissible."""
    params = next(p for p in default_parameter_sets() if p.name == name)
    rng = np.random.default_rng(7)
    q = rng.uniform(params.q_min, params.q_max, 200)
    dq = rng.uniform(-params.dq_max, params.dq_max, 200)
    keep = is_viable(q[:, None], dq[:, None], params.limits)[:, 0]
    lb, ub = (x[:, 0] for x in acc_bounds(q[:, None], dq[:, None], params.limits, params.dt))
    checked = 0
    for i in np.flatnonzero(keep & (ub - lb > 1e-5))[:40]:
        state = (float(q[i]), float(dq[i]), 0.0)
        assert beyond_upper_end(params, *state, float(ub[i]) + 1e-6) is not None
        assert beyond_upper_end(params, *state, -(float(lb[i]) - 1e-6), mirrored=True)
        assert admissible(params, *state, float(ub[i]) - 1e-6) is not None
        assert admissible(params, *state, float(lb[i]) + 1e-6) is not None
        checked += 1
    assert checked >= 20
