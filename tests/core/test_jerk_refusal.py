"""The bounds whose model has no jerk limit (Algorithm 3, the robust bounds, the heuristics)
refuse limits with a finite ``dddq_max`` instead of ignoring it; without one (``None`` or
every joint ``inf``) they are unchanged, and the jerk-limited bounds take it."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import core
import core.paper
from core import ErrorBounds, InvalidLimitsError, JointLimits

from . import reference as ref

DT = 0.01
ERRORS = ErrorBounds(ddq=0.5)
#: Three joints; the jerk limit of 100 rad/s^3 is finite at joints 0 and 2 only.
BOX = dict(q_min=[-1.0, -2.0, -0.5], q_max=[1.0, 2.0, 1.5], dq_max=[2.0, 1.0, 3.0], ddq_max=10.0)
JERK_LIMITED = JointLimits(**BOX, dddq_max=[100.0, np.inf, 100.0])

#: Every function and calculator of a model without a jerk limit, by name.
REFUSING = {
    "acc_bounds": lambda limits: core.acc_bounds(0.0, 0.0, limits, DT),
    "acc_bounds_with_info": lambda limits: core.acc_bounds_with_info(0.0, 0.0, limits, DT),
    "AccBoundsCalculator": lambda limits: core.AccBoundsCalculator(limits, DT),
    "robust_acc_bounds": lambda limits: core.robust_acc_bounds(0.0, 0.0, limits, DT, ERRORS),
    "robust_acc_bounds_with_info": lambda limits: core.robust_acc_bounds_with_info(
        0.0, 0.0, limits, DT, ERRORS
    ),
    "RobustAccBoundsCalculator": lambda limits: core.RobustAccBoundsCalculator(limits, DT, ERRORS),
    "is_robust_viable": lambda limits: core.is_robust_viable(0.0, 0.0, limits, DT, ERRORS),
    "naive_acc_bounds": lambda limits: core.naive_acc_bounds(0.0, 0.0, limits, DT),
    "braking_distance_acc_bounds": lambda limits: core.braking_distance_acc_bounds(
        0.0, 0.0, limits, DT
    ),
    "acc_bounds_from_pos_limits": lambda limits: core.paper.acc_bounds_from_pos_limits(
        0.0, 0.0, limits, DT
    ),
}
#: What each suggests instead: the jerk-limited bounds, or their predicate.
INSTEAD = {name: ("core.jerk_acc_bounds", "core.JerkAccBoundsCalculator") for name in REFUSING}
REFUSING["is_viable"] = lambda limits: core.is_viable(0.0, 0.0, limits, DT)
INSTEAD["is_viable"] = ("core.is_jerk_viable",)


@pytest.mark.parametrize("name", sorted(REFUSING))
def test_a_finite_jerk_limit_is_refused_naming_the_field_joints_and_the_remedy(name):
    with pytest.raises(InvalidLimitsError) as caught:
        REFUSING[name](JERK_LIMITED)
    error = caught.value
    assert (error.field, error.joint, error.value) == ("dddq_max", 0, 100.0)
    message = str(error)
    assert "dddq_max is finite at joints [0, 2]" in message
    assert all(f"{suggested} " in message for suggested in INSTEAD[name])
    assert "limits.without_jerk_limits()" in message and "with_jerk_limits(None)" in message
    copy = pickle.loads(pickle.dumps(error))
    assert (copy.field, copy.joint, str(copy)) == ("dddq_max", 0, message)


@pytest.mark.parametrize("name", sorted(REFUSING))
def test_a_refusal_is_not_cached(name):
    """The function forms cache their calculators by limits: a refused build is not cached,
    so every call raises, and the same limits without the jerk limit still work."""
    for _ in range(2):
        with pytest.raises(InvalidLimitsError, match="dddq_max"):
            REFUSING[name](JERK_LIMITED)
    REFUSING[name](JERK_LIMITED.without_jerk_limits())


def test_the_message_names_the_model_refusing():
    with pytest.raises(InvalidLimitsError, match=r"^Algorithm 3 \(core.acc_bounds"):
        core.acc_bounds(0.0, 0.0, JERK_LIMITED, DT)
    with pytest.raises(InvalidLimitsError, match=r"^the robust bounds"):
        core.RobustAccBoundsCalculator(JERK_LIMITED, DT, ERRORS)
    with pytest.raises(InvalidLimitsError, match=r"core.naive_acc_bounds"):
        core.naive_acc_bounds(0.0, 0.0, JERK_LIMITED, DT)
    with pytest.raises(InvalidLimitsError, match=r"core.braking_distance_acc_bounds"):
        core.braking_distance_acc_bounds(0.0, 0.0, JERK_LIMITED, DT)


@pytest.mark.parametrize("dddq_max", [None, np.inf, [np.inf, np.inf, np.inf]])
def test_without_a_finite_jerk_limit_nothing_changes(dddq_max):
    """``None`` and ``inf`` everywhere are the same limits, and Algorithm 3 on them is the
    paper's, transcribed independently (:func:`reference.paper_algorithm_3`), wherever the
    paper's interval is not empty (elsewhere the empty-interval policy applies)."""
    limits = JointLimits(**BOX, dddq_max=dddq_max)
    assert limits == JointLimits(**BOX)
    rng = np.random.default_rng(4)
    q = rng.uniform(limits.q_min, limits.q_max, (200, 3))
    dq = rng.uniform(-limits.dq_max, limits.dq_max, (200, 3))
    lb, ub = core.acc_bounds(q, dq, limits, DT)
    for j in range(3):
        joint = ref.Joint(BOX["q_min"][j], BOX["q_max"][j], BOX["dq_max"][j], 10.0)
        expected = np.array(
            [ref.paper_algorithm_3(q[i, j], dq[i, j], joint, DT)[:2] for i in range(200)]
        )
        kept = expected[:, 0] <= expected[:, 1]
        assert kept.sum() > 100
        actual = np.stack([lb[:, j], ub[:, j]], axis=1)
        np.testing.assert_allclose(actual[kept], expected[kept], rtol=1e-12, atol=1e-9)
    robust = core.RobustAccBoundsCalculator(limits, DT, ErrorBounds())(q, dq)
    np.testing.assert_array_equal(robust[0], lb)
    np.testing.assert_array_equal(robust[1], ub)
    core.naive_acc_bounds(q, dq, limits, DT)
    core.braking_distance_acc_bounds(q, dq, limits, DT)
    core.is_viable(q, dq, limits, DT)


