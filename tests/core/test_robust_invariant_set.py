"""When robust bounds exist at all (the exact criterion of the empty kernel) and where their
guarantee holds (the invariant set ``H_E``), against references built from Algorithm 3."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from core import (
    EmptyRobustKernelError,
    ErrorBounds,
    JointLimits,
    RobustAccBoundsCalculator,
    acc_bounds_with_info,
    is_viable,
    robust_acc_bounds_with_info,
    satisfies_robust_discretization_condition,
)
from core.robust.invariant_set import in_robust_invariant_set
from core.robust.viability import (
    empty_kernel_reasons,
    next_state_extents,
    robust_witness,
    widest_box,
)

#: Limits are drawn at random, inside or outside the model's condition; what is tested holds
#: in both, so the warning of a calculator built outside it is not asked for here.
pytestmark = pytest.mark.filterwarnings("ignore::core.ConditionWarning")


def reference_interval(q_hat, dq_hat, limits: JointLimits, dt: float, errors: ErrorBounds):
    """The robust interval from Algorithm 3's own constraints (not the robust kernel's code):
    the upper side at the corner ``(q_hat + eq, dq_hat + edq)`` with the braking
    ``|ddq_min| - E``, minus ``E``; the lower side mirrored; then the command's limits."""
    acc_error, eq, edq = errors.per_joint(limits.n_joints)
    reduced = JointLimits(
        limits.q_min, limits.q_max, limits.dq_max, limits.ddq_max - acc_error,
        limits.ddq_min + acc_error,
    )  # fmt: skip
    upper = acc_bounds_with_info(q_hat + eq, dq_hat + edq, reduced, dt).upper[:3].min(axis=0)
    lower = acc_bounds_with_info(q_hat - eq, dq_hat - edq, reduced, dt).lower[:3].max(axis=0)
    return np.maximum(lower + acc_error, limits.ddq_min), np.minimum(
        upper - acc_error, limits.ddq_max
    )


