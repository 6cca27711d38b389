"""What every calculator's call promises beyond its bounds: a call that raises writes
nothing, ``repaired=`` reports the repairs as ``with_info`` does, limits outside the model's
condition warn once when the calculator is built, and the viability predicates share one
shape and one time-step error."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

import core
from core import (
    AccBoundsCalculator,
    ConditionWarning,
    ErrorBounds,
    InvalidOutputError,
    InvalidStateError,
    InvalidTimeStepError,
    JerkAccBoundsCalculator,
    JointLimits,
    RobustAccBoundsCalculator,
)
from core.kernel.batch import PARALLEL_MIN_SIZE

#: Seven joints inside every condition at 1 ms (the README's arm with a jerk limit).
LIMITS = JointLimits(
    q_min=[-1.70, -2.15, -3.05, -0.05, -3.06, -1.57, -3.06],
    q_max=[1.70, 1.05, 3.05, 2.62, 3.06, 2.09, 3.06],
    dq_max=[1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0],
    ddq_max=12.0,
    ddq_min=[-12.0, -12.0, -8.0, -12.0, -12.0, -12.0, -12.0],
    dddq_max=5000.0,
)
DT = 1e-3
ERRORS = ErrorBounds(ddq=0.5, q=1e-4, dq=1e-3)

BUILD = {
    "nominal": lambda limits, dt: AccBoundsCalculator(limits.without_jerk_limits(), dt),
    "robust": lambda limits, dt: RobustAccBoundsCalculator(
        limits.without_jerk_limits(), dt, ERRORS
    ),
    "jerk": lambda limits, dt: JerkAccBoundsCalculator(limits, dt),
}


@pytest.fixture(params=sorted(BUILD), scope="module")
def calculator(request):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConditionWarning)  # inside every condition
        return BUILD[request.param](LIMITS, DT)


def states(calculator, shape, seed=0):
    """The calculator's state arrays, in and around the limits (some intervals repaired)."""
    rng = np.random.default_rng(seed)
    span = LIMITS.q_max - LIMITS.q_min
    q = LIMITS.q_min - 0.05 * span + 1.1 * span * rng.random((*shape, 7))
    dq = LIMITS.dq_max * rng.uniform(-1.2, 1.2, (*shape, 7))
    ddq = rng.uniform(-13.0, 13.0, (*shape, 7))
    return (q, dq, ddq) if len(calculator.STATE) == 3 else (q, dq)


