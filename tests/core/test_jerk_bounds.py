"""The jerk-limited bounds (core.jerk.bounds) against the references of jerk_reference.py."""

from __future__ import annotations

import jerk_reference as ref
import numpy as np
import pytest
from core_support import limits_of
from hypothesis import given, settings
from hypothesis import strategies as st

import core
from core import InvalidLimitsError, InvalidStateError, JerkConstraint, JointLimits

#: Parameter sets ``(joint, dt)``: FR3 at 1 kHz, an asymmetric joint, the Fig. 4 joint with a
#: jerk limit, and a slow ramp (many steps) with strongly asymmetric acceleration limits.
SETS = {
    "fr3": (ref.JerkJoint(-1.0, 1.0, 2.0, 10.0, -10.0, 5000.0), 1e-3),
    "asymmetric": (ref.JerkJoint(-0.5, 0.8, 1.5, 8.0, -12.0, 300.0), 0.01),
    "fig4": (ref.JerkJoint(-2.0, 2.0, 2.0, 12.0, -12.0, 400.0), 0.01),
    "slow_ramp": (ref.JerkJoint(-1.0, 1.0, 3.0, 10.0, -5.0, 20.0), 0.01),
}


def scale(joint: ref.JerkJoint) -> float:
    return joint.ddq_max - joint.ddq_min


@st.composite
def states(draw, joint: ref.JerkJoint):
    """``(q, dq, ddq_prev)`` in and slightly around the limits."""
    span = joint.q_max - joint.q_min
    q = draw(st.floats(joint.q_min - 0.02 * span, joint.q_max + 0.02 * span))
    dq = draw(st.floats(-1.1 * joint.dq_max, 1.1 * joint.dq_max))
    ddq = draw(st.floats(1.1 * joint.ddq_min, 1.1 * joint.ddq_max))
    return q, dq, ddq


@pytest.mark.parametrize("name", SETS)
def test_every_set_satisfies_the_jerk_condition(name):
    joint, dt = SETS[name]
    assert core.satisfies_jerk_discretization_condition(limits_of(joint), dt).all()


@pytest.mark.parametrize("name", SETS)
@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_agrees_with_simulated_greedy_braking(name, data):
    joint, dt = SETS[name]
    q, dq, ddq = data.draw(states(joint))
    info = core.jerk_acc_bounds_with_info(q, dq, ddq, limits_of(joint), dt)
    lb, ub = ref.greedy_interval(joint, q, dq, ddq, dt)
    tol = 1e-9 * scale(joint)
    if lb > ub + tol:
        assert info.repaired[0]
    elif lb < ub - tol:
        assert not info.repaired[0]
        assert info.lb[0] == pytest.approx(lb, abs=tol)
        assert info.ub[0] == pytest.approx(ub, abs=tol)


@pytest.mark.parametrize("name", ["fr3", "asymmetric"])
def test_the_two_sides_are_the_exact_two_sided_interval(name):
    """On sets inside the condition, the greedy intersection is the exact interval (SOCP)."""
    joint, dt = SETS[name]
    limits = limits_of(joint)
    horizon = 400 if name == "fr3" else 150
    rng = np.random.default_rng(7)
    compared = 0
    for q, dq, ddq in ref.random_jerk_states(rng, joint, 12):
        exact = ref.socp_interval(joint, q, dq, ddq, dt, horizon)
        info = core.jerk_acc_bounds_with_info(q, dq, ddq, limits, dt)
        if exact is None:
            assert info.repaired[0]
            continue
        assert not info.repaired[0]
        assert info.lb[0] == pytest.approx(exact[0], abs=1e-5 * scale(joint))
        assert info.ub[0] == pytest.approx(exact[1], abs=1e-5 * scale(joint))
        compared += 1
    assert compared >= 3