def test_the_reference_interval_is_the_robust_one():
    limits = JointLimits(-0.5, 0.5, 2.0, 10.0, -7.0)
    errors = ErrorBounds(ddq=1.5, q=0.01, dq=0.05)
    q, dq = np.meshgrid(np.linspace(-0.5, 0.5, 41), np.linspace(-2.0, 2.0, 41))
    q, dq = q.reshape(-1, 1), dq.reshape(-1, 1)
    low, high = reference_interval(q, dq, limits, 0.05, errors)
    robust = robust_acc_bounds_with_info(q, dq, limits, 0.05, errors)
    fine = ~robust.repaired
    assert fine.sum() > 100 and (~fine).sum() > 100
    np.testing.assert_allclose(robust.lb[fine], low[fine], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(robust.ub[fine], high[fine], rtol=1e-9, atol=1e-9)
    assert np.all(low[~fine] > high[~fine])


def test_no_state_has_a_robust_interval_so_the_error_is_refused():
    """E = 9.9 of 10: the step's two worst velocities end 2 E dt = 1.98 apart, and the
    widest box of K_E spans 2 sqrt(0.1 (1 - E dt^2)) = 0.60: empty on a 400 x 400 grid."""
    limits, dt, errors = JointLimits(-0.5, 0.5, 2.0, 10.0), 0.1, ErrorBounds(ddq=9.9)
    with pytest.raises(EmptyRobustKernelError, match=r"joint 0: .*next states .*does not fit"):
        RobustAccBoundsCalculator(limits, dt, errors)
    q, dq = np.meshgrid(np.linspace(-0.5, 0.5, 400), np.linspace(-2.0, 2.0, 400))
    low, high = reference_interval(q.reshape(-1, 1), dq.reshape(-1, 1), limits, dt, errors)
    assert np.all(low > high)
    # Just inside the criterion (E = 9.05: 2 E dt = 1.81 against a widest box of
    # 2 sqrt(0.95 (1 - E dt^2)) = 1.86) the witness has an interval.
    inside = ErrorBounds(ddq=9.05)
    q_hat, dq_hat, a = robust_witness(limits, dt, inside)
    result = RobustAccBoundsCalculator(limits, dt, inside).with_info(q_hat, dq_hat)
    assert not result.repaired[0] and result.lb[0] <= a[0] <= result.ub[0]


@st.composite
def joint_errors(draw):
    """One joint, a time step and errors up to the scales where the kernel empties."""
    span = 10.0 ** draw(st.floats(-2.0, 1.0))
    ddq_max = 10.0 ** draw(st.floats(-1.0, 2.0))
    ddq_min = -ddq_max * 10.0 ** draw(st.floats(-0.3, 0.3))
    dq_max = 10.0 ** draw(st.floats(-1.0, 0.5)) * np.sqrt(ddq_max * span)
    dt = 10.0 ** draw(st.floats(-3.0, -0.3))
    brake = min(ddq_max, -ddq_min)
    acc_error = brake * draw(st.floats(0.0, 1.2))
    eq = span * draw(st.sampled_from([0.0, 1.0])) * 10.0 ** draw(st.floats(-4.0, -0.3))
    edq = dq_max * draw(st.sampled_from([0.0, 1.0])) * 10.0 ** draw(st.floats(-4.0, 0.0))
    limits = JointLimits(0.0, span, dq_max, ddq_max, ddq_min)
    return limits, dt, ErrorBounds(acc_error, eq, edq)


@settings(max_examples=300, deadline=None)
@given(joint_errors(), st.integers(0, 2**32 - 1))
def test_the_kernel_is_refused_iff_no_measured_state_has_a_robust_interval(case, seed):
    """Accepted: the witness state has a non-empty interval containing its command.
    Refused: no state of a dense grid and of the box's boundary does (the reference)."""
    limits, dt, errors = case
    refused = np.logical_or.reduce(list(empty_kernel_reasons(limits, dt, errors).values()))[0]
    if not refused:
        position, velocity = next_state_extents(limits, dt, errors)
        # Not on the boundary itself, where the kernel's rounding decides.
        assume(widest_box(limits, errors, position)[1][0] > velocity[0] * (1.0 + 1e-9) + 1e-300)
        q_hat, dq_hat, a = robust_witness(limits, dt, errors)
        result = RobustAccBoundsCalculator(limits, dt, errors).with_info(q_hat, dq_hat)
        rounding = 1e-9 * float(limits.ddq_max[0])
        assert not result.repaired[0]
        assert result.lb[0] - rounding <= a[0] <= result.ub[0] + rounding
        return
    brake = min(limits.ddq_max[0], -limits.ddq_min[0])
    with pytest.raises(EmptyRobustKernelError, match="braking" if errors.ddq[0] >= brake else None):
        RobustAccBoundsCalculator(limits, dt, errors)
    if errors.ddq[0] >= brake:
        return  # no braking is left against the error: no state of K_E moves toward a limit
    span, dq_max = float(limits.q_max[0]), float(limits.dq_max[0])
    rng = np.random.default_rng(seed)
    q = np.concatenate([np.linspace(-0.1, 1.1, 301) * span, rng.uniform(0.0, span, 3000)])
    dq = np.concatenate([np.linspace(-1.1, 1.1, 301) * dq_max, rng.uniform(-1, 1, 3000) * dq_max])
    grid_q, grid_dq = np.meshgrid(q[:301], dq[:301])
    states = np.concatenate([grid_q.ravel(), q[301:]]), np.concatenate([grid_dq.ravel(), dq[301:]])
    with np.errstate(invalid="ignore"):
        low, high = reference_interval(states[0][:, None], states[1][:, None], limits, dt, errors)
    assert not np.any(low <= high)


# Item: the state of the robust condition's counterexample, in K_E and outside H_E.
CORNER_LIMITS, CORNER_ERRORS, CORNER_DT = JointLimits(0.0, 0.2, 0.3, 2.0), ErrorBounds(q=2e-4), 0.1


def test_a_state_of_the_kernel_outside_the_invariant_set_is_flagged():
    """(1.5e-4, 0.2): in K_E (= Vc, E = 0), the robust condition holds, but the box reaches
    below q_min while moving away from it at 0.2 rad/s, faster than any trajectory within
    the limits can (sqrt(2 ddq_max q) = 0.024): a conflict, and the next velocity would
    exceed dq_max by 17 %. The flag says so; a reachable neighbour is not flagged."""
    limits, errors, dt = CORNER_LIMITS, CORNER_ERRORS, CORNER_DT
    assert satisfies_robust_discretization_condition(limits, dt, errors)[0]
    assert is_viable([1.5e-4], [0.2], limits)[0]
    result = robust_acc_bounds_with_info([1.5e-4], [0.2], limits, dt, errors)
    assert result.conflict[0]
    assert (0.2 + dt * result.lb[0]) / 0.3 == pytest.approx(1.1667, abs=1e-3)
    assert not in_robust_invariant_set([1.5e-4], [0.2], limits, errors)[0]
    assert in_robust_invariant_set([0.02], [0.2], limits, errors)[0]
    assert not robust_acc_bounds_with_info([0.02], [0.2], limits, dt, errors).conflict[0]


def invariant_envelopes(q, limits: JointLimits, errors: ErrorBounds):
    """``H_E``'s velocity range at ``q``, from its definition (the robust kernel's curves
    (8)-(9) with the brakings ``-+ E``, and the reachable curves with ``+ E``)."""
    acc_error = errors.ddq[0]
    q_min, q_max, dq_max = limits.q_min[0], limits.q_max[0], limits.dq_max[0]
    up, down = -limits.ddq_min[0], limits.ddq_max[0]
    top = np.minimum.reduce(
        [
            np.full_like(q, dq_max),
            np.sqrt(2 * (up - acc_error) * (q_max - q)),
            np.sqrt(2 * (down + acc_error) * (q - q_min)),
        ]
    )
    bottom = -np.minimum.reduce(
        [
            np.full_like(q, dq_max),
            np.sqrt(2 * (down - acc_error) * (q - q_min)),
            np.sqrt(2 * (up + acc_error) * (q_max - q)),
        ]
    )
    return bottom, top


@settings(max_examples=100, deadline=None)
@given(joint_errors(), st.floats(-0.1, 1.1), st.floats(-1.1, 1.1))
def test_the_flag_is_whether_the_estimation_box_meets_the_invariant_set(case, x, v):
    """Against a sweep of the box's positions: where some sampled position's velocity range
    of H_E meets the box's, the state is not flagged; where it is not flagged, some sampled
    position comes within the sweep's resolution (the envelopes are square roots, so a
    position step h moves them by at most sqrt(2 alpha h))."""
    limits, _, errors = case
    assume(errors.ddq[0] < 0.95 * min(limits.ddq_max[0], -limits.ddq_min[0]))
    span, dq_max = limits.q_max[0], limits.dq_max[0]
    q_hat, dq_hat = x * span, v * dq_max
    eq, edq = errors.q[0], errors.dq[0]

    def gap(q):  # how far the box's velocities are from H_E's at each position q
        with np.errstate(invalid="ignore"):
            bottom, top = invariant_envelopes(np.clip(q, 0.0, span), limits, errors)
        gap = np.maximum(bottom - (dq_hat + edq), (dq_hat - edq) - top)
        return np.where((q >= 0.0) & (q <= span), gap, np.inf)

    flag = in_robust_invariant_set([q_hat], [dq_hat], limits, errors)[0]
    positions = np.linspace(q_hat - eq, q_hat + eq, 20001)
    if np.min(gap(positions)) <= 0.0:
        assert flag
    if flag:
        widened = np.linspace(q_hat - eq - 1e-9 * span, q_hat + eq + 1e-9 * span, 20001)
        step = widened[1] - widened[0]
        alpha = max(limits.ddq_max[0], -limits.ddq_min[0]) + errors.ddq[0]
        assert np.min(gap(np.clip(widened, 0.0, span))) <= 2.0 * np.sqrt(2.0 * alpha * step)


@settings(max_examples=25, deadline=None)
@given(joint_errors(), st.integers(0, 2**32 - 1))
def test_closed_loops_in_the_invariant_set_stay_in_it_without_conflicts(case, seed):
    """From rest, adversarial commands of the robust interval, constant errors of +-E and
    measurements at the corners of the box: the true state stays in H_E, every measured
    state is flagged as consistent with it, and no step is a conflict."""
    limits, dt, errors = case
    assume(satisfies_robust_discretization_condition(limits, dt, errors)[0])
    calculator = RobustAccBoundsCalculator(limits, dt, errors)
    acc_error, eq, edq = (float(x[0]) for x in errors.per_joint(1))
    span = float(limits.q_max[0])
    rng = np.random.default_rng(seed)
    loops = 64
    q = rng.uniform(0.1, 0.9, loops) * span
    dq = np.zeros(loops)
    toward = rng.choice([-1.0, 1.0], loops)
    # The flags with errors a few ulps larger: states on the boundary of H_E stay in it.
    slack = ErrorBounds(acc_error, eq + 1e-9 * span, edq + 1e-9 * float(limits.dq_max[0]))
    for _ in range(200):
        q_hat = q + rng.choice([-1.0, 1.0], loops) * eq * (rng.random(loops) < 0.7)
        dq_hat = dq + rng.choice([-1.0, 1.0], loops) * edq * (rng.random(loops) < 0.7)
        assert in_robust_invariant_set(q_hat[:, None], dq_hat[:, None], limits, slack).all()
        result = calculator.with_info(q_hat[:, None], dq_hat[:, None])
        assert not result.conflict.any()
        lb, ub = result.lb[:, 0], result.ub[:, 0]
        a = np.where(toward > 0, ub, lb)
        e = toward * acc_error * (rng.random(loops) < 0.8)
        q, dq = q + dq * dt + 0.5 * (a + e) * dt * dt, dq + (a + e) * dt
        assert in_robust_invariant_set(q[:, None], dq[:, None], limits, slack).all()
        toward = np.where(rng.random(loops) < 0.05, -toward, toward)
