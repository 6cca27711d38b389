"""The velocity bounds (core.velocity) against an independent reference, and in closed loops.

The reference is the truncated problem as a linear program, solved by HiGHS
(``scipy.optimize.linprog``): the commands ``v_0 .. v_{N-1}`` with ``v_{N-1} = 0`` (rest, which
is invariant), ``|v_k| <= dq_max``, ``ddq_min dt <= v_k - v_{k-1} <= ddq_max dt`` from
``v_{-1} = dq_prev`` and ``q_min <= q + dt (v_0 + ... + v_{k-1}) <= q_max`` for ``k = 1 .. N``;
``N`` is longer than any braking ramp of the limits, so its optimum is the infinite-horizon
one. It uses none of the closed form (no braking ramp, no lines, no square root).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import core
from core import Constraint, InvalidLimitsError, JointLimits

#: A linear program per state and millions of closed-loop joint-steps: tens of seconds.
pytestmark = pytest.mark.slow

#: The reference's tolerance, in units of dq_max (the contract of the bounds).
TOLERANCE = 1e-7


def horizon(dq_max: float, h_d: float, h_u: float) -> int:
    """Steps covering a stop from ``+-dq_max`` after a first step of up to ``2 dq_max``."""
    return int(np.ceil(2.0 * dq_max / min(h_d, h_u))) + 4


def reference(q, dq_prev, joint, dt):
    """``(lb, ub)`` of the truncated linear program, or ``None`` where it is infeasible."""
    q_min, q_max, dq_max, ddq_max, ddq_min = joint
    h_d, h_u = -ddq_min * dt, ddq_max * dt
    n = horizon(dq_max, h_d, h_u)
    # Differences: rows v_k - v_{k-1} (k >= 1), and v_0 - dq_prev.
    difference = np.eye(n) - np.eye(n, k=-1)
    step = np.zeros(n)
    step[0] = dq_prev
    # Positions q_k = q + dt * sum_{i < k} v_i, k = 1 .. n.
    position = dt * np.tril(np.ones((n, n)))
    a_ub = np.vstack([difference, -difference, position, -position])
    b_ub = np.concatenate([step + h_u, -step + h_d, np.full(n, q_max - q), np.full(n, q - q_min)])
    bounds = [(-dq_max, dq_max)] * (n - 1) + [(0.0, 0.0)]
    ends = []
    for sign in (1.0, -1.0):  # min v_0, then max v_0
        c = np.zeros(n)
        c[0] = sign
        result = linprog(c, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
        if result.status == 2:
            return None
        assert result.status == 0, result.message
        ends.append(result.x[0])
    return ends[0], ends[1]


@st.composite
def joints(draw):
    """One joint's limits and a time step: asymmetric command changes, ramps of 1 to 40 steps."""
    dt = draw(st.sampled_from([1e-3, 5e-3, 2e-2]))
    q_min = draw(st.floats(-2.0, 0.0))
    q_max = q_min + draw(st.floats(0.05, 3.0))
    dq_max = draw(st.floats(0.1, 3.0))
    h_d = dq_max / draw(st.floats(1.0, 40.0))
    h_u = dq_max / draw(st.floats(1.0, 40.0))
    return (q_min, q_max, dq_max, h_u / dt, -h_d / dt), dt


def limits_of(joint) -> JointLimits:
    q_min, q_max, dq_max, ddq_max, ddq_min = joint
    return JointLimits(q_min, q_max, dq_max, ddq_max, ddq_min)


