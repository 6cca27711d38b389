"""The settling bounds (``settle=True``, docs/settling_bounds.md) against an exact reference.

The reference (``core_reference.SettleStep``) decides, in rational arithmetic, whether a
command leaves a next state from which the joint can stop *at rest at a sample* without
reversing: it sums that stop's sampled velocities (full braking, the remainder in the last
step) instead of inverting the closed form as the kernel does, and bisects for the interval.
"""

import core_reference as ref
import numpy as np
import pytest
from core_support import limits_of

from core import AccBoundsCalculator, acc_bounds, acc_bounds_with_info

SETS = {name: ref.PARAMETER_SETS[name] for name in ("fig3", "fig4", "asymmetric", "limits_1e4")}
SETS["asymmetric_reversed"] = ref.PARAMETER_SETS["asymmetric_reversed"]
SETS["fig1_dt_0.05"] = ref.PARAMETER_SETS["fig1_dt_0.05"]


def reference_interval(joint, dt, q, dq):
    """``(lb, ub)`` of the settling problem by bisection, or ``None`` when no command is found."""
    return ref.solve_problem_12(joint, dt, q, dq, problem=ref.SettleStep)


def settle_at(joint, dt, q, dq):
    info = acc_bounds_with_info(np.array([q]), np.array([dq]), limits_of(joint), dt, settle=True)
    return float(info.lb[0]), float(info.ub[0]), bool(info.repaired[0])


def near_limit_states(joint, rng, n, reach=0.3):
    """States of the exact kernel within ``reach`` of the range from a limit, stratified toward
    its boundaries (:func:`core_reference.sample_viable_states`)."""
    span = joint.q_max - joint.q_min
    q, dq = ref.sample_viable_states(joint, rng, 4 * n)
    near = np.minimum(joint.q_max - q, q - joint.q_min) <= reach * span
    return q[near][:n], dq[near][:n]


def uniform_near_limit_states(joint, rng, n, reach=0.3):
    """States uniform over the exact kernel within ``reach`` of the range from a limit."""
    span = joint.q_max - joint.q_min
    gap = reach * span * rng.uniform(size=n)
    q = np.where(rng.uniform(size=n) < 0.5, joint.q_max - gap, joint.q_min + gap)
    lo = np.maximum(ref.min_viable_velocity(q, joint), -joint.dq_max)
    hi = np.minimum(ref.max_viable_velocity(q, joint), joint.dq_max)
    return q, lo + rng.uniform(size=n) * (hi - lo)


@pytest.mark.parametrize("name", sorted(SETS))
def test_matches_the_exact_stop(name):
    joint, dt = SETS[name]
    q, dq = near_limit_states(joint, np.random.default_rng(7), 40)
    compared = 0
    for qi, dqi in zip(q, dq, strict=True):
        expected = reference_interval(joint, dt, float(qi), float(dqi))
        if expected is None:
            continue
        lb, ub, repaired = settle_at(joint, dt, float(qi), float(dqi))
        tol = 1e-9 * (joint.ddq_max - joint.ddq_min)
        assert not repaired
        assert lb == pytest.approx(expected[0], abs=tol), (qi, dqi)
        assert ub == pytest.approx(expected[1], abs=tol), (qi, dqi)
        compared += 1
    assert compared >= 20


@pytest.mark.parametrize("name", sorted(SETS))
def test_inside_the_exact_interval_and_almost_as_wide(name):
    """Inclusion, and at least 99% of Algorithm 3's width on average within 30% of a limit."""
    joint, dt = SETS[name]
    limits = limits_of(joint)
    q, dq = uniform_near_limit_states(joint, np.random.default_rng(11), 2000)
    exact_lb, exact_ub = acc_bounds(q, dq, limits, dt)
    lb, ub = acc_bounds(q, dq, limits, dt, settle=True)
    tol = 1e-9 * (joint.ddq_max - joint.ddq_min)
    assert np.all(lb >= exact_lb - tol) and np.all(ub <= exact_ub + tol)
    width = exact_ub - exact_lb
    wide = width > 0
    loss = 1.0 - np.mean((ub - lb)[wide] / width[wide])
    # the width lost scales with the layer's thickness relative to the range
    layer = max(joint.brake_up, joint.brake_down) * dt * dt / 8.0 / (joint.q_max - joint.q_min)
    assert loss <= 20.0 * layer, (loss, layer)
    if layer <= 1e-3:
        assert loss <= 0.01, loss


@pytest.mark.parametrize("name", sorted(SETS))
def test_the_lost_layer_is_brake_dt2_over_8(name):
    """Shifted ``|ddq_min| dt^2 / 8`` away from ``q_max``, the settling bound reaches the exact one.

    The stop at a sample covers at most ``B dt^2 / 8`` more than braking held through the
    apex, so the layer where the two differ is at most that thick in position.
    """
    joint, dt = SETS[name]
    limits = limits_of(joint)
    q, dq = near_limit_states(joint, np.random.default_rng(3), 2000)
    toward_upper = dq > 0
    q, dq = q[toward_upper], dq[toward_upper]
    layer = joint.brake_up * dt * dt / 8.0
    _, exact_ub = acc_bounds(q, dq, limits, dt)
    inside = q - layer >= joint.q_min
    _, shifted_ub = acc_bounds(q[inside] - layer, dq[inside], limits, dt, settle=True)
    tol = 1e-9 * (joint.ddq_max - joint.ddq_min)
    assert np.all(shifted_ub >= exact_ub[inside] - tol)
    # and the layer is not thinner: somewhere the unshifted settling bound is below the exact one
    _, ub = acc_bounds(q, dq, limits, dt, settle=True)
    assert np.any(ub < exact_ub - 1e-3 * (joint.ddq_max - joint.ddq_min))