@pytest.mark.parametrize("name", SETS)
def test_closed_loop_with_adversarial_commands_violates_nothing(name):
    """Commands anywhere in the bounds (ends included) keep every limit, and every next
    interval is non-empty: exactly, or up to rounding where the last command was an end of
    its interval and the state is on the boundary of the kernel (a single-point interval):
    there, the state moved by a relative 1e-12 away from the binding limit (in position and
    velocity, down or up) has a non-empty interval."""
    joint, dt = SETS[name]
    limits = limits_of(joint)
    calculator = core.JerkAccBoundsCalculator(limits, dt)
    rng = np.random.default_rng(11)
    starts = ref.random_jerk_states(rng, joint, 400)
    starts = starts[core.is_jerk_viable(starts[:, 0], starts[:, 1], starts[:, 2], limits, dt)]
    shift = 1e-12 * np.array([joint.q_max - joint.q_min, joint.dq_max])
    for q, dq, ddq in starts[:8]:
        x, v, prev = q, dq, ddq
        commands = []
        for _ in range(600):
            if not core.is_jerk_viable(x, v, prev, limits, dt)[0]:
                moved = np.array([x, v]) + np.array([[-1.0], [1.0]]) * shift
                assert core.is_jerk_viable(moved[:, :1], moved[:, 1:], prev, limits, dt).any()
            lb, ub = calculator(np.array([x]), np.array([v]), np.array([prev]))
            a = float(rng.choice([lb[0], ub[0], rng.uniform(lb[0], ub[0])]))
            commands.append(a)
            x, v, prev = x + v * dt + 0.5 * a * dt * dt, v + a * dt, a
        worst = ref.closed_loop_violations(joint, q, dq, ddq, commands, dt)
        assert max(worst.values()) <= 1e-9, worst


@pytest.mark.parametrize("name", SETS)
@settings(max_examples=100, deadline=None)
@given(data=st.data())
def test_just_above_the_bound_greedy_braking_violates(name, data):
    """Tightness: where a kinematic constraint sets ``ub``, the best continuation of ``ub + e``
    (greedy braking) violates a limit, and that of ``ub - e`` does not."""
    joint, dt = SETS[name]
    q, dq, ddq = data.draw(states(joint))
    info = core.jerk_acc_bounds_with_info(q, dq, ddq, limits_of(joint), dt)
    binding = info.active_upper[0] in (
        JerkConstraint.POSITION,
        JerkConstraint.PEAK_VELOCITY,
        JerkConstraint.PEAK_POSITION,
    )
    e = 1e-7 * scale(joint)
    window = info.upper[: JerkConstraint.ACCELERATION + 1, 0].min()
    if info.repaired[0] or not binding or info.ub[0] - e < info.lb[0] or info.ub[0] + e > window:
        return
    assert not ref.greedy_admissible(joint, q, dq, info.ub[0] + e, dt)
    assert ref.greedy_admissible(joint, q, dq, info.ub[0] - e, dt)


@pytest.mark.parametrize("name", SETS)
def test_mirror_symmetry(name):
    joint, dt = SETS[name]
    limits = limits_of(joint)
    rng = np.random.default_rng(3)
    q, dq, ddq = ref.random_jerk_states(rng, joint, 2000).T
    lb, ub = core.jerk_acc_bounds(q, dq, ddq, limits, dt)
    mirror_lb, mirror_ub = core.jerk_acc_bounds(-q, -dq, -ddq, limits_of(joint.mirrored()), dt)
    np.testing.assert_array_equal(mirror_lb, -ub)
    np.testing.assert_array_equal(mirror_ub, -lb)


