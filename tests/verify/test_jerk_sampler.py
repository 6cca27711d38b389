"""The jerk sampler: deterministic, stratified over which constraint binds, boundary and
outside states checked against the horizon program (not the greedy classifier it uses)."""

import numpy as np
import pytest

from verify.claims.paper import FIG3
from verify.models.jerk_limited.greedy import CONSTRAINTS, greedy_interval
from verify.models.jerk_limited.ipopt import JerkIpoptHorizonOracle
from verify.models.jerk_limited.sampler import JERK_STRATA, boundary_velocity, sample_jerk_states
from verify.models.jerk_limited.sets import fig4_jerk_parameter_set
from verify.models.jerk_limited.socp import JerkSocpHorizonOracle
from verify.oracles import INFEASIBLE, OK
from verify.sampling.budget import states_per_set
from verify.sets.definition import ParameterSet

FIG4_JERK = fig4_jerk_parameter_set()


@pytest.fixture(scope="module")
def sample():
    return sample_jerk_states(FIG4_JERK, 40, seed=3)


def test_deterministic_and_three_dimensional(sample):
    again = sample_jerk_states(FIG4_JERK, 40, seed=3)
    for field in ("q", "dq", "ddq_prev", "region"):
        np.testing.assert_array_equal(getattr(sample, field), getattr(again, field))
    assert sample.stratum == again.stratum
    assert len(sample) == 40 and sample.ddq_prev.shape == (40,)
    assert not np.array_equal(sample.q, sample_jerk_states(FIG4_JERK, 40, seed=4).q)
    assert np.all(np.abs(sample.dq) <= FIG4_JERK.dq_max)
    assert np.all(np.abs(sample.ddq_prev) <= FIG4_JERK.ddq_max)


def test_counts_per_stratum(sample):
    counts = sample.counts()
    assert tuple(counts) == JERK_STRATA and sum(counts.values()) == 40
    for stratum in ("jerk_boundary", "corner", "outside", "jerk_window", "acceleration_limit"):
        assert counts[stratum] >= 1, stratum
    assert counts["peak_velocity"] + counts["peak_position"] >= 2


def test_binding_strata_are_what_they_say(sample):
    s = np.array(sample.stratum)
    pick = np.isin(s, CONSTRAINTS)
    g = greedy_interval(sample.q[pick], sample.dq[pick], sample.ddq_prev[pick], FIG4_JERK)
    assert g.feasible.all()
    for label, up, lo in zip(s[pick], g.upper.binding, g.lower.binding, strict=True):
        assert label in (up, lo)


def test_boundary_and_outside_against_the_horizon_program(sample):
    """Just inside the boundary the program is feasible with a tiny interval; just outside
    it is infeasible (the horizon oracles, not the greedy simulation the sampler uses).
    Clarabel may fail to prove infeasibility that close (its twin, Ipopt, answers); it must
    never return a value there."""
    socp, ipopt = JerkSocpHorizonOracle(FIG4_JERK), JerkIpoptHorizonOracle(FIG4_JERK)
    s = np.array(sample.stratum)
    for i in np.flatnonzero(s == "outside"):
        state = (sample.q[i], sample.dq[i], sample.ddq_prev[i])
        assert ipopt.solve(*state).status == INFEASIBLE
        assert socp.solve(*state).status != OK
    q, a = np.array([1.9, 1.99]), np.array([0.0, -6.0])
    dq = boundary_velocity(FIG4_JERK, q, a)
    for qi, dqi, ai in zip(q, dq, a, strict=True):
        inside = socp.solve(qi, dqi - 1e-4, ai)
        assert inside.status == OK and inside.ub - inside.lb < 0.1
        assert ipopt.solve(qi, dqi + 1e-3, ai).status == INFEASIBLE
        assert socp.solve(qi, dqi + 1e-2, ai).status == INFEASIBLE


def test_states_per_set_scales_with_the_horizon():
    # fig4_jerk: N* = 36, so 200 x 10 // 36 = 55; a set without jerk limit keeps 200.
    assert states_per_set(FIG4_JERK, 200) == 55
    assert states_per_set(FIG3, 200) == 200
    # Never more than asked; up to MIN_SET_STATES (20), every set gets what is asked.
    assert states_per_set(FIG4_JERK, 1) == 1 and states_per_set(FIG4_JERK, 0) == 0
    slow = ParameterSet("slow", -1.0, 1.0, 0.5, 10.0, 0.01, jerk_max=1e6)
    assert slow.stopping_steps == 5 + 5 + 4 and states_per_set(slow, 7) == 7
    # Beyond: 300 x 10 // 14 = 214 states, above the floor; a 1 kHz set's 200 x 10 // 159
    # = 12 is raised to the floor, 20.
    assert states_per_set(slow, 300) == 214
    panda_joint1 = ParameterSet("p1", -2.8973, 2.8973, 2.175, 15.0, 0.001, jerk_max=7500.0)
    assert panda_joint1.stopping_steps == 159 and states_per_set(panda_joint1, 200) == 20