# --------------------------------------------------------------------------------------------
# A call that raises writes nothing
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [(), (40,), (PARALLEL_MIN_SIZE // 7 + 3,)])
@pytest.mark.parametrize("joint", [0, 6])
def test_a_call_that_raises_leaves_out_and_repaired_unwritten(calculator, shape, joint):
    """A NaN anywhere (the last joint of the last state, or the first) raises before any bound
    is written: on the single-state path, in a batch, and in a batch split over threads."""
    state = states(calculator, shape)
    last = (*(s - 1 for s in shape), joint)
    state[-1][last] = np.nan
    full = (*shape, 7)
    for repaired in (None, np.zeros(full, dtype=bool)):
        lb, ub = np.full(full, 7.0), np.full(full, 8.0)
        with pytest.raises(InvalidStateError, match=f"{calculator.STATE[-1]} is not finite"):
            calculator(*state, out=(lb, ub), repaired=repaired)
        assert (lb == 7.0).all() and (ub == 8.0).all()
        assert repaired is None or not repaired.any()


# --------------------------------------------------------------------------------------------
# repaired=
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [(), (300,), (5, 4)])
def test_repaired_is_the_mask_of_with_info(calculator, shape):
    state = states(calculator, shape, seed=3)
    info = calculator.with_info(*state)
    mask = np.empty(info.lb.shape, dtype=bool)
    lb, ub = calculator(*state, repaired=mask)
    np.testing.assert_array_equal(mask, info.repaired)
    np.testing.assert_array_equal(lb, info.lb)
    np.testing.assert_array_equal(ub, info.ub)
    assert 0 < mask.sum() < mask.size or shape == ()
    out = np.empty(info.lb.shape), np.empty(info.lb.shape)
    calculator(*state, out=out, repaired=mask)
    np.testing.assert_array_equal(out[0], info.lb)


def test_repaired_flags_a_state_outside_the_kernel(calculator):
    """Joint 0 at 1.5 rad/s 1 mm from ``q_max`` cannot stop (eq. (8): sqrt(2 * 12 * 1e-3) =
    0.15 rad/s): its interval is repaired, the others (at rest mid-range) are not."""
    state = [np.zeros(7) for _ in calculator.STATE]
    state[0][0], state[1][0] = LIMITS.q_max[0] - 1e-3, 1.5
    mask = np.zeros(7, dtype=bool)
    calculator(*state, out=(np.empty(7), np.empty(7)), repaired=mask)
    assert mask.tolist() == [True] + [False] * 6


@pytest.mark.parametrize(
    "mask",
    [
        np.zeros(7),
        np.zeros(6, dtype=bool),
        np.zeros(14, dtype=bool)[::2],
        [False] * 7,
    ],
    ids=["float", "short", "strided", "list"],
)
def test_a_repaired_array_that_cannot_be_written_is_refused(calculator, mask):
    state = states(calculator, ())
    with pytest.raises(InvalidOutputError, match="repaired") as caught:
        calculator(*state, repaired=mask)
    assert caught.value.field == "repaired"


def test_a_repaired_array_sharing_memory_with_the_bounds_is_refused(calculator):
    state = states(calculator, ())
    lb, ub = np.empty(7), np.empty(7)
    with pytest.raises(InvalidOutputError, match="repaired shares memory with lb"):
        calculator(*state, out=(lb, ub), repaired=lb.view(bool)[:7])


# --------------------------------------------------------------------------------------------
# Limits outside the model's condition: ConditionWarning
# --------------------------------------------------------------------------------------------

#: Joint 1 fails condition (11) at 10 ms: dq_max = 0.1 < dt ddq_max = 0.12.
OUTSIDE_11 = JointLimits([-1.0, -1.0], [1.0, 1.0], [2.0, 0.1], 12.0)
#: The reviewer's joint: q in [-0.5, -0.4932], dq_max 0.072, 9 / -4, J 300, 2 ms.
OUTSIDE_JERK = JointLimits(
    [-1.0, -0.5], [1.0, -0.4932], [2.0, 0.072], [10.0, 9.0], [-10.0, -4.0], [5000.0, 300.0]
)


#: Joint 1 satisfies (11) at 10 ms (0.14 > 0.12) but not the robust condition with ERRORS: a
#: braking step of (12 + 0.5) dt plus the velocity errors exceeds dq_max.
OUTSIDE_ROBUST = JointLimits([-1.0, -1.0], [1.0, 1.0], [2.0, 0.14], 12.0)


@pytest.mark.parametrize(
    ("build", "limits", "dt", "condition", "satisfies"),
    [
        (
            BUILD["nominal"],
            OUTSIDE_11,
            0.01,
            "condition (11)",
            core.satisfies_discretization_condition,
        ),
        (
            BUILD["robust"],
            OUTSIDE_ROBUST,
            0.01,
            "the robust condition",
            lambda limits, dt: core.satisfies_robust_discretization_condition(limits, dt, ERRORS),
        ),
        (
            BUILD["jerk"],
            OUTSIDE_JERK,
            2e-3,
            "the jerk condition",
            core.satisfies_jerk_discretization_condition,
        ),
    ],
    ids=["nominal", "robust", "jerk"],
)
def test_a_calculator_outside_its_condition_warns_naming_the_joints(
    build, limits, dt, condition, satisfies
):
    """Each model's own condition decides, and only the failing joint (1) is named; the
    nominal set of the robust case is inside (11), so the robust condition itself decides.
    Limits inside every condition (the fixture's) build without a warning."""
    assert satisfies(limits, dt).tolist() == [True, False]
    message = re.escape(f"joints [1] fail {condition}") + ".*no feasible continuation"
    with pytest.warns(ConditionWarning, match=message) as caught:
        build(limits, dt)
    assert len(caught) == 1


def test_the_function_forms_warn_once_per_limits():
    limits = JointLimits(-1.0, 1.0, 0.1 + 1e-9, 12.0)  # fails (11) at 10 ms; in no other test
    with pytest.warns(ConditionWarning) as caught:
        for _ in range(3):
            core.acc_bounds(0.0, 0.0, limits, 0.01)
            core.acc_bounds_with_info(0.5, 0.0, limits, 0.01)
    assert len(caught) == 1


# --------------------------------------------------------------------------------------------
# The predicates: one shape, one time-step error
# --------------------------------------------------------------------------------------------


def test_the_predicates_agree_with_eq_10_away_from_the_boundary():
    """Without a jerk limit and with zero errors, the jerk and robust predicates are eq. (10)
    (the three share ``(q, dq[, ddq_prev], limits, dt[, errors])``), on states of F at least
    1e-3 from the boundary of ``Vc`` in velocity (the discrete kernel equals ``Vc`` under (11))."""
    limits = JointLimits([-1.0, -0.5], [1.0, 0.8], [2.0, 1.5], [10.0, 8.0], [-10.0, -12.0])
    dt = 0.01
    rng = np.random.default_rng(8)
    q = limits.q_min + (limits.q_max - limits.q_min) * rng.random((4000, 2))
    dq = limits.dq_max * rng.uniform(-1.0, 1.0, (4000, 2))
    upper = np.sqrt(2.0 * -limits.ddq_min * np.maximum(limits.q_max - q, 0.0))
    lower = -np.sqrt(2.0 * limits.ddq_max * np.maximum(q - limits.q_min, 0.0))
    margin = np.minimum(np.abs(dq - upper), np.abs(dq - lower))
    keep = (margin > 1e-3).all(axis=1) & (np.abs(np.abs(dq) - limits.dq_max) > 1e-3).all(axis=1)
    q, dq = q[keep], dq[keep]
    viable = core.is_viable(q, dq, limits, dt)
    assert (~viable).sum() > 50 and viable.sum() > 1000
    np.testing.assert_array_equal(core.is_viable(q, dq, limits), viable)
    np.testing.assert_array_equal(core.is_jerk_viable(q, dq, 0.0, limits, dt), viable)
    np.testing.assert_array_equal(core.is_robust_viable(q, dq, limits, dt, ErrorBounds()), viable)


@pytest.mark.parametrize(
    "predicate",
    [
        lambda dt: core.is_viable(0.0, 0.0, LIMITS, dt),
        lambda dt: core.is_jerk_viable(0.0, 0.0, 0.0, LIMITS, dt),
        lambda dt: core.is_robust_viable(0.0, 0.0, LIMITS, dt, ERRORS),
        lambda dt: JerkAccBoundsCalculator(LIMITS, dt),
    ],
    ids=["is_viable", "is_jerk_viable", "is_robust_viable", "calculator"],
)
@pytest.mark.parametrize("dt", [0.0, -1e-3, np.nan, "1e-3", True])
def test_a_bad_time_step_is_an_invalid_time_step_error_naming_dt(predicate, dt):
    with pytest.raises(InvalidTimeStepError, match="dt must be") as caught:
        predicate(dt)
    assert isinstance(caught.value, InvalidStateError) and caught.value.field == "dt"