@pytest.mark.parametrize("dddq_max", [None, np.inf, 1e300])
def test_without_a_jerk_limit_the_bounds_are_algorithm_3_bit_for_bit(dddq_max):
    """``dddq_max`` infinite, or so large that the window covers the acceleration box."""
    limits = JointLimits([-1.0, -0.3], [1.0, 2.0], [2.0, 0.7], [10.0, 4.0], [-10.0, -9.0], dddq_max)
    rng = np.random.default_rng(5)
    q = rng.uniform(-1.5, 2.5, size=(3000, 2))
    dq = rng.uniform(-3.0, 3.0, size=(3000, 2))
    ddq = rng.uniform(-9.0, 4.0, size=(3000, 2)) if dddq_max else rng.normal(size=(3000, 2)) * 1e3
    for dt in (1e-3, 0.05):
        expected = core.acc_bounds(q, dq, limits.without_jerk_limits(), dt)
        actual = core.jerk_acc_bounds(q, dq, ddq, limits, dt)
        np.testing.assert_array_equal(actual[0], expected[0])
        np.testing.assert_array_equal(actual[1], expected[1])


def test_the_fr3_probe_state_has_no_jerk_feasible_continuation():
    """FR3 limits at 1 kHz: at q_max - 0.205 with dq = 2 and ddq_prev = 10 Algorithm 3 admits
    all of [-10, 10], but even the strongest braking the jerk limit allows overshoots."""
    joint = ref.JerkJoint(-2.0, 2.0, 2.62, 10.0, -10.0, 5000.0)
    limits, dt, state = limits_of(joint), 1e-3, (2.0 - 0.205, 2.0, 10.0)
    lb, ub = core.acc_bounds(state[0], state[1], limits.without_jerk_limits(), dt)
    assert (lb[0], ub[0]) == (-10.0, 10.0)
    info = core.jerk_acc_bounds_with_info(*state, limits, dt)
    assert info.repaired[0] and not core.is_jerk_viable(*state, limits, dt)[0]
    assert info.lb[0] == info.ub[0] == 5.0  # the window's strongest braking
    assert not ref.greedy_admissible(joint, *state[:2], 5.0, dt)


@pytest.mark.parametrize("name", SETS)
def test_extreme_states_give_finite_bounds_in_the_window(name):
    joint, dt = SETS[name]
    limits = limits_of(joint)
    values = np.array([-1e300, -1e10, -1.0, -1e-300, 0.0, 1e-300, 1.0, 1e10, 1e300])
    q, dq, ddq = (a.ravel() for a in np.meshgrid(values, values, values, indexing="ij"))
    lb, ub = core.jerk_acc_bounds(q, dq, ddq, limits, dt)
    step = joint.dddq_max * dt
    window_lo = np.clip(ddq - step, joint.ddq_min, joint.ddq_max)
    window_hi = np.clip(ddq + step, joint.ddq_min, joint.ddq_max)
    assert np.isfinite(lb).all() and np.isfinite(ub).all() and (lb <= ub).all()
    assert (lb >= window_lo).all() and (ub <= window_hi).all()


def test_bounds_stay_inside_the_jerk_window_and_the_acceleration_limits():
    joint, dt = SETS["asymmetric"]
    rng = np.random.default_rng(9)
    q, dq, ddq = ref.random_jerk_states(rng, joint, 5000).T
    ddq = ddq * 1.5
    lb, ub = core.jerk_acc_bounds(q, dq, ddq, limits_of(joint), dt)
    step = joint.dddq_max * dt
    inside = (ddq >= joint.ddq_min - step) & (ddq <= joint.ddq_max + step)
    assert (lb <= ub).all()
    assert (lb >= joint.ddq_min).all() and (ub <= joint.ddq_max).all()
    assert (lb[inside] >= ddq[inside] - step).all() and (ub[inside] <= ddq[inside] + step).all()


