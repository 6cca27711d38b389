"""The robust oracles: zero-error reduction, bracket, monotonicity, hand-derived values.

Fig. 4 joint (q in [-2, 2], dq_max 2, ddq_max 12, dt 0.01) with the errors of the built-in
robust sets: acceleration error 5 % and 20 % of ddq_max, state noise only, and both together.
"""

import functools
import math

import numpy as np
import pytest

from core import ErrorBounds, robust_acc_bounds
from verify.models.robust.dense import RobustDenseTimeOracle, error_profiles
from verify.models.robust.horizon import (
    NO_ERRORS,
    StateErrors,
    cycling_box_scope,
    deadbeat_scope,
    robust_stopping_steps,
)
from verify.models.robust.ipopt import RobustIpoptHorizonOracle
from verify.models.robust.socp import RobustSocpHorizonOracle
from verify.oracles import OK, build_oracle
from verify.oracles.horizon_problem import frame_limits
from verify.sets.config_file import robust_parameter_sets
from verify.sets.definition import ParameterSet

pytestmark = pytest.mark.slow

FIG4 = ParameterSet("fig4", -2.0, 2.0, 2.0, 12.0, 0.01)
ERRORS = {
    "E5": StateErrors(ddq=0.6),
    "E20": StateErrors(ddq=2.4),
    "noise": StateErrors(q=1e-3, dq=1e-2),
    "E20+noise": StateErrors(ddq=2.4, q=1e-3, dq=1e-2),
}
ROBUST = {
    "socp": RobustSocpHorizonOracle,
    "ipopt": RobustIpoptHorizonOracle,
    "dense": RobustDenseTimeOracle,
}
#: Near the upper limit moving toward it, at rest, at the velocity limit, moving away.
STATES = [(1.95, 0.9), (1.99, 0.4), (1.9, 1.2), (0.0, 0.0), (-1.99, -0.4)]


@functools.cache
def robust(name: str, errors: StateErrors):
    return ROBUST[name](FIG4, errors)


@functools.cache
def solved(name: str, errors: StateErrors, state: tuple[float, float]):
    return robust(name, errors).solve(*state)


def tol(*names: str, errors: StateErrors = NO_ERRORS) -> float:
    return sum(robust(name, errors).tolerance().value for name in names)


def hand_upper_bound(q: float, dq: float, errors: StateErrors) -> float:
    """Robust upper bound by hand for a state moving toward ``q_max`` (no peak in step 0).

    Worst case: the upper corner ``(q + eq, dq + edq)`` and ``e = +E``, so the applied
    acceleration is ``x = a + E``. Constraints on ``x``: the command limit, the velocity at
    the step's end, the position at the step's end and braking of the next state with
    ``ddq_max - E``: ``(v + x h)^2 <= 2 b (m - v h - x h^2 / 2)``, a quadratic in ``x``.
    """
    h, b = FIG4.dt, FIG4.ddq_max - errors.ddq
    m, v = FIG4.q_max - (q + errors.q), dq + errors.dq
    lin, const = 2 * v * h + b * h * h, v * v - 2 * b * (m - v * h)
    braking = (-lin + math.sqrt(lin * lin - 4 * h * h * const)) / (2 * h * h)
    x = min(braking, (FIG4.dq_max - v) / h, 2 * (m - v * h) / (h * h))
    return min(FIG4.ddq_max, x - errors.ddq)


@pytest.mark.parametrize("name", ROBUST)
def test_zero_errors_reduce_to_the_nominal_oracle(name):
    nominal = build_oracle(name, FIG4)
    slack = tol(name) + nominal.tolerance().value
    for state in STATES[:3]:
        r, n = solved(name, NO_ERRORS, state), nominal.solve(*state)
        assert r.status == n.status == OK, (state, r, n)
        fields = ("lb", "ub") if name == "dense" else ("lb", "ub", "lb_outer", "ub_outer")
        for field in fields:
            assert abs(getattr(r, field) - getattr(n, field)) <= slack, (state, field, r, n)


