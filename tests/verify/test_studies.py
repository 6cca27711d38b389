"""The studies behind the report: horizon convergence, conservativeness, outside (11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from core import braking_distance_acc_bounds, naive_acc_bounds
from core.paper import upper_bound_region
from tests.core import reference as ref
from verify.artifacts.horizon_study import HorizonSolve, HorizonStudy
from verify.claims import paper as paper_claims
from verify.report.sections.horizon import _ranges, first_converged
from verify.status import INFEASIBLE, OK
from verify.store import ResultRow
from verify.studies import conservativeness, horizon, regions
from verify.studies.outside_11 import counterexamples


def test_horizon_study_brackets_the_closed_form(monkeypatch, tmp_path):
    monkeypatch.setattr(horizon, "STUDY_SETS", (paper_claims.FIG3,))
    monkeypatch.setattr(horizon, "QUICK_HORIZONS", 3)
    study = horizon.run_horizon_study(quick=True)
    (s,) = study.sets
    assert s.n_star == paper_claims.FIG3.stopping_steps == 4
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
    params = paper_claims.FIG3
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
        state={"q": 0.01 * i, "dq": 0.0},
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


@pytest.fixture(scope="module")
def regions_study():
    return regions.run_regions_study()


def test_fig1_curves_are_where_each_method_stops_admitting_an_acceleration(regions_study):
    """Just below a heuristic's curve its interval is non-empty, just above it is empty
    (where the velocity limit does not cap it); the viability curves are eqs. (8)-(9)."""
    data = regions_study.state_space
    params = paper_claims.FIG1
    joint = ref.Joint(params.q_min, params.q_max, params.dq_max, params.ddq_max)
    q = np.array(data.q)
    np.testing.assert_allclose(data.viability.upper, ref.max_viable_velocity(q, joint))
    np.testing.assert_allclose(data.viability.lower, ref.min_viable_velocity(q, joint))
    functions = {"braking": braking_distance_acc_bounds, "naive": naive_acc_bounds}
    inner = slice(10, -10)  # away from the position limits
    for h in (h for h in data.heuristics if h.method != "decre"):
        function = functions[h.method.split("_")[0]]
        for v, sign in ((np.array(h.velocity.upper), 1.0), (np.array(h.velocity.lower), -1.0)):
            capped = np.abs(v) >= params.dq_max
            below = function(q[:, None], (v - sign * 1e-6)[:, None], params.limits, h.step)
            above = function(q[:, None], (v + sign * 1e-6)[:, None], params.limits, h.step)
            assert np.all((below[0] <= below[1])[inner, 0]), h.method
            assert np.all((above[0] > above[1])[inner, 0] | capped[inner]), h.method
            assert not capped[inner].all(), h.method


def _ramp_peak(q: float, v: float, drop: float, dt: float) -> float:
    """The highest position of the velocity ramp ``v, v - drop, ...`` held over steps of
    ``dt`` from ``q`` (stepped one sample at a time)."""
    while v > 0.0:
        q += dt * v
        v -= drop
    return q


def test_fig1_decre_curve_is_the_fastest_ramp_that_stops_before_the_limit(regions_study):
    """[6] as reconstructed: from each point of the curve, braking the held velocity by
    ``ddq_max dt`` per step stops at ``q_max``; 1e-6 rad/s faster it passes it. The curve lies
    below the viability boundary (8) (velocity held, not accelerating within the step)."""
    data = regions_study.state_space
    params = paper_claims.FIG1
    (curve,) = (h for h in data.heuristics if h.method == "decre")
    q = np.array(data.q)
    drop = params.ddq_max * curve.step
    for qi, v in zip(q[1:-1:8], np.array(curve.velocity.upper)[1:-1:8], strict=True):
        if v >= params.dq_max:
            continue
        assert _ramp_peak(qi, v, drop, curve.step) <= params.q_max + 1e-12
        assert _ramp_peak(qi, v + 1e-6, drop, curve.step) > params.q_max
    assert np.all(np.array(curve.velocity.upper) <= np.array(data.viability.upper) + 1e-12)


def test_fig3_grid_is_indexed_velocity_first(regions_study):
    grid = regions_study.regions
    q, dq, region = np.array(grid.q), np.array(grid.dq), np.array(grid.region)
    assert region.shape == (dq.size, q.size) == (401, 401)
    rng = np.random.default_rng(0)
    i, j = rng.integers(0, 401, 50), rng.integers(0, 401, 50)
    expected = upper_bound_region(
        q[j][:, None], dq[i][:, None], paper_claims.FIG3.limits, paper_claims.FIG3.dt
    )
    np.testing.assert_array_equal(region[i, j], expected[:, 0])
    assert [k.code for k in grid.kinds] == list(range(6))


def test_robust_kernel_curves_brake_with_ddq_max_less_e(regions_study):
    data = regions_study.robust_kernels
    params = paper_claims.FIG4
    for panel in data.panels:
        q = np.array(panel.q)
        for curve in panel.robust:
            brake = params.ddq_max - curve.fraction * params.ddq_max
            joint = ref.Joint(params.q_min, params.q_max, params.dq_max, brake)
            np.testing.assert_allclose(curve.velocity.upper, ref.max_viable_velocity(q, joint))
            np.testing.assert_allclose(curve.velocity.lower, ref.min_viable_velocity(q, joint))
    assert data.panels[1].q[0] == pytest.approx(params.q_max - data.zoom)
