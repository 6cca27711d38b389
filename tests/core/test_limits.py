"""JointLimits and input validation (core.limits, core.exceptions)."""

import math
import re
import warnings

import numpy as np
import pytest

import core
import core.paper
from core import (
    AccBoundsCalculator,
    BoundsError,
    InvalidLimitsError,
    InvalidStateError,
    JointLimits,
)

# core.limits.check_state tests one state with ``math.isfinite(q @ dq)``; with a NaN or inf
# entry numpy warns ("invalid value encountered in matmul") before the InvalidStateError is
# raised. The error is what these tests check; the warning is expected noise.
pytestmark = pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")


def names_field_and_joint(message: str, field: str, joint: int) -> bool:
    """The message names the field and the joint, as ``field[j]`` or ``field ... joint j``."""
    pattern = rf"\b{field}\[{joint}\]|\b{field}\b.*\bjoint {joint}\b"
    return re.search(pattern, message) is not None


def same_float(reported: float | None, expected: float) -> bool:
    """The reported value is the expected number (NaN matching NaN)."""
    both_nan = reported is not None and math.isnan(reported) and math.isnan(expected)
    return reported == expected or both_nan


def test_scalars_broadcast_to_the_joint_count():
    limits = JointLimits(-1.0, [1.0, 2.0, 3.0], 2.0, 10.0)
    assert limits.n_joints == 3
    np.testing.assert_array_equal(limits.q_min, [-1.0, -1.0, -1.0])
    np.testing.assert_array_equal(limits.dq_max, [2.0, 2.0, 2.0])
    np.testing.assert_array_equal(limits.ddq_min, [-10.0, -10.0, -10.0])  # default -ddq_max
    assert limits.is_symmetric.all()
    single = JointLimits(-1.0, 1.0, 2.0, 10.0)
    assert single.n_joints == 1 and single.q_max.shape == (1,)


def test_asymmetric_limits_are_kept():
    limits = JointLimits(-1.0, 1.0, 2.0, [10.0, 10.0], [-3.0, -10.0])
    np.testing.assert_array_equal(limits.ddq_min, [-3.0, -10.0])
    assert limits.is_symmetric.tolist() == [False, True]


def test_fields_are_read_only_copies():
    q_max = np.array([1.0, 2.0])
    limits = JointLimits(-1.0, q_max, 2.0, 10.0)
    q_max[0] = 50.0
    assert limits.q_max[0] == 1.0
    with pytest.raises(ValueError):
        limits.q_max[0] = 3.0


def test_mirrored_limits_flip_position_and_acceleration():
    limits = JointLimits([-1.0, -0.2], [0.5, 0.7], [2.0, 3.0], [10.0, 4.0], [-3.0, -30.0])
    mirror = limits.mirrored()
    np.testing.assert_array_equal(mirror.q_min, [-0.5, -0.7])
    np.testing.assert_array_equal(mirror.q_max, [1.0, 0.2])
    np.testing.assert_array_equal(mirror.dq_max, [2.0, 3.0])
    np.testing.assert_array_equal(mirror.ddq_max, [3.0, 30.0])
    np.testing.assert_array_equal(mirror.ddq_min, [-10.0, -4.0])


def test_error_classes_are_value_errors():
    assert issubclass(InvalidLimitsError, BoundsError)
    assert issubclass(InvalidStateError, BoundsError)
    assert issubclass(BoundsError, ValueError)


# --------------------------------------------------------------------------------------------
# Invalid limits: InvalidLimitsError naming the field and the joint
# --------------------------------------------------------------------------------------------

GOOD = {
    "q_min": [-1.0, -1.0, -1.0],
    "q_max": [1.0, 1.0, 1.0],
    "dq_max": [2.0, 2.0, 2.0],
    "ddq_max": [10.0, 10.0, 10.0],
    "ddq_min": [-10.0, -10.0, -10.0],
}