def test_without_jerk_limits_drops_only_the_jerk_limit():
    dropped = JERK_LIMITED.without_jerk_limits()
    assert dropped == JERK_LIMITED.with_jerk_limits(None) == JointLimits(**BOX)
    assert not dropped.has_jerk_limits.any() and JERK_LIMITED.has_jerk_limits.tolist() == [
        True,
        False,
        True,
    ]
    for name in ("q_min", "q_max", "dq_max", "ddq_max", "ddq_min"):
        np.testing.assert_array_equal(getattr(dropped, name), getattr(JERK_LIMITED, name))


def test_the_jerk_bounds_take_the_jerk_limit_algorithm_3_would_have_ignored():
    """At rest in the middle of the range, with the previous command 0: the jerk window is
    ``[-dddq_max dt, dddq_max dt] = [-1, 1]`` on the jerk-limited joints, while Algorithm 3
    (on the limits without it) admits the whole acceleration box ``[-10, 10]``."""
    q = np.array([0.0, 0.0, 0.5])
    lb, ub = core.jerk_acc_bounds(q, 0.0, 0.0, JERK_LIMITED, DT)
    np.testing.assert_array_equal(lb, [-1.0, -10.0, -1.0])
    np.testing.assert_array_equal(ub, [1.0, 10.0, 1.0])
    calculator = core.JerkAccBoundsCalculator(JERK_LIMITED, DT)
    np.testing.assert_array_equal(calculator(q, np.zeros(3), np.zeros(3))[1], ub)
    nominal = core.acc_bounds(q, 0.0, JERK_LIMITED.without_jerk_limits(), DT)
    np.testing.assert_array_equal(nominal[0], [-10.0] * 3)
    np.testing.assert_array_equal(nominal[1], [10.0] * 3)