@pytest.mark.parametrize("set_name", ERRORS)
@pytest.mark.parametrize("state", STATES)
def test_inner_outer_bracket_closes_on_the_dense_value(set_name, state):
    """inner <= true <= outer and dense; on these roomy limits the bracket closes.

    Where the box leaves ``F`` or the state is outside the robust kernel both oracles say so.
    """
    errors = ERRORS[set_name]
    socp, dense = solved("socp", errors, state), solved("dense", errors, state)
    assert socp.status == dense.status, (socp, dense)
    if not socp.ok:
        return
    t = tol("socp", "dense", errors=errors)
    assert socp.lb_outer <= socp.lb + t and socp.ub <= socp.ub_outer + t and socp.lb <= socp.ub
    assert dense.lb <= socp.lb + t and socp.ub <= dense.ub + t  # dense: an outer estimate
    for inner, outer, value in (("lb", "lb_outer", dense.lb), ("ub", "ub_outer", dense.ub)):
        for field in (inner, outer):
            assert abs(getattr(socp, field) - value) <= t, (field, socp, dense)


@pytest.mark.parametrize("set_name", ERRORS)
def test_ipopt_twin_matches_the_socp(set_name):
    """The same programs (at the shorter horizon N* of the robust braking) by both solvers."""
    errors = ERRORS[set_name]
    n = robust_stopping_steps(FIG4, errors)
    ipopt, socp = (ROBUST[name](FIG4, errors, n_steps=n) for name in ("ipopt", "socp"))
    t = ipopt.tolerance().value + socp.tolerance().value
    for state in [(1.95, 0.9), (-1.99, -0.4)]:
        a, b = ipopt.solve(*state), socp.solve(*state)
        assert a.status == b.status == OK, (a, b)
        for field in ("lb", "ub", "lb_outer", "ub_outer"):
            assert abs(getattr(a, field) - getattr(b, field)) <= t, (field, a, b)


@pytest.mark.parametrize("set_name", ERRORS)
@pytest.mark.parametrize("state", [(1.95, 0.9), (1.99, 0.4), (1.9, 1.2), (0.0, 0.0)])
def test_hand_derived_upper_bound(set_name, state):
    """Moving toward q_max (or at rest): the bound from the worst corner and e = +E."""
    errors = ERRORS[set_name]
    expected = hand_upper_bound(*state, errors)
    for name in ("socp", "dense"):
        r = solved(name, errors, state)
        t = tol(name, errors=errors)
        if expected < -FIG4.ddq_max:  # outside the robust kernel
            assert r.status != OK
            continue
        assert r.ok and abs(r.ub - expected) <= t, (name, r, expected)
        if name != "dense":
            assert abs(r.ub_outer - expected) <= t, (name, r, expected)


@pytest.mark.parametrize("set_name", ERRORS)
def test_velocity_limit_leaves_minus_e(set_name):
    """At ``dq + edq = dq_max``: the upper edge must not accelerate, so ``ub = -E``."""
    errors = ERRORS[set_name]
    state = (0.0, FIG4.dq_max - errors.dq)
    for name in ("socp", "dense"):
        r = solved(name, errors, state)
        assert r.ok and abs(r.ub + errors.ddq) <= tol(name, errors=errors), (name, r)


@pytest.mark.parametrize("name", ["socp", "dense"])
def test_robust_stopping_distance(name):
    """Braking toward q_max can rely on ddq_max - E only: just beyond that curve no
    command is robustly safe, though the nominal oracle still finds one."""
    errors = ERRORS["E20"]
    room, b = 0.1, FIG4.ddq_max - errors.ddq
    edge = math.sqrt(2 * b * room)
    outside, inside = (FIG4.q_max - room, edge * 1.001), (FIG4.q_max - room, edge * 0.99)
    assert robust(name, errors).solve(*outside).status != OK
    assert build_oracle(name, FIG4).solve(*outside).ok
    r = robust(name, errors).solve(*inside)
    expected = hand_upper_bound(*inside, errors)
    assert r.ok and abs(r.ub - expected) <= tol(name, errors=errors), (r, expected)