def test_calculator_writes_into_out_and_broadcasts():
    limits = JointLimits(-1.0, 1.0, 2.0, 10.0, dddq_max=[5000.0, 100.0, np.inf])
    calculator = core.JerkAccBoundsCalculator(limits, 1e-3)
    q, dq, ddq = np.zeros((4, 3)), np.linspace(-1.0, 1.0, 12).reshape(4, 3), np.zeros(3)
    lb, ub = np.empty((4, 3)), np.empty((4, 3))
    result = calculator(q, dq, ddq, out=(lb, ub))
    assert result[0] is lb and result[1] is ub
    expected = core.jerk_acc_bounds(q, dq, np.broadcast_to(ddq, (4, 3)), limits, 1e-3)
    np.testing.assert_array_equal(lb, expected[0])
    np.testing.assert_array_equal(ub, expected[1])
    info = calculator.with_info(q, dq, ddq)
    assert info.lower.shape == info.upper.shape == (len(JerkConstraint), 4, 3)
    np.testing.assert_array_equal(info.upper[JerkConstraint.WINDOW, :, 2], np.inf)


def test_conflicts_are_the_repairs_where_both_sides_bind():
    """A conflict (``JerkAccBounds.conflict``) is a repair where each side's kinematic bound
    (position, peak velocity, peak position) is strictly tighter than the window within the
    acceleration limits, read off the per-constraint rows."""
    limits = JointLimits(
        [-1.0, -0.5, -2.0],
        [1.0, 0.8, 0.5],
        [2.0, 1.5, 3.0],
        [10.0, 8.0, 6.0],
        [-10.0, -12.0, -2.0],
        dddq_max=[5000.0, 300.0, np.inf],
    )
    rng = np.random.default_rng(3)
    span = limits.q_max - limits.q_min
    q = limits.q_min - 0.1 * span + 1.2 * span * rng.random((20000, 3))
    dq = limits.dq_max * rng.uniform(-1.2, 1.2, (20000, 3))
    acc_span = limits.ddq_max - limits.ddq_min
    ddq = limits.ddq_min + acc_span * rng.uniform(-0.1, 1.1, (20000, 3))
    info = core.jerk_acc_bounds_with_info(q, dq, ddq, limits, 1e-3)
    kinematic = slice(JerkConstraint.POSITION, None)
    box = slice(JerkConstraint.WINDOW, JerkConstraint.POSITION)
    low_binds = info.lower[kinematic].max(axis=0) > info.lower[box].max(axis=0)
    high_binds = info.upper[kinematic].min(axis=0) < info.upper[box].min(axis=0)
    window_empty = info.lower[box].max(axis=0) > info.upper[box].min(axis=0)
    expected = info.repaired & low_binds & high_binds & ~window_empty
    np.testing.assert_array_equal(info.conflict, expected)
    assert info.conflict.any() and (info.repaired & ~info.conflict).any()


def test_bad_input_raises_naming_field_and_joint():
    with pytest.raises(InvalidLimitsError, match=r"dddq_max\[1\]"):
        JointLimits(-1.0, 1.0, 2.0, 10.0, dddq_max=[5.0, -1.0])
    with pytest.raises(InvalidLimitsError, match=r"dddq_max\[0\]"):
        JointLimits(-1.0, 1.0, 2.0, 10.0, dddq_max=[np.nan, 1.0])
    with pytest.raises(InvalidLimitsError, match="dddq_max"):
        JointLimits(-1.0, 1.0, 2.0, 10.0, dddq_max=[[1.0]])
    limits = JointLimits(-1.0, 1.0, 2.0, 10.0, dddq_max=[5000.0, 5000.0])
    with pytest.raises(InvalidStateError, match="ddq_prev is not finite at joint 1"):
        core.jerk_acc_bounds([0.0, 0.0], [0.0, 0.0], [0.0, np.nan], limits, 1e-3)
    with pytest.raises(InvalidStateError, match="dq is not finite at joint 0"):
        core.jerk_acc_bounds([0.0, 0.0], [np.inf, 0.0], [0.0, 0.0], limits, 1e-3)
    with pytest.raises(InvalidStateError, match="do not broadcast"):
        core.jerk_acc_bounds([0.0, 0.0], [0.0, 0.0], [0.0, 0.0, 0.0], limits, 1e-3)
    with pytest.raises(InvalidStateError, match="dt"):
        core.jerk_acc_bounds(0.0, 0.0, 0.0, limits, 0.0)
    with pytest.raises(core.InvalidOutputError, match="out lb must be a float64 array of shape"):
        core.JerkAccBoundsCalculator(limits, 1e-3)(
            [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], out=(np.empty(3), np.empty(3))
        )
    with pytest.raises(InvalidLimitsError, match=r"dddq_max\[0\].*outside the jerk kernel"):
        core.jerk_acc_bounds(0.0, 0.0, 0.0, JointLimits(-1.0, 1.0, 2.0, 10.0, dddq_max=1e-9), 1e-3)


