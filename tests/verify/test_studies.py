"""The studies behind the report: horizon convergence, conservativeness, outside (11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.core import reference as ref
from verify import paper
from verify.artifacts.horizon_study import HorizonSolve, HorizonStudy
from verify.report.sections.horizon import _ranges, first_converged
from verify.status import INFEASIBLE, OK
from verify.store import ResultRow
from verify.studies import conservativeness, horizon
from verify.studies.outside_11 import counterexamples


def test_horizon_study_brackets_the_closed_form(monkeypatch, tmp_path):
    monkeypatch.setattr(horizon, "STUDY_SETS", (paper.FIG3,))
    monkeypatch.setattr(horizon, "QUICK_HORIZONS", 3)
    study = horizon.run_horizon_study(quick=True)
    (s,) = study.sets
    assert s.n_star == paper.FIG3.stopping_steps == 4
    assert s.horizons == [1, 4, 5, 8]
    assert len(s.states) == 4
    tol = s.tolerance
    for state in s.states:
        for entry in state.by_n:
            if entry.status != OK:
                continue
            # inner <= true ub <= outer, and the inner value is exact from N* on (under (11))
            assert entry.ub_inner <= state.core_ub + tol
            assert entry.ub_outer >= state.core_ub - tol
            if entry.n >= s.n_star:
                assert entry.ub_inner == pytest.approx(state.core_ub, abs=tol)
    study.write(tmp_path)
    assert HorizonStudy.read(tmp_path).to_json() == study.to_json()


def test_horizon_helpers():
    assert horizon.horizons(4, quick=True) == list(range(1, 9))
    quick = horizon.horizons(19, quick=True)
    assert 19 in quick and quick[0] == 1 and quick[-1] == 38 and len(quick) <= 13
    assert horizon.horizons(19, quick=False) == list(range(1, 39))
    by_n = [
        HorizonSolve(1, INFEASIBLE, None, None, None, None),
        HorizonSolve(2, OK, 1.0, 2.0, -1.0, -2.0),
        HorizonSolve(3, "error", None, None, None, None),
        HorizonSolve(4, OK, 1.0, 1.5, -1.0, -1.5),
    ]
    assert first_converged(by_n, "ub_inner", 1.0, 1e-9) == 2
    assert first_converged(by_n, "ub_outer", 1.0, 1e-9) is None
    assert _ranges([1, 2, 3, 7, 9, 10]) == "1-3, 7, 9-10"


def test_interval_overlap():
    o = conservativeness.interval_overlap(
        np.array([0.0, 0.0, 1.0, 0.0]),
        np.array([2.0, 2.0, 1.0, 2.0]),
        np.array([-1.0, 1.0, 0.0, 3.0]),
        np.array([3.0, 5.0, 2.0, 1.0]),
        tol=1e-12,
    )
    np.testing.assert_allclose(o["admitted"], [1.0, 0.5, 1.0, 0.0])
    np.testing.assert_allclose(o["outside"], [2.0, 3.0, 2.0, 0.0])
    np.testing.assert_array_equal(o["empty"], [False, False, False, True])


def _overlap(exact: tuple[float, float], lb: float, ub: float, tol: float) -> tuple[float, float]:
    """``(admitted share, length outside)`` of ``[lb, ub]`` against ``exact``, by hand."""
    if not lb <= ub:
        return 0.0, 0.0
    inside = max(0.0, min(ub, exact[1]) - max(lb, exact[0]))
    width = exact[1] - exact[0]
    if width > tol:
        return inside / width, (ub - lb) - inside
    point_inside = lb <= exact[0] + tol and ub >= exact[1] - tol
    return float(point_inside), (ub - lb) - inside


def test_conservativeness_statistics_against_the_brute_force_interval():
    """Each method's ``admitted`` and ``unsafe`` shares, recomputed against the brute-force
    solution of problem (12) instead of Algorithm 3; the naive bounds are unsafe somewhere."""
    params = paper.FIG3
    q, dq = conservativeness.sample_viable(params.limits, 40)
    exact = [
        ref.solve_problem_12(ref.FIG3, params.dt, float(a), float(b))
        for a, b in zip(q, dq, strict=True)
    ]
    got = conservativeness.compare(params.limits, params.dt, q, dq)
    tol = 1e-9 * params.ddq_max
    for name, function, multiple in conservativeness.METHODS:
        lb, ub = function(q[:, None], dq[:, None], params.limits, multiple * params.dt)
        by_state = [
            _overlap(e, float(lo), float(hi), tol)
            for e, lo, hi in zip(exact, lb[:, 0], ub[:, 0], strict=True)
        ]
        admitted, outside = (np.array(column) for column in zip(*by_state, strict=True))
        assert got[name]["admitted"] == pytest.approx(admitted.mean(), abs=1e-9), name
        assert got[name]["unsafe"] == np.mean(outside > tol), name
    assert got["naive"]["unsafe"] > 0.0


def _row(i, oracle, status, cf, inner=(math.nan, math.nan), outer=(math.nan, math.nan)):
    return ResultRow(
        parameter_set="violates_11",
        state_index=i,
        oracle=oracle,
        task_id="violates_11#0000",
        q=0.01 * i,
        dq=0.0,
        stratum="vc_boundary",
        region=4,
        viable=True,
        repaired=False,
        margin=0.1,
        cf_lb=cf[0],
        cf_ub=cf[1],
        lb=inner[0],
        ub=inner[1],
        lb_outer=outer[0],
        ub_outer=outer[1],
        err_lb=math.nan,
        err_ub=math.nan,
        status=status,
        solve_time=0.0,
    )


def test_counterexamples_are_sorted_worst_first_and_ignore_the_dense_oracle():
    rows = [
        _row(0, "socp", INFEASIBLE, (-1.0, 1.0)),  # no horizon can save it, outer infeasible
        _row(1, "socp", INFEASIBLE, (-1.0, 3.0), outer=(-5.0, 5.0)),  # wider, outer feasible
        _row(2, "socp", OK, (-1.0, 1.0), inner=(-1.0, 0.5)),  # admits 0.5 more
        _row(3, "ipopt", OK, (-1.0, 1.0), inner=(-0.8, 1.0)),  # 0.2 more on the lower side
        _row(4, "dense", INFEASIBLE, (-1.0, 1.0)),
    ]
    unsavable, excess = counterexamples(rows)
    assert [c.q for c in unsavable] == [0.01, 0.0]
    assert [c.outer_infeasible for c in unsavable] == [False, True]
    assert [c.excess for c in excess] == pytest.approx([0.5, 0.2])
