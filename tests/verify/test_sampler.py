"""Stratified state sampling (verify.sampling.strata)."""

from __future__ import annotations

import numpy as np
import pytest

import core
import core.paper
from core import Constraint
from verify.sampling.strata import (
    STRATA,
    STRATUM_WEIGHTS,
    allocate,
    allocate_capped,
    sample_states,
    set_seed,
)
from verify.sets.config_file import paper_parameter_sets, violating_parameter_set
from verify.sets.definition import ParameterSet

FIG3, FIG4 = (p for p in paper_parameter_sets() if p.name in ("fig3", "fig4"))
BAXTER = ParameterSet("baxter_like", -3.059, 3.059, 4.0, 12.0, 0.02)


def test_deterministic_and_seed_dependent():
    a = sample_states(FIG3, 60, seed=3)
    b = sample_states(FIG3, 60, seed=3)
    c = sample_states(FIG3, 60, seed=4)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.dq, b.dq)
    assert a.stratum == b.stratum
    assert not np.array_equal(a.q, c.q)


def test_per_set_seed_depends_on_seed_and_name_only():
    fields = [getattr(FIG3, f) for f in ("q_min", "q_max", "dq_max", "ddq_max", "dt")]
    renamed, twin = ParameterSet("other", *fields), ParameterSet("fig3", *fields)
    np.testing.assert_array_equal(sample_states(twin, 30).q, sample_states(FIG3, 30).q)
    assert not np.array_equal(sample_states(FIG3, 30).q, sample_states(renamed, 30).q)
    streams = {
        tuple(np.random.default_rng(set_seed(seed, name)).random(4))
        for seed in (0, 1, 2**40)
        for name in ("fig3", "fig4", "fig3 ")
    }
    assert len(streams) == 9  # every (seed, name) its own stream


def test_allocate():
    assert sum(allocate(101, STRATUM_WEIGHTS).values()) == 101
    assert allocate(0, STRATUM_WEIGHTS) == dict.fromkeys(STRATA, 0)
    assert allocate(3, {"a": 1.0, "b": 1.0, "c": 1.0, "d": 1.0}) == {"a": 1, "b": 1, "c": 1, "d": 0}
    capped = allocate_capped(10, {"a": 1.0, "b": 1.0}, {"a": 2, "b": 100})
    assert capped == {"a": 2, "b": 8}
    assert allocate_capped(10, {"a": 1.0}, {"a": 4}) == {"a": 4}


@pytest.mark.parametrize("params", [FIG3, FIG4, BAXTER], ids=lambda p: p.name)
def test_every_stratum_is_covered_and_labels_hold(params):
    n = 130
    s = sample_states(params, n, seed=0)
    assert len(s) == n == len(s.stratum) == s.region.size
    assert len(set(zip(s.q.tolist(), s.dq.tolist(), strict=True))) == n  # no state twice
    counts = s.counts()
    assert all(counts[name] > 0 for name in STRATA), counts
    assert 1 <= counts["outside"] <= 0.1 * n
    limits = params.limits
    q, dq = s.q[:, None], s.dq[:, None]
    viable = core.is_viable(q, dq, limits)[:, 0]
    info = core.acc_bounds_with_info(q, dq, limits, params.dt)
    labels = np.array(s.stratum)
    for side, active in (("ub", info.active_upper[:, 0]), ("lb", info.active_lower[:, 0])):
        for constraint in Constraint:
            mask = labels == f"{side}_{constraint.name.lower()}"
            assert viable[mask].all()
            assert (active[mask] == constraint).all()
    outside = labels == "outside"
    assert not viable[outside].any()
    assert viable[~outside].all()
    at_limit = labels == "velocity_limit"
    np.testing.assert_array_equal(np.abs(s.dq[at_limit]), params.dq_max)
    corner = labels == "corner"
    assert {(params.q_max, 0.0), (params.q_min, 0.0)} <= set(
        zip(s.q[corner], s.dq[corner], strict=True)
    )
    boundary = labels == "vc_boundary"
    vm = core.paper.max_viable_velocity(s.q[boundary], limits)
    vn = core.paper.min_viable_velocity(s.q[boundary], limits)
    gap = np.minimum(vm - s.dq[boundary], s.dq[boundary] - vn)
    assert (gap >= 0).all() and (gap <= 0.1 * params.dq_max).all()
    assert (gap == 0).any()  # some exactly on the boundary
    assert (gap < 1e-6 * params.dq_max).sum() >= 2


def test_region_column_is_fig3_upper_region():
    s = sample_states(FIG3, 80)
    expected = core.paper.upper_bound_region(s.q[:, None], s.dq[:, None], FIG3.limits, FIG3.dt)[
        :, 0
    ]
    np.testing.assert_array_equal(s.region, expected)


def test_empty_strata_pass_their_share_on():
    params = violating_parameter_set()  # the acceleration limit is never the active bound
    s = sample_states(params, 100)
    counts = s.counts()
    assert len(s) == 100
    assert counts["ub_acceleration"] == counts["lb_acceleration"] == 0
    assert counts["vc_boundary"] > 0 and counts["outside"] > 0
    assert len(set(zip(s.q.tolist(), s.dq.tolist(), strict=True))) == 100


def test_small_and_zero_samples():
    assert len(sample_states(FIG3, 0)) == 0
    assert len(sample_states(FIG3, 1)) == 1
    assert len(sample_states(FIG3, 5)) == 5
    with pytest.raises(ValueError):
        sample_states(FIG3, -1)
