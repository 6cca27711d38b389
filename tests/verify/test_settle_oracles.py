"""The settle oracles against the settling bounds, independently, and the checks of a settle
set's closed form (verify.certificate.settle_check) against a forged one."""

import math
from dataclasses import replace

import numpy as np
import pytest

import core
import core.calculator
from verify.campaign.rows import closed_form
from verify.certificate.settle_check import settle_check
from verify.models.settle.dense import shortest_stop
from verify.models.settle.sets import settle_parameter_sets
from verify.oracles import INFEASIBLE, build_oracle
from verify.sampling.budget import campaign_states
from verify.store import ResultRow

FIG4_SETTLE = settle_parameter_sets()[0]
ORACLES = ("ipopt", "socp", "dense")


def test_the_simulated_stop_is_the_interpolant_of_the_braking_distance():
    """D(w) = dt ((m + 1/2) w - B dt m (m + 1) / 2), m = ceil(w / (B dt)) - 1: the piecewise
    linear interpolant of w^2 / (2 B) at the knots w = m B dt (exact there)."""
    brake, dt = 12.0, 0.01
    w = np.concatenate([np.random.default_rng(0).uniform(0.0, 2.0, 200), [0.12, 0.6, 1.2]])
    m = np.ceil(w / (brake * dt)) - 1
    expected = dt * ((m + 0.5) * w - brake * dt * m * (m + 1) / 2)
    assert shortest_stop(w, brake, dt) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    knots = np.array([0.12, 0.6, 1.2])
    assert shortest_stop(knots, brake, dt) == pytest.approx(knots**2 / (2 * brake), rel=1e-12)
    assert shortest_stop(np.array([-1.0, 0.0]), brake, dt).tolist() == [0.0, 0.0]


@pytest.fixture(scope="module")
def fig4_states():
    sample = campaign_states(FIG4_SETTLE, 24, 0)
    return sample, closed_form(sample)


def test_the_oracles_agree_with_the_settling_bounds_without_calling_them(fig4_states, monkeypatch):
    sample, cf = fig4_states

    def refuse(*args, **kwargs):
        raise AssertionError("an oracle called the closed form")

    monkeypatch.setattr(core.calculator.BoundsCalculator, "terms", refuse)
    monkeypatch.setattr(core.calculator.BoundsCalculator, "__call__", refuse)
    for name in ORACLES:
        oracle = build_oracle(name, FIG4_SETTLE)
        assert oracle.name == f"settle_{name}"
        tol = oracle.tolerance().value
        compared = 0
        for i in range(len(sample)):
            result = oracle.solve(float(sample.q[i]), float(sample.dq[i]))
            if cf.viable[i] and not cf.repaired[i]:
                assert result.ok, (name, i, result.status)
                assert abs(result.lb - cf.lb[i]) <= tol and abs(result.ub - cf.ub[i]) <= tol
                compared += 1
            else:
                assert result.status == INFEASIBLE, (name, i, result)
        assert compared >= 10
    monkeypatch.undo()
    # The states tell the settling bounds from Algorithm 3's: on several, the exact interval
    # is wider than the oracles' by far more than their tolerances.
    lb3, ub3 = core.acc_bounds(sample.q[:, None], sample.dq[:, None], FIG4_SETTLE.limits, 0.01)
    wider = (cf.viable & ~cf.repaired) & ((ub3[:, 0] - cf.ub > 1e-3) | (cf.lb - lb3[:, 0] > 1e-3))
    assert wider.sum() >= 3


def rows_of(sample, cf, lb=None, ub=None):
    lb = cf.lb if lb is None else lb
    ub = cf.ub if ub is None else ub
    return [
        ResultRow(
            parameter_set=sample.params.name,
            state_index=i,
            oracle="dense",
            task_id="t",
            state={"q": float(sample.q[i]), "dq": float(sample.dq[i])},
            stratum=sample.stratum[i],
            region=0,
            viable=bool(cf.viable[i]),
            repaired=bool(cf.repaired[i]),
            margin=float(cf.margin[i]),
            cf_lb=float(lb[i]),
            cf_ub=float(ub[i]),
            lb=math.nan,
            ub=math.nan,
            lb_outer=math.nan,
            ub_outer=math.nan,
            err_lb=math.nan,
            err_ub=math.nan,
            status="ok",
            solve_time=0.0,
        )
        for i in range(len(sample))
    ]