INVALID_LIMITS = [
    # (field, joint, value) set at that joint, and the field the message must name
    ("q_max", 1, -1.0, "q_max"),  # q_min == q_max
    ("q_max", 2, -2.0, "q_max"),  # q_min > q_max
    ("q_min", 0, 1.5, "q_max"),  # the inconsistency is reported on q_max
    ("dq_max", 1, 0.0, "dq_max"),
    ("dq_max", 2, -1.0, "dq_max"),
    ("ddq_max", 0, 0.0, "ddq_max"),
    ("ddq_max", 2, -5.0, "ddq_max"),
    ("ddq_min", 1, 0.0, "ddq_min"),
    ("ddq_min", 2, 3.0, "ddq_min"),
    ("q_min", 2, math.nan, "q_min"),
    ("q_max", 1, math.inf, "q_max"),
    ("dq_max", 0, math.nan, "dq_max"),
    ("ddq_max", 1, math.inf, "ddq_max"),
    ("ddq_min", 2, -math.inf, "ddq_min"),
]


@pytest.mark.parametrize(("field", "joint", "value", "named"), INVALID_LIMITS)
def test_invalid_limits_name_field_and_joint(field, joint, value, named):
    values = {name: list(v) for name, v in GOOD.items()}
    values[field][joint] = value
    with pytest.raises(InvalidLimitsError) as error:
        JointLimits(**values)
    assert isinstance(error.value, ValueError)
    assert names_field_and_joint(str(error.value), named, joint), str(error.value)
    assert (error.value.field, error.value.joint) == (named, joint)
    assert same_float(error.value.value, values[named][joint])


def test_invalid_scalar_limit_names_joint_zero():
    with pytest.raises(InvalidLimitsError, match=r"dq_max\[0\]") as error:
        JointLimits(-1.0, 1.0, 0.0, 10.0)
    assert (error.value.field, error.value.joint, error.value.value) == ("dq_max", 0, 0.0)


def test_limits_of_different_lengths_are_rejected():
    with pytest.raises(InvalidLimitsError, match="q_max") as error:
        JointLimits([-1.0, -1.0], [1.0, 1.0, 1.0], 2.0, 10.0)
    assert (error.value.field, error.value.joint, error.value.value) == ("q_max", None, None)
    with pytest.raises(InvalidLimitsError) as error:
        JointLimits(-1.0, 1.0, [2.0, 2.0], [10.0, 10.0, 10.0])
    assert error.value.field == "ddq_max"


@pytest.mark.parametrize(
    ("value", "joint", "shown"),
    [([[1.0, 2.0]], None, None), ("abc", None, None), ([1.0, math.nan], 1, math.nan)],
)
def test_non_vector_limits_are_rejected(value, joint, shown):
    with pytest.raises(InvalidLimitsError, match="dq_max") as error:
        JointLimits(-1.0, 1.0, value, 10.0)
    assert (error.value.field, error.value.joint) == ("dq_max", joint)
    assert error.value.value is None if shown is None else same_float(error.value.value, shown)


@pytest.mark.parametrize(
    ("field", "value", "says"),
    [
        ("dq_max", None, "None, not a number"),
        ("ddq_max", True, "booleans"),
        ("dddq_max", True, "booleans"),
        ("dddq_max", [5000.0, False], "booleans"),
        ("q_max", 1.0 + 0.0j, "complex"),
        ("ddq_min", "-3.0", "not a number"),
    ],
)
def test_limits_that_are_not_real_numbers_are_refused(field, value, says):
    """Neither converted (``float(True)`` is 1.0, ``float("-3.0")`` is -3.0, a complex value
    would drop its imaginary part) nor reported as a non-finite number."""
    arguments = {"q_min": -1.0, "q_max": 1.0, "dq_max": 2.0, "ddq_max": 10.0, field: value}
    with pytest.raises(InvalidLimitsError, match=f"{field} must be real numbers, got {says}") as e:
        JointLimits(**arguments)
    assert e.value.field == field