def test_limits_carry_the_jerk_limit():
    limits = JointLimits(-1.0, 1.0, 2.0, 10.0, dddq_max=[5000.0, np.inf])
    np.testing.assert_array_equal(limits.has_jerk_limits, [True, False])
    np.testing.assert_array_equal(limits.mirrored().dddq_max, limits.dddq_max)
    np.testing.assert_array_equal(limits.with_acc_limits(5.0).dddq_max, limits.dddq_max)
    assert limits.as_dict()["dddq_max"] == [5000.0, np.inf]
    assert "dddq_max" not in JointLimits(-1.0, 1.0, 2.0, 10.0).as_dict()
    np.testing.assert_array_equal(JointLimits(-1.0, 1.0, 2.0, 10.0).dddq_max, [np.inf])


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # outside it on purpose
def test_the_condition_separates_the_measured_examples():
    """Range 0.01 with J = 200 needs a recovery of about ddq^3 / J^2 = 0.025 rad: outside the
    condition, and there the intersection of the two sides is not the exact interval (SOCP,
    at a state found by a random search); range 0.05 with J = 300 is inside. Larger jerk
    limits only help."""
    dt = 0.01
    outside = ref.JerkJoint(0.0, 0.01, 0.3, 10.0, -10.0, 200.0)
    inside = ref.JerkJoint(0.0, 0.05, 0.3, 10.0, -10.0, 300.0)
    assert not core.satisfies_jerk_discretization_condition(limits_of(outside), dt)[0]
    assert core.satisfies_jerk_discretization_condition(limits_of(inside), dt)[0]
    faster = limits_of(outside).with_jerk_limits([200.0 * 2.0**k for k in range(8)])
    ok = core.satisfies_jerk_discretization_condition(faster, dt)
    assert not ok[0] and ok[-1] and (np.diff(ok.astype(int)) >= 0).all()
    state = (0.004299360224369788, 0.2625045370814959, -3.9953540205991276)
    exact = ref.socp_interval(outside, *state, dt, 120)
    info = core.jerk_acc_bounds_with_info(*state, limits_of(outside), dt)
    assert exact is not None and not info.repaired[0]
    assert max(abs(exact[0] - info.lb[0]), abs(exact[1] - info.ub[0])) > 1e-2


@pytest.mark.parametrize("name", SETS)
def test_the_rows_of_with_info_give_the_bounds(name):
    """Outside repairs ``lb`` is the largest lower row and ``ub`` the smallest upper row."""
    joint, dt = SETS[name]
    rng = np.random.default_rng(17)
    q, dq, ddq = ref.random_jerk_states(rng, joint, 3000).T
    info = core.jerk_acc_bounds_with_info(q, dq, ddq, limits_of(joint), dt)
    keep = ~info.repaired
    np.testing.assert_array_equal(info.lb[keep], info.lower.max(axis=0)[keep])
    np.testing.assert_array_equal(info.ub[keep], info.upper.min(axis=0)[keep])
    np.testing.assert_array_equal(
        info.lb, core.jerk_acc_bounds(q, dq, ddq, limits_of(joint), dt)[0]
    )