@settings(max_examples=30, deadline=None)
@given(joints(), st.integers(0, 2**32 - 1))
def test_the_bounds_equal_the_linear_program_and_flag_exactly_its_infeasible_states(joint_dt, seed):
    """On states in the limits (a third near each limit, velocities beyond ``dq_max`` too):
    ``lb, ub`` equal the program's optimum to 1e-7 dq_max where it is feasible, and
    :func:`core.is_velocity_viable` is False exactly where it is infeasible. States whose
    interval is within 1e-6 dq_max of empty are left out (the program's own tolerance)."""
    joint, dt = joint_dt
    q_min, q_max, dq_max, _, _ = joint
    limits = limits_of(joint)
    rng = np.random.default_rng(seed)
    span = q_max - q_min
    near = 0.02 * span * rng.random(12)
    q = np.concatenate([q_max - near[:4], q_min + near[4:8], q_min + span * rng.random(4)])
    dq_prev = dq_max * rng.uniform(-1.2, 1.2, q.size)
    info = core.velocity_bounds_with_info(q[:, None], dq_prev[:, None], limits, dt)
    viable = core.is_velocity_viable(q[:, None], dq_prev[:, None], limits, dt)[:, 0]
    width = info.upper.min(axis=0)[:, 0] - info.lower.max(axis=0)[:, 0]
    for i in np.flatnonzero(np.abs(width) > 1e-6 * dq_max):
        expected = reference(q[i], dq_prev[i], joint, dt)
        assert viable[i] == (expected is not None), (q[i], dq_prev[i])
        if expected is not None:
            got = info.lb[i, 0], info.ub[i, 0]
            np.testing.assert_allclose(got, expected, rtol=0.0, atol=TOLERANCE * dq_max)


def test_the_program_is_infeasible_where_a_joint_cannot_stop_and_the_policy_brakes():
    """1 mm from ``q_max`` at the velocity limit, with command changes of 0.012 per step:
    unsaveable (the program too), and the interval is the one point of full braking."""
    joint, dt = (-1.0, 1.0, 1.5, 12.0, -12.0), 1e-3
    limits = limits_of(joint)
    assert reference(0.999, 1.5, joint, dt) is None
    assert not core.is_velocity_viable(0.999, 1.5, limits, dt)
    info = core.velocity_bounds_with_info(0.999, 1.5, limits, dt)
    assert info.repaired and not info.conflict
    assert info.lb == info.ub == pytest.approx(1.5 - 12.0 * dt, abs=1e-15)
    # Outside the limits, never viable, even where a command exists.
    assert not core.is_velocity_viable(1.0 + 1e-6, -1.0, limits, dt)


def test_huge_command_changes_give_the_one_step_boxes():
    """``ddq -> inf``: the position box ``(q_lim - q) / dt`` and the velocity box."""
    rng = np.random.default_rng(1)
    dt = 1e-3
    limits = JointLimits([-1.0, -0.3], [1.0, 2.0], [1.5, 0.5], 1e9, [-1e9, -3e9])
    q = limits.q_min + (limits.q_max - limits.q_min) * rng.random((2000, 2))
    dq_prev = rng.uniform(-2.0, 2.0, (2000, 2))
    lb, ub = core.velocity_bounds(q, dq_prev, limits, dt)
    box_lb = np.maximum((limits.q_min - q) / dt, -limits.dq_max)
    box_ub = np.minimum((limits.q_max - q) / dt, limits.dq_max)
    np.testing.assert_allclose(lb, box_lb, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ub, box_ub, rtol=1e-12, atol=1e-12)


def test_the_rows_are_the_one_step_box_velocity_ramp_and_window():
    limits = JointLimits(-1.0, 0.5, 3.0, 5.0, -4.0)
    dt = 1e-3
    info = core.velocity_bounds_with_info(0.49, 0.3, limits, dt)
    upper, lower = info.upper[:, 0], info.lower[:, 0]
    assert upper[Constraint.POSITION] == pytest.approx(10.0)
    assert lower[Constraint.POSITION] == pytest.approx(-1490.0)
    assert (upper[Constraint.VELOCITY], lower[Constraint.VELOCITY]) == (3.0, -3.0)
    assert upper[Constraint.ACCELERATION] == pytest.approx(0.305)
    assert lower[Constraint.ACCELERATION] == pytest.approx(0.296)
    # The ramp falls by 0.004 per step to rest within 10 / 1000 rad: S(v) <= 10.
    v = upper[Constraint.VIABILITY]
    ramp = np.maximum(v - 0.004 * np.arange(200), 0.0)
    assert ramp.sum() == pytest.approx(10.0, rel=1e-12)


def test_a_finite_jerk_limit_is_refused():
    limits = JointLimits(-1.0, 1.0, 1.0, 10.0, dddq_max=100.0)
    with pytest.raises(InvalidLimitsError, match="dddq_max is finite"):
        core.velocity_bounds(0.0, 0.0, limits, 1e-3)