def simulate(limits, dt, q, dq, command, steps):
    """Closed loop on the settling bounds; returns positions, velocities, commands, repairs."""
    calculator = AccBoundsCalculator(limits, dt, settle=True)
    history = []
    repairs = 0
    q, dq = np.array(q, float), np.array(dq, float)
    mask = np.zeros(q.shape, bool)
    for k in range(steps):
        lb, ub = calculator(q, dq, repaired=mask)
        repairs += int(mask.sum())
        a = command(k, q, dq, lb, ub)
        history.append((q.copy(), dq.copy(), a.copy()))
        q, dq = q + dt * dq + 0.5 * dt * dt * a, dq + dt * a
    return history, repairs


def peak_in_step(q, dq, a, dt):
    """Highest and lowest position within one step (continuous time)."""
    end = q + dt * dq + 0.5 * dt * dt * a
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(a != 0.0, -dq / a, -1.0)
    inside = (t > 0.0) & (t < dt)
    apex = np.where(inside, q + t * dq + 0.5 * t * t * a, q)
    return np.maximum.reduce([q, end, apex]), np.minimum.reduce([q, end, apex])


@pytest.mark.parametrize("name", sorted(SETS))
@pytest.mark.parametrize("side", ["ub", "lb"])
def test_saturating_the_bound_comes_to_rest_at_the_limit(name, side):
    joint, dt = SETS[name]
    limits = limits_of(joint)
    span = joint.q_max - joint.q_min
    limit = joint.q_max if side == "ub" else joint.q_min

    def push(k, q, dq, lb, ub):
        return ub if side == "ub" else lb

    steps = int(np.ceil(4.0 * span / (joint.dq_max * dt))) + int(
        np.ceil(4.0 * joint.dq_max / (min(joint.brake_up, joint.brake_down) * dt))
    )
    middle = 0.5 * (joint.q_min + joint.q_max)
    history, repairs = simulate(limits, dt, [middle], [0.0], push, steps)
    assert repairs == 0
    q = np.array([h[0][0] for h in history])
    dq = np.array([h[1][0] for h in history])
    a = np.array([h[2][0] for h in history])
    high, low = peak_in_step(q, dq, a, dt)
    assert np.all(high <= joint.q_max + 1e-9) and np.all(low >= joint.q_min - 1e-9)
    # the last quarter of the run is at rest at the limit, with zero command
    rest = slice(3 * steps // 4, None)
    acc_scale = joint.ddq_max - joint.ddq_min
    assert np.all(np.abs(a[rest]) <= 1e-9 * acc_scale)
    assert np.all(np.abs(dq[rest]) <= 1e-9 * joint.dq_max)
    assert np.all(np.abs(q[rest] - limit) <= 1e-6 * span)


def test_the_exact_bounds_saturated_in_fig_4_never_rest():
    """The paper's Fig. 4c, for contrast: saturating Algorithm 3 keeps the joint moving."""
    joint, dt = SETS["fig4"]
    exact = AccBoundsCalculator(limits_of(joint), dt)
    q, dq = np.array([0.0]), np.array([0.0])
    late = []
    for k in range(2000):
        _, a = exact(q, dq)
        if k >= 1000:
            late.append(abs(a[0]))
        q, dq = q + dt * dq + 0.5 * dt * dt * a, dq + dt * a
    assert np.mean(np.array(late) > 0.5 * joint.ddq_max) > 0.2


@pytest.mark.parametrize("name", sorted(SETS))
def test_random_commands_inside_the_bounds_keep_the_interval_non_empty(name):
    """Invariance: commands anywhere in ``[lb, ub]`` (ends included) never leave the set."""
    joint, dt = SETS[name]
    limits = limits_of(joint)
    rng = np.random.default_rng(5)
    q0, dq0 = near_limit_states(joint, rng, 64)
    inside = ~acc_bounds_with_info(q0, dq0, limits, dt, settle=True).repaired
    q0, dq0 = q0[inside], dq0[inside]
    assert q0.size >= 32

    def anywhere(k, q, dq, lb, ub):
        pick = rng.integers(0, 4, q.size)
        return np.select(
            [pick == 0, pick == 1], [lb, ub], lb + rng.uniform(size=q.size) * (ub - lb)
        )

    history, repairs = simulate(limits, dt, q0, dq0, anywhere, 600)
    assert repairs == 0
    for q, dq, a in history:
        high, low = peak_in_step(q, dq, a, dt)
        assert np.all(high <= joint.q_max + 1e-9) and np.all(low >= joint.q_min - 1e-9)
        assert np.all(np.abs(dq) <= joint.dq_max * (1 + 1e-12))


def test_settle_false_is_algorithm_3_bit_for_bit():
    joint, dt = SETS["asymmetric"]
    limits = limits_of(joint)
    q, dq = ref.random_states(np.random.default_rng(1), (500,), [joint])
    plain = acc_bounds(q, dq, limits, dt)
    off = acc_bounds(q, dq, limits, dt, settle=False)
    calc = AccBoundsCalculator(limits, dt, settle=False)(q, dq)
    for x, y, z in zip(plain, off, calc, strict=True):
        assert np.array_equal(x, y) and np.array_equal(x, z)


def test_settle_must_be_a_boolean():
    joint, dt = SETS["fig4"]
    with pytest.raises(TypeError, match="settle"):
        AccBoundsCalculator(limits_of(joint), dt, settle="false")