@pytest.mark.parametrize("field", ["ddq", "q", "dq"])
def test_error_bounds_that_are_not_real_numbers_are_refused(field):
    with pytest.raises(core.InvalidErrorBoundsError, match=f"{field} must be real numbers") as e:
        core.ErrorBounds(**{field: True})
    assert e.value.field == field


# --------------------------------------------------------------------------------------------
# Invalid states and time steps: InvalidStateError
# --------------------------------------------------------------------------------------------

LIMITS = JointLimits(-1.0, 1.0, 2.0, 10.0, [-10.0, -5.0, -10.0])
STATE_FUNCTIONS = [
    core.acc_bounds,
    core.acc_bounds_with_info,
    core.paper.acc_bounds_from_pos_limits,
    core.paper.acc_bounds_from_vel_limits,
    core.paper.acc_bounds_from_viability,
    core.naive_acc_bounds,
    core.braking_distance_acc_bounds,
    lambda q, dq, limits, dt: AccBoundsCalculator(limits, dt)(q, dq),
]


@pytest.mark.parametrize("function", STATE_FUNCTIONS)
@pytest.mark.parametrize(
    ("field", "joint", "value"),
    [("q", 1, math.nan), ("q", 2, math.inf), ("dq", 0, -math.inf), ("dq", 2, math.nan)],
)
def test_non_finite_state_names_field_and_joint(function, field, joint, value):
    state = {"q": np.zeros(3), "dq": np.zeros(3)}
    state[field][joint] = value
    with pytest.raises(InvalidStateError) as error:
        function(state["q"], state["dq"], LIMITS, 0.01)
    assert names_field_and_joint(str(error.value), field, joint), str(error.value)
    assert (error.value.field, error.value.joint) == (field, joint)
    assert same_float(error.value.value, value)


def test_non_finite_state_in_a_batch_names_the_joint():
    q = np.zeros((4, 5, 3))
    q[2, 3, 1] = math.nan
    with pytest.raises(InvalidStateError) as error:
        core.acc_bounds(q, np.zeros(3), LIMITS, 0.01)
    assert names_field_and_joint(str(error.value), "q", 1), str(error.value)
    assert (error.value.field, error.value.joint) == ("q", 1) and math.isnan(error.value.value)


def test_inf_times_zero_in_the_fast_path_is_still_caught():
    # One state of the controller's shape: q @ dq would be inf * 0 = nan, still non-finite.
    with pytest.raises(InvalidStateError, match="q"):
        core.acc_bounds(np.array([math.inf, 0.0, 0.0]), np.zeros(3), LIMITS, 0.01)


@pytest.mark.parametrize("function", STATE_FUNCTIONS)
@pytest.mark.parametrize(
    ("q_shape", "dq_shape", "field"),
    [((2,), (2,), "q"), ((4,), (3,), "q"), ((5, 3), (4, 3), "dq"), ((3,), (2, 2), "dq")],
)
def test_shapes_that_do_not_broadcast(function, q_shape, dq_shape, field):
    with pytest.raises(InvalidStateError) as error:
        function(np.zeros(q_shape), np.zeros(dq_shape), LIMITS, 0.01)
    assert (error.value.field, error.value.joint, error.value.value) == (field, None, None)


