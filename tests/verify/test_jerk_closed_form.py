"""The jerk closed form (core.jerk_acc_bounds) against the jerk oracles on sampled states."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from verify.models.jerk_limited.sampler import sample_jerk_states
from verify.models.jerk_limited.sets import fig4_jerk_parameter_set, franka_parameter_sets
from verify.models.jerk_limited.viability_set import closed_form
from verify.oracles import OK, build_oracle

pytestmark = pytest.mark.slow

FIG4_JERK = fig4_jerk_parameter_set()
PANDA_2 = next(p for p in franka_parameter_sets() if p.name == "panda_joint2_jerk")


@functools.cache
def oracle(name, params):
    return build_oracle(name, params)


@pytest.mark.parametrize(("params", "n"), [(FIG4_JERK, 24), (PANDA_2, 6)])
@pytest.mark.parametrize("name", ["dense", "socp"])
def test_closed_form_matches_the_oracles(params, n, name):
    assert params.condition_11
    sample = sample_jerk_states(params, n, seed=11)
    cf = closed_form(sample.q, sample.dq, sample.ddq_prev, params)
    o = oracle(name, params)
    tol = o.tolerance().value
    compared = 0
    for i in range(len(sample)):
        r = o.solve(sample.q[i], sample.dq[i], sample.ddq_prev[i])
        if r.status != OK:
            continue  # infeasible (or a solver failure near the boundary): no value
        assert cf.viable[i], (sample.stratum[i], r)
        assert abs(cf.lb[i] - r.lb) <= tol and abs(cf.ub[i] - r.ub) <= tol, sample.stratum[i]
        compared += 1
    assert compared >= n // 3


def test_outside_states_are_empty_for_the_closed_form():
    sample = sample_jerk_states(FIG4_JERK, 24, seed=11)
    outside = np.array(sample.stratum) == "outside"
    cf = closed_form(sample.q, sample.dq, sample.ddq_prev, FIG4_JERK)
    assert outside.any() and not cf.viable[outside].any()
    assert np.all(cf.lb <= cf.ub)