@pytest.mark.parametrize("name", ["socp", "dense"])
@pytest.mark.parametrize("state", [(1.95, 0.9), (-1.99, -0.4)])
def test_intervals_shrink_as_e_grows(name, state):
    previous = None
    for accel in (0.0, 0.6, 1.2, 2.4):
        r = solved(name, StateErrors(ddq=accel), state)
        assert r.ok, r
        if previous is not None:
            t = tol(name, errors=StateErrors(ddq=accel)) + tol(name)
            assert r.ub <= previous.ub + t and r.lb >= previous.lb - t
            assert r.ub - r.lb < previous.ub - previous.lb  # strictly, away from the limits
        previous = r


def test_one_open_loop_tube_per_corner_is_strictly_inner():
    """Without re-planning, the tubes grow too wide to settle: inner < true = outer."""
    errors, state = ERRORS["E20"], (1.9, 1.2)
    n = robust_stopping_steps(FIG4, errors)
    r = RobustSocpHorizonOracle(FIG4, errors, n_cycle=n - 1).solve(*state)
    dense = solved("dense", errors, state)
    t = tol("socp", "dense", errors=errors)
    assert r.ok and abs(r.ub_outer - dense.ub) <= t and r.ub < dense.ub - 1.0, (r, dense)


def test_box_outside_f_is_infeasible():
    """A measured state whose box crosses a limit has no robust command at all."""
    errors = ERRORS["noise"]
    for state in [(FIG4.q_max - 0.5e-3, 0.0), (0.0, FIG4.dq_max - 0.5e-2)]:
        for name in ("socp", "dense"):
            assert robust(name, errors).solve(*state).status != OK


def test_error_profiles_integrate_exactly():
    """Offsets of each profile against a fine numerical double integral of e(t)."""
    h, e = FIG4.dt, 2.4
    t = np.linspace(0.0, h, 200_001)
    for profile in error_profiles(e, h):
        times, values = zip(*profile.knots, strict=True)
        # np.interp takes the right-hand value at a jump: the profile's jumps are measure-zero.
        signal = np.interp(t, times, values)
        assert np.all(np.abs(signal) <= e)
        v = np.concatenate([[0.0], np.cumsum((signal[1:] + signal[:-1]) / 2 * np.diff(t))])
        d = np.concatenate([[0.0], np.cumsum((v[1:] + v[:-1]) / 2 * np.diff(t))])
        d_exact, v_exact = profile.offsets(t)
        step = t[1] - t[0]  # the trapezoids smear each jump over one step
        assert np.max(np.abs(v - v_exact)) <= 2 * e * step, profile.name
        assert np.max(np.abs(d - d_exact)) <= 2 * e * step * h, profile.name
    constant = error_profiles(e, h)[0]
    np.testing.assert_allclose(constant.offsets(t)[0], e * t * t / 2, rtol=1e-12, atol=0)


def test_invalid_errors_are_rejected():
    with pytest.raises(ValueError, match=r"StateErrors\.ddq"):
        StateErrors(ddq=-1.0)
    with pytest.raises(ValueError, match=r"StateErrors\.dq"):
        StateErrors(dq=math.nan)
    for cls in ROBUST.values():
        with pytest.raises(ValueError, match="E = 12"):
            cls(FIG4, StateErrors(ddq=12.0))
    assert robust_stopping_steps(FIG4, ERRORS["E20"]) == math.ceil(2.0 / (9.6 * 0.01)) + 2