@pytest.mark.parametrize("function", STATE_FUNCTIONS)
@pytest.mark.parametrize(
    ("q", "says"),
    [
        (None, "None, not a number"),
        ([0.0, None, 0.0], "None, not a number"),
        (np.zeros(3, dtype=complex), "complex numbers"),
        ("abc", "not a number"),
        (["0", "0", "0"], "not a number"),
        (np.zeros(3, dtype=bool), "booleans"),
    ],
)
def test_states_that_are_not_real_numbers_are_refused(function, q, says):
    """The package's own error, not "not finite", a builtin error or a ComplexWarning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidStateError, match=f"q must be real numbers, got {says}") as e:
            function(q, np.zeros(3), LIMITS, 0.01)
    assert (e.value.field, e.value.joint) == ("q", None)


@pytest.mark.parametrize("function", STATE_FUNCTIONS)
@pytest.mark.parametrize(
    ("q_shape", "dq_shape", "field"), [((3, 1), (3,), "q"), ((), (5, 1), "dq")]
)
def test_a_last_axis_of_one_for_several_joints_is_refused(function, q_shape, dq_shape, field):
    """A ``(n, 1)`` column would broadcast to an ``(n, n)`` result: the last axis is the joint
    axis (README), so it is refused with the shape named; scalars still apply to every joint."""
    with pytest.raises(InvalidStateError, match=rf"{field} has shape \({q_shape or dq_shape}") as e:
        function(np.zeros(q_shape), np.zeros(dq_shape), LIMITS, 0.01)
    assert e.value.field == field
    dq = np.linspace(-1.0, 1.0, 6).reshape(2, 3)
    scalar = function(0.25, dq, LIMITS, 0.01)
    reference = function(np.full((2, 3), 0.25), dq, LIMITS, 0.01)
    lower = [result.lb if hasattr(result, "lb") else result[0] for result in (scalar, reference)]
    assert lower[0].shape == (2, 3)
    np.testing.assert_array_equal(*lower)


TIME_STEP_FUNCTIONS = [
    *STATE_FUNCTIONS,
    lambda q, dq, limits, dt: core.satisfies_discretization_condition(limits, dt),
    lambda q, dq, limits, dt: core.paper.limits_satisfying_discretization_condition(limits, dt),
]


@pytest.mark.parametrize("function", TIME_STEP_FUNCTIONS)
@pytest.mark.parametrize(
    "dt", [0.0, -0.01, math.nan, math.inf, "abc", "0.01", [0.01, 0.02], True, 0.01 + 0.0j]
)
def test_invalid_time_step(function, dt):
    with pytest.raises(core.InvalidTimeStepError, match="dt") as error:
        function(np.zeros(3), np.zeros(3), LIMITS, dt)
    assert isinstance(error.value, InvalidStateError)  # what it was raised as before
    assert (error.value.field, error.value.joint) == ("dt", None)
    numeric = isinstance(dt, float)
    assert same_float(error.value.value, dt) if numeric else error.value.value is None


#: A state (values exact in float32) at which position, velocity and acceleration bounds bind.
Q_EXACT = np.array([0.96875, -0.5, 0.0])
DQ_EXACT = np.array([1.5, -1.875, 0.0])


@pytest.mark.parametrize(
    ("q", "dq", "dt"),
    [
        (Q_EXACT.tolist(), DQ_EXACT.tolist(), 0.0625),
        (tuple(Q_EXACT), tuple(DQ_EXACT), np.float64(0.0625)),
        (Q_EXACT.astype(np.float32), DQ_EXACT.astype(np.float32), np.float32(0.0625)),
        (np.repeat(Q_EXACT, 2)[::2], np.repeat(DQ_EXACT, 2)[::2], 0.0625),  # strided views
        ([1, 0, -1], [0, -2, 1], 0.0625),
    ],
    ids=["lists", "tuples", "float32", "strided", "integers"],
)
def test_valid_inputs_of_any_numeric_type_give_the_float64_result(q, dq, dt):
    expected = core.acc_bounds_with_info(
        np.asarray(q, dtype=np.float64), np.asarray(dq, dtype=np.float64), LIMITS, 0.0625
    )
    got = core.acc_bounds_with_info(q, dq, LIMITS, dt)
    for field in ("lb", "ub", "lower", "upper", "repaired"):
        np.testing.assert_array_equal(getattr(got, field), getattr(expected, field))
    assert got.lb.dtype == np.float64
    # the state is not degenerate: the acceleration limit is not what binds everywhere
    assert np.any(expected.ub < LIMITS.ddq_max) and np.any(expected.lb > LIMITS.ddq_min)