def test_huge_distances_and_tiny_steps_stay_finite():
    """``R / h`` up to 1e80 and states clamped far beyond the limits: no overflow, no NaN;
    inside, the bounds are the command-change window (the ramp allows far more than
    ``dq_max``); far beyond a limit, full braking."""
    limits = JointLimits(-1e60, 1e60, 2.0, 1e-3)
    for dt in (1e-9, 1e-3, 10.0):
        q = [0.0, 1e59, -1e59, 1e300, -1e300]
        lb, ub = core.velocity_bounds(q, [0.0, 1.0, -1.0, 1.0, -1.0], limits, dt)
        assert np.isfinite(lb).all() and np.isfinite(ub).all() and (lb <= ub).all()
        np.testing.assert_allclose((ub - lb)[:3], 2e-3 * dt, rtol=1e-3)
        np.testing.assert_allclose(ub[3:], [1.0 - 1e-3 * dt, -1.0 + 1e-3 * dt], rtol=1e-9)


# --------------------------------------------------------------------------------------------
# Adversarial closed loops
# --------------------------------------------------------------------------------------------

#: Rates and simulated seconds: every joint reaches its limit (ramps below 0.4 s, ranges
#: crossed in at most 3 s).
RATES = [(1e-3, 4.0), (5e-3, 4.0), (2e-2, 4.0)]
POLICIES = ["upper", "lower", "random", "bang_bang"]
STATES, JOINTS = 64, 8


def random_limits(rng) -> JointLimits:
    span = rng.uniform(0.2, 1.5, JOINTS)
    q_min = rng.uniform(-1.0, 0.0, JOINTS)
    return JointLimits(
        q_min,
        q_min + span,
        rng.uniform(0.5, 2.0, JOINTS),
        rng.uniform(5.0, 50.0, JOINTS),
        -rng.uniform(5.0, 50.0, JOINTS),
    )


def closed_loop(policy, limits, dt, steps, rng):
    """Run ``policy`` on ``STATES`` copies of the joints from rest at random positions.

    Returns ``(q, v, worst)``: the final state and the worst violations (position, velocity,
    command change per dt) in the units of the limit; asserts no interval was ever empty.
    """
    calculator = core.VelocityBoundsCalculator(limits, dt)
    shape = (STATES, JOINTS)
    q = limits.q_min + (limits.q_max - limits.q_min) * rng.random(shape)
    v = np.zeros(shape)
    lb, ub, repaired = np.empty(shape), np.empty(shape), np.empty(shape, dtype=bool)
    worst = np.zeros(3)
    period = rng.integers(1, 50, shape)
    for k in range(steps):
        calculator(q, v, out=(lb, ub), repaired=repaired)
        assert not repaired.any() and (lb <= ub).all(), k
        if policy == "upper":
            command = ub.copy()
        elif policy == "lower":
            command = lb.copy()
        elif policy == "random":
            command = lb + (ub - lb) * rng.random(shape)
        else:
            command = np.where((k // period) % 2 == 0, ub, lb)
        change = (command - v) / dt
        worst[2] = max(worst[2], (change - limits.ddq_max).max(), (limits.ddq_min - change).max())
        worst[1] = max(worst[1], (np.abs(command) - limits.dq_max).max())
        v = command
        q = q + dt * v
        worst[0] = max(worst[0], (q - limits.q_max).max(), (limits.q_min - q).max())
    return q, v, worst


@pytest.mark.parametrize(("dt", "seconds"), RATES, ids=["1kHz", "200Hz", "50Hz"])
@pytest.mark.parametrize("policy", POLICIES)
def test_adversarial_closed_loops_break_no_limit(policy, dt, seconds):
    """Each loop: 64 states of 8 random joints, millions of joint-steps over the grid."""
    rng = np.random.default_rng(POLICIES.index(policy) + int(1 / dt))
    limits = random_limits(rng)
    steps = round(seconds / dt)
    q, v, worst = closed_loop(policy, limits, dt, steps, rng)
    assert (worst <= 1e-9).all(), worst
    if policy == "upper":
        # Saturating ub rides the braking ramp to rest at q_max: no chattering.
        np.testing.assert_array_equal(v, 0.0)
        ulps = np.abs(q - limits.q_max) / np.spacing(limits.q_max)
        assert ulps.max() <= 4, ulps.max()
    if policy == "lower":
        np.testing.assert_array_equal(v, 0.0)
        ulps = np.abs(q - limits.q_min) / np.spacing(np.abs(limits.q_min))
        assert ulps.max() <= 4, ulps.max()