def test_feedback_program_takes_over_beyond_sqrt5_minus_2():
    """No box cycles into itself beyond E = (sqrt(5) - 2) D (see docs/robust_oracles.md);
    there the inner program is the disturbance feedback into the deadbeat set, which still
    admits every command at rest mid-range, as the outer program and the dense oracle do."""
    limit = math.sqrt(5.0) - 2.0
    for ratio in (0.9 * limit, 1.02 * limit, 0.33):
        errors = StateErrors(ddq=ratio * FIG4.ddq_max)
        assert cycling_box_scope(frame_limits(FIG4), errors) == (ratio < limit)
        n = None if ratio < limit else 10  # room to settle for the feedback program
        r = RobustSocpHorizonOracle(FIG4, errors, n_steps=n).solve(0.0, 0.0)
        t = tol("socp", errors=errors)
        assert r.ok and abs(r.ub - FIG4.ddq_max) <= t and abs(r.ub_outer - FIG4.ddq_max) <= t, r
        assert robust("dense", errors).solve(0.0, 0.0).ok


def test_outside_the_deadbeat_scope_the_inner_value_is_reported_missing():
    """Beyond E = D / 3 no terminal set is certified: "outside scope", not "infeasible";
    the outer values stay."""
    limits = frame_limits(FIG4)
    assert deadbeat_scope(limits, FIG4.dt, StateErrors(ddq=FIG4.ddq_max / 3)) is None
    errors = StateErrors(ddq=1.01 * FIG4.ddq_max / 3)
    assert "outside scope" in deadbeat_scope(limits, FIG4.dt, errors)
    for cls in (RobustSocpHorizonOracle, RobustIpoptHorizonOracle):
        r = cls(FIG4, errors, n_steps=4).solve(0.0, 0.0)
        assert "outside scope" in r.status and math.isnan(r.ub), r
        assert abs(r.ub_outer - FIG4.ddq_max) <= tol("socp", errors=errors), r


ELBOW = next(p for p in robust_parameter_sets() if p.name == "fig5_elbow_drift")
#: Elbow states: at rest mid-range, at the velocity limit, braking toward each limit.
ELBOW_STATES = [(1.284, 0.0), (ELBOW.q_max - 0.2, ELBOW.dq_max), (ELBOW.q_min + 0.01, -0.3)]


@functools.cache
def elbow_oracle(name: str):
    errors = StateErrors.of(ELBOW)
    n = 2 * robust_stopping_steps(ELBOW, errors)  # the campaign's robust horizon
    return ROBUST[name](ELBOW, errors, n_steps=n)


@pytest.mark.parametrize("state", ELBOW_STATES)
def test_elbow_drift_gets_an_inner_value_matching_core(state):
    """The Fig. 5 elbow (E / D = 0.278, no cycling box): the feedback program solves, lies
    inside the outer program and the dense value, and closes on core's closed form."""
    assert ELBOW.accel_error / ELBOW.ddq_max > math.sqrt(5.0) - 2.0
    socp, dense = elbow_oracle("socp").solve(*state), RobustDenseTimeOracle(ELBOW).solve(*state)
    assert socp.ok and dense.ok, (socp, dense)
    t = elbow_oracle("socp").tolerance().value + RobustDenseTimeOracle(ELBOW).tolerance().value
    assert socp.lb_outer <= socp.lb + t and socp.ub <= socp.ub_outer + t
    assert dense.lb <= socp.lb + t and socp.ub <= dense.ub + t
    errors = ErrorBounds(ddq=ELBOW.accel_error)
    lb, ub = robust_acc_bounds(
        np.array([state[0]]), np.array([state[1]]), ELBOW.limits, 0.01, errors
    )
    t = elbow_oracle("socp").tolerance().value
    assert abs(socp.lb - lb[0]) <= t and abs(socp.ub - ub[0]) <= t, (socp, lb, ub)


def test_elbow_drift_ipopt_twin_matches_the_socp():
    state = ELBOW_STATES[2]
    a, b = elbow_oracle("ipopt").solve(*state), elbow_oracle("socp").solve(*state)
    t = elbow_oracle("ipopt").tolerance().value + elbow_oracle("socp").tolerance().value
    assert a.ok and b.ok, (a, b)
    for field in ("lb", "ub", "lb_outer", "ub_outer"):
        assert abs(getattr(a, field) - getattr(b, field)) <= t, (field, a, b)
