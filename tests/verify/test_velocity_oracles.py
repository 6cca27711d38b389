"""The velocity oracles: the linear program (Clarabel) and the positions program (Ipopt)
against each other and against ``core.velocity_bounds`` on hidden random velocity sets (not
the built-in ones), states no command saves reported infeasible by both, and the sampler's
strata against the closed form.

The two programs share only the scaling and the residual check of
:mod:`verify.models.velocity.horizon`; the closed form is ``core``'s.
"""

import math

import numpy as np
import pytest

import core
from verify.models.velocity.horizon import TOLERANCE, horizon_steps
from verify.models.velocity.ipopt import VelocityIpoptOracle
from verify.models.velocity.keys import velocity_limits
from verify.models.velocity.lp import VelocityLpOracle
from verify.models.velocity.sampler import sample_velocity_states
from verify.models.velocity.viability_set import interval
from verify.oracles import INFEASIBLE, OK, build_oracle
from verify.sets.definition import ParameterSet

pytestmark = pytest.mark.slow

ORACLES = (VelocityLpOracle, VelocityIpoptOracle)


def hidden_sets(n: int, seed: int) -> list[ParameterSet]:
    """``n`` random velocity sets, asymmetric, with short ramps (at most ~40 steps)."""
    rng = np.random.default_rng(seed)
    sets = []
    for i in range(n):
        q_min = rng.uniform(-2.0, 0.0)
        dt = rng.choice([0.002, 0.005, 0.01, 0.02])
        dq_max = rng.uniform(0.5, 3.0)
        up, down = (dq_max / (dt * rng.uniform(5.0, 40.0)) for _ in range(2))
        sets.append(
            ParameterSet(
                f"hidden_{seed}_{i}",
                q_min=q_min,
                q_max=q_min + rng.uniform(0.05, 3.0),
                dq_max=dq_max,
                ddq_max=up,
                dt=float(dt),
                command="velocity",
                ddq_min=-down,
            )
        )
    return sets


HIDDEN = hidden_sets(3, seed=20261224)


def closed_form(params: ParameterSet, q, v):
    limits, shape = velocity_limits(params), (-1, 1)
    q, v = np.reshape(q, shape), np.reshape(v, shape)
    lb, ub = core.velocity_bounds(q, v, limits, params.dt)
    viable = core.is_velocity_viable(q, v, limits, params.dt)
    return lb[:, 0], ub[:, 0], viable[:, 0]


@pytest.mark.parametrize("params", HIDDEN, ids=lambda p: p.name)
def test_the_oracles_agree_with_each_other_and_with_the_closed_form(params):
    sample = sample_velocity_states(params, 30, seed=5)
    lb, ub, viable = closed_form(params, sample.q, sample.dq_prev)
    oracles = [cls(params) for cls in ORACLES]
    tol = TOLERANCE * params.dq_max
    compared = 0
    for i in range(len(sample)):
        results = [o.solve(*sample.state(i)) for o in oracles]
        if not viable[i]:
            assert all(r.status == INFEASIBLE for r in results), (i, sample.stratum[i])
            continue
        answered = [r for r in results if r.status == OK]
        # a state on the boundary (a one-point interval) may defeat one solver, not both
        assert answered, (i, sample.stratum[i], [r.status for r in results])
        for r in answered:
            assert abs(r.lb - lb[i]) <= tol and abs(r.ub - ub[i]) <= tol, (i, r, lb[i], ub[i])
        compared += len(answered) == 2
    assert compared >= 15


def test_an_unsaveable_state_is_infeasible_for_both_oracles():
    params = HIDDEN[0]
    h_d = -velocity_limits(params).ddq_min[0] * params.dt
    # 1e-6 of the range below q_max, the last command the velocity limit: it cannot brake
    unsaveable = [
        (params.q_max - 1e-6 * (params.q_max - params.q_min), params.dq_max),
        (params.q_min, -params.dq_max),
        (params.q_max + 1e-9, 0.0),  # beyond the limit
        (0.5 * (params.q_min + params.q_max), params.dq_max + 3.0 * h_d),  # too fast to slow
    ]
    for q, v in unsaveable:
        assert not closed_form(params, q, v)[2][0]
        for cls in ORACLES:
            r = cls(params).solve(q, v)
            assert r.status == INFEASIBLE and math.isnan(r.lb) and math.isnan(r.ub), (cls, q, v)


def test_at_rest_at_a_limit_the_interval_is_the_way_back():
    params = HIDDEN[1]
    h_u = params.ddq_max * params.dt
    for cls in ORACLES:
        r = cls(params).solve(params.q_max, 0.0)
        # from q_max at rest: no positive command; the lowest is the command change
        assert (
            r.ok
            and abs(r.ub) <= 1e-9
            and r.lb
            == pytest.approx(
                -min(velocity_limits(params).ddq_min[0] * -params.dt, params.dq_max), abs=1e-9
            )
        )
        r = cls(params).solve(params.q_min, 0.0)
        assert r.ok and abs(r.lb) <= 1e-9 and r.ub == pytest.approx(min(h_u, params.dq_max))


def test_the_horizon_is_the_longest_braking_ramp_to_rest():
    params = HIDDEN[2]
    limits = velocity_limits(params)
    ramps = [params.dq_max / (abs(a) * params.dt) for a in (limits.ddq_min[0], params.ddq_max)]
    assert horizon_steps(params) == math.ceil(max(ramps) - 1e-12) + 2
    # from the velocity limit, a horizon shorter than the ramp cannot come to rest at all
    mid = 0.5 * (params.q_min + params.q_max)
    short = VelocityLpOracle(params, n_steps=math.ceil(ramps[0] - 1e-12) - 1)
    assert short.solve(mid, params.dq_max).status == INFEASIBLE
    assert VelocityLpOracle(params).solve(mid, params.dq_max).ub == pytest.approx(params.dq_max)


def test_the_registry_builds_the_velocity_variants():
    params = HIDDEN[0]
    assert isinstance(build_oracle("socp", params), VelocityLpOracle)
    assert isinstance(build_oracle("ipopt", params), VelocityIpoptOracle)
    with pytest.raises(ValueError, match="not a velocity set"):
        VelocityLpOracle(params.replace(command="acceleration", ddq_min=None))


@pytest.mark.parametrize("params", HIDDEN, ids=lambda p: p.name)
def test_the_braking_ramps_of_the_sampler_are_the_closed_form(params):
    """The sampler's braking ramps (written independently of core) give core's interval,
    and its strata are what they claim."""
    sample = sample_velocity_states(params, 200, seed=2)
    lb, ub, viable = closed_form(params, sample.q, sample.dq_prev)
    my_lb, my_ub = interval(sample.q, sample.dq_prev, params)
    ok = viable
    tol = 1e-12 * params.dq_max + 1e-9 * params.dq_max
    assert np.allclose(my_lb[ok], lb[ok], rtol=0, atol=tol)
    assert np.allclose(my_ub[ok], ub[ok], rtol=0, atol=tol)
    strata = np.array(sample.stratum)
    for name in ("outside_ub", "outside_lb", "unsaveable"):
        assert not viable[strata == name].any(), name
    for name in ("interior", "near_q_max", "near_q_min", "velocity_limit", "command_jump"):
        assert viable[strata == name].all(), name
    on = np.isin(strata, ("boundary_ub", "boundary_lb"))
    assert np.all(ub[on] - lb[on] <= 2e-7 * params.dq_max + 1e-9)
    assert set(sample.counts()) == set(sample.strata) and all(sample.counts().values())