def test_the_settle_check_passes_the_settling_bounds(fig4_states):
    sample, cf = fig4_states
    check = settle_check(FIG4_SETTLE, rows_of(sample, cf))
    assert check.passed and check.n_checked >= 10
    assert check.endpoints_proven == check.n_checked and check.max_inclusion_excess <= 0.0


def test_algorithm_3_passed_off_as_the_settling_bound_is_caught(fig4_states):
    """Near the limit, Algorithm 3's exact interval admits commands from which no stop at a
    sample without reversing exists: the exact endpoint check finds them."""
    sample, cf = fig4_states
    lb3, ub3 = core.acc_bounds(sample.q[:, None], sample.dq[:, None], FIG4_SETTLE.limits, 0.01)
    check = settle_check(FIG4_SETTLE, rows_of(sample, cf, lb3[:, 0], ub3[:, 0]))
    assert not check.passed and check.endpoint_failures >= 3
    assert check.inclusion_failures == 0  # inside the exact interval: only the inner check sees it
    assert "not within" in check.first_failure


def test_a_settling_bound_beyond_the_exact_interval_is_caught(fig4_states):
    sample, cf = fig4_states
    rows = rows_of(sample, cf)
    i = next(k for k, r in enumerate(rows) if r.viable and not r.repaired and r.cf_ub < 11.0)
    rows[i] = replace(rows[i], cf_ub=rows[i].cf_ub + 0.5)
    check = settle_check(FIG4_SETTLE, rows)
    assert not check.passed and check.inclusion_failures == 1 and check.endpoint_failures == 1


def test_the_jerk_settle_programs_keep_the_jerk_window():
    """On a jerk set, the settling programs are the jerk programs with velocities of one
    sign: after the command -10 rad/s^2 (jerk step 5 rad/s^2 at 10 ms), a_0 is within
    [-15, -5] and the acceleration limit; far from the limits that is the whole interval."""
    from verify.models.jerk_limited.sets import fig4_jerk_parameter_set
    from verify.models.settle.ipopt import SettleJerkIpoptHorizonOracle
    from verify.models.settle.socp import SettleJerkSocpHorizonOracle

    params = fig4_jerk_parameter_set()
    for cls in (SettleJerkIpoptHorizonOracle, SettleJerkSocpHorizonOracle):
        result = cls(params).solve(1.0, 0.5, -10.0)
        assert result.ok
        assert result.lb == pytest.approx(-12.0, abs=1e-6)
        assert result.ub == pytest.approx(-5.0, abs=1e-6)


def test_the_settle_registry():
    from verify.oracles import oracle_class

    assert oracle_class("socp", "settle").name == "settle_socp"
    assert oracle_class("ipopt", "jerk settle").name == "settle_jerk_ipopt"
    with pytest.raises(KeyError, match="does not apply to jerk settle sets: no sampled problem"):
        oracle_class("dense", "jerk settle")
    with pytest.raises(KeyError, match="unknown oracle"):
        oracle_class("bogus", "settle")


def test_the_certificate_line_says_when_no_end_is_proven_exactly():
    """A jerk settle set gets the inclusion check only: its line says so instead of "proven
    ... on 0"; a nominal one counts its proofs."""
    from verify.artifacts.certificate import SettleCheck
    from verify.certificate.summary import settle_line

    def check(proven, failures):
        return SettleCheck(12, 2.4e-8, proven, failures, 2.4e-8, -1.0, 0, True, True)

    jerk = settle_line("fig4_jerk_settle", check(0, 0))
    assert "judged by the oracles only" in jerk and "proven" not in jerk
    nominal = settle_line("fig4_settle", check(12, 0))
    assert "proven exactly within 2.40e-08 on 12 (0 not)" in nominal
