"""One contract, run over every bounds model of the registry (core.models.MODELS), exact and
settling where the model has both: every model provides what the protocol names; its
calculator's single-state path, batches and function forms compute the same bits; ``out=``
and ``repaired=`` write the caller's arrays or refuse them, and a call that raises writes
nothing; the bounds are finite with ``lb <= ub`` and broadcast over leading axes; bad states,
time steps and limits raise the documented errors; limits outside the model's condition warn.

Each model's exactness (its bounds against independent references) is tested in its own
files; a model added to the registry without a case here fails
:func:`test_every_registered_model_has_a_case`.
"""

from __future__ import annotations

import dataclasses
import inspect
import re
import warnings

import numpy as np
import pytest

import core
from core import (
    ConditionWarning,
    ErrorBounds,
    InvalidLimitsError,
    InvalidOutputError,
    InvalidStateError,
    InvalidTimeStepError,
    JointLimits,
)
from core.calculator import AccBounds, BoundsCalculator
from core.kernel.batch import PARALLEL_MIN_SIZE
from core.models import KINEMATIC_LIMITS, MODELS, BoundsModel

#: Seven joints inside every model's condition at 1 ms (the README's arm with a jerk limit on
#: all joints but the last), one with asymmetric acceleration limits.
LIMITS = JointLimits(
    q_min=[-1.70, -2.15, -3.05, -0.05, -3.06, -1.57, -3.06],
    q_max=[1.70, 1.05, 3.05, 2.62, 3.06, 2.09, 3.06],
    dq_max=[1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0],
    ddq_max=12.0,
    ddq_min=[-12.0, -12.0, -8.0, -12.0, -12.0, -12.0, -12.0],
    dddq_max=[5000.0] * 6 + [np.inf],
)
N = LIMITS.n_joints
DT = 1e-3
ERRORS = ErrorBounds(ddq=0.5, q=1e-4, dq=1e-3)

#: Each model's parameters, by name, as its calculator and functions take them after dt.
PARAMETERS = {"nominal": {}, "robust": {"errors": ERRORS}, "jerk": {}, "velocity": {}}

#: Per model, limits outside its condition and the failing joint (1): ``(limits, dt)``.
#: Nominal: dq_max = 0.1 < dt ddq_max = 0.12 at 10 ms. Robust: inside (11) at 10 ms (0.14 >
#: 0.12), but a braking step of (12 + 0.5) dt plus the velocity errors exceeds dq_max. Jerk:
#: q in [-0.5, -0.4932], dq_max 0.072, 9 / -4, J 300, at 2 ms. Velocity: None, the bounds
#: are exact for every limits (its condition holds everywhere).
OUTSIDE_CONDITION = {
    "nominal": (JointLimits([-1.0, -1.0], [1.0, 1.0], [2.0, 0.1], 12.0), 0.01),
    "robust": (JointLimits([-1.0, -1.0], [1.0, 1.0], [2.0, 0.14], 12.0), 0.01),
    "jerk": (
        JointLimits(
            [-1.0, -0.5], [1.0, -0.4932], [2.0, 0.072], [10.0, 9.0], [-10.0, -4.0], [5000.0, 300.0]
        ),
        2e-3,
    ),
    "velocity": None,
}


@dataclasses.dataclass(frozen=True)
class Case:
    """One model (exact, or settling) on :data:`LIMITS` at :data:`DT`."""

    model: BoundsModel
    settle: bool

    @property
    def limits(self) -> JointLimits:
        """The limits without the fields the model does not honour."""
        return LIMITS if "dddq_max" in self.model.honours else LIMITS.without_jerk_limits()

    @property
    def parameters(self) -> tuple[object, ...]:
        return tuple(PARAMETERS[self.model.name][name] for name in self.model.parameters)

    @property
    def options(self) -> dict[str, bool]:
        return {"settle": self.settle} if self.model.settle else {}

    def calculator(self, limits=None, dt=DT):
        limits = self.limits if limits is None else limits
        return self.model.calculator(limits, dt, *self.parameters, **self.options)

    def bounds(self, *state, dt=DT):
        return self.model.bounds(*state, self.limits, dt, *self.parameters, **self.options)

    def with_info(self, *state, dt=DT):
        arguments = (*state, self.limits, dt, *self.parameters)
        return self.model.bounds_with_info(*arguments, **self.options)

    def states(self, shape, seed=0):
        """The model's state arrays of ``shape`` (+ joints), in and around the limits, so
        that some intervals are repaired."""
        rng = np.random.default_rng(seed)
        span = LIMITS.q_max - LIMITS.q_min
        q = LIMITS.q_min - 0.05 * span + 1.1 * span * rng.random((*shape, N))
        dq = LIMITS.dq_max * rng.uniform(-1.2, 1.2, (*shape, N))
        ddq = rng.uniform(-13.0, 13.0, (*shape, N))
        return (q, dq, ddq)[: len(self.model.state)]


CASES = [
    Case(model, settle)
    for model in MODELS.values()
    for settle in ((False, True) if model.settle else (False,))
]


@pytest.fixture(params=CASES, ids=[f"{c.model.name}{'-settle' if c.settle else ''}" for c in CASES])
def case(request):
    return request.param


@pytest.fixture
def calculator(case):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConditionWarning)  # inside every condition
        return case.calculator()


def single(state):
    """The first state of a batch, as fresh contiguous arrays (the controller's call)."""
    return [x[0].copy() for x in state]


def assert_same_bits(got, expected):
    for g, e in zip(got, expected, strict=True):
        np.testing.assert_array_equal(g, e)
        assert g.dtype == e.dtype and g.shape == e.shape


# --------------------------------------------------------------------------------------------
# The registry: every model provides what the protocol names
# --------------------------------------------------------------------------------------------


def test_every_registered_model_has_a_case():
    assert set(PARAMETERS) == set(OUTSIDE_CONDITION) == set(MODELS)


def positional(function) -> list[str]:
    kinds = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    return [p.name for p in inspect.signature(function).parameters.values() if p.kind in kinds]


def keywords(function) -> list[str]:
    parameters = inspect.signature(function).parameters.values()
    return [p.name for p in parameters if p.kind is inspect.Parameter.KEYWORD_ONLY]


@pytest.mark.parametrize("name", list(MODELS))
def test_a_registered_model_provides_everything_the_protocol_names(name):
    model = MODELS[name]
    assert model.name == name
    for field in dataclasses.fields(BoundsModel):
        assert getattr(model, field.name) is not None, field.name
    # The state and the parameters.
    second = "dq" if model.command == "acceleration" else "dq_prev"  # velocity: the last command
    assert model.state[:2] == ("q", second) and len(model.state) == len(set(model.state))
    assert model.command in ("acceleration", "velocity")
    assert set(model.parameters) == set(PARAMETERS[name])
    # The limits it honours.
    limit_fields = {f.name for f in dataclasses.fields(JointLimits)}
    assert set(KINEMATIC_LIMITS) <= set(model.honours) <= limit_fields
    # The calculator: the skeleton, the model's state, result and rows.
    assert issubclass(model.calculator, BoundsCalculator)
    assert model.state == model.calculator.STATE
    assert model.calculator.RESULT is model.result
    assert len(model.constraint) == model.calculator.TERM_ROWS
    assert positional(model.calculator) == ["limits", "dt", *model.parameters]
    settle = ["settle"] if model.settle else []
    assert keywords(model.calculator) == settle
    # One result type family: the fields of AccBounds, all of them.
    assert issubclass(model.result, AccBounds)
    result_fields = [f.name for f in dataclasses.fields(model.result)]
    assert result_fields == ["lb", "ub", "lower", "upper", "repaired", "conflict"]
    # The trio and the predicates: (*state, limits, dt, *parameters).
    n_state = len(model.state)
    for function in (model.bounds, model.bounds_with_info, model.is_viable):
        arguments = positional(function)
        assert len(arguments) == n_state + 2 + len(model.parameters), function.__name__
        assert arguments[n_state:] == ["limits", "dt", *model.parameters], function.__name__
    assert keywords(model.bounds) == keywords(model.bounds_with_info) == settle
    assert positional(model.satisfies_condition) == ["limits", "dt", *model.parameters]
    # Everything is importable from core, under the name it has there.
    provided = (model.calculator, model.result, model.constraint, model.bounds)
    provided += (model.bounds_with_info, model.is_viable, model.satisfies_condition)
    for thing in provided:
        assert thing.__name__ in core.__all__ and getattr(core, thing.__name__) is thing


def test_the_function_names_follow_one_pattern():
    """``x_acc_bounds``, ``x_acc_bounds_with_info``, ``XAccBoundsCalculator``, ``XAccBounds``,
    ``is_x_viable``, ``satisfies_x_discretization_condition`` (``x`` empty for Algorithm 3;
    ``acc`` dropped where the bounds bound the velocity: ``velocity_bounds``)."""
    for model in MODELS.values():
        prefix = "" if model.name == "nominal" else model.name
        title = prefix.title()
        stem = "acc_" if model.command == "acceleration" else ""
        assert model.bounds.__name__ == f"{prefix}_{stem}bounds".lstrip("_")
        assert model.bounds_with_info.__name__ == f"{model.bounds.__name__}_with_info"
        stem = stem[:-1].title()
        assert model.calculator.__name__ == f"{title}{stem}BoundsCalculator"
        assert model.result.__name__ == f"{title}{stem}Bounds"
        assert model.is_viable.__name__ == f"is_{prefix}_viable".replace("__", "_")
        condition = f"satisfies_{prefix}_discretization_condition".replace("__", "_")
        assert model.satisfies_condition.__name__ == condition


# --------------------------------------------------------------------------------------------
# Batches, single states, function forms: the same bits
# --------------------------------------------------------------------------------------------


def test_the_single_state_path_equals_the_batch_and_with_info(case, calculator):
    state = case.states((500,))
    lb, ub = calculator(*state)
    rows = [calculator(*(x[i].copy() for x in state)) for i in range(500)]
    assert_same_bits((np.array([r[0] for r in rows]), np.array([r[1] for r in rows])), (lb, ub))
    info = calculator.with_info(*state)
    assert type(info) is case.model.result
    assert_same_bits((info.lb, info.ub), (lb, ub))
    rows = len(case.model.constraint)
    assert info.lower.shape == info.upper.shape == (rows, 500, N)
    assert info.repaired.shape == info.conflict.shape == (500, N)
    assert info.repaired.any() and not info.repaired.all()
    assert not (info.conflict & ~info.repaired).any()  # a conflict is a repair


def test_the_function_forms_equal_the_calculator(case, calculator):
    state = case.states((300,), seed=1)
    assert_same_bits(case.bounds(*state), calculator(*state))
    expected, got = calculator.with_info(*state), case.with_info(*state)
    assert type(got) is type(expected)
    for field in dataclasses.fields(AccBounds):
        np.testing.assert_array_equal(getattr(got, field.name), getattr(expected, field.name))


def test_inputs_the_single_state_path_does_not_take_give_the_same_bits(case, calculator):
    state = case.states((1,))
    expected = calculator(*single(state))
    frozen = state[0][0].copy()
    frozen.setflags(write=False)
    wide = np.zeros((2, N))
    wide[0] = state[1][0]
    rest = single(state)[2:]
    for inputs in [
        [x[0].tolist() for x in state],  # lists
        [frozen, *single(state)[1:]],  # read-only
        [state[0][0], np.asfortranarray(wide)[0], *rest],  # strided
        state,  # a batch of one: shape (1, n)
    ]:
        lb, ub = calculator(*inputs)
        assert_same_bits((lb.reshape(-1), ub.reshape(-1)), expected)


def test_a_large_batch_equals_its_states_computed_one_by_one(case, calculator):
    """Beyond ``PARALLEL_MIN_SIZE`` joint-states (split over threads by the joint loop)."""
    state = case.states((PARALLEL_MIN_SIZE // N + 1001,), seed=5)
    assert state[0].size >= PARALLEL_MIN_SIZE
    lb, ub = calculator(*state)
    terms = calculator.terms(*state)
    assert_same_bits((terms.lb, terms.ub), (lb, ub))
    rng = np.random.default_rng(0)
    count = state[0].shape[0]
    for s in [0, 1, count - 1, *rng.choice(count, size=200, replace=False)]:
        assert_same_bits(calculator(*(x[s].copy() for x in state)), (lb[s], ub[s]))


def test_leading_axes_broadcast_like_single_states(case, calculator):
    """A ``(4, 5, n)`` position with ``(5, n)`` velocities (and a scalar previous command):
    each state's bounds are those of its own call, and a scalar state applies to every joint."""
    state = list(case.states((4, 5), seed=6))
    state[1] = state[1][0]
    if len(state) > 2:
        state[2] = 0.5
    lb, ub = calculator(*state)
    assert lb.shape == ub.shape == (4, 5, N)
    for i in range(4):
        for j in range(5):
            one = [state[0][i, j], state[1][j], *(np.full(N, 0.5) for _ in state[2:])]
            assert_same_bits(calculator(*one), (lb[i, j], ub[i, j]))
    zeros = [np.zeros(N) for _ in case.model.state]
    assert_same_bits(calculator(*(0.0 for _ in case.model.state)), calculator(*zeros))
    info = calculator.with_info(*state)
    assert info.lower.shape == (len(case.model.constraint), 4, 5, N)


def test_the_bounds_are_finite_with_lb_below_ub_even_far_outside_the_limits(case, calculator):
    state = case.states((300,), seed=7)
    extreme = [1e300, -1e300, 0.0, 1e-300, -1e-300]
    for x in state:
        x[:5, 0] = extreme
        x[5:10, 0] = extreme[::-1]
    state[0][10:12, 1] = [LIMITS.q_max[1], LIMITS.q_min[1]]
    limits = case.limits
    for lb, ub in (calculator(*state), case.bounds(*state)):
        assert np.isfinite(lb).all() and np.isfinite(ub).all() and (lb <= ub).all()
        if case.model.command == "acceleration":
            assert (lb >= limits.ddq_min).all() and (ub <= limits.ddq_max).all()
            continue
        # Velocity commands: inside the command-change window of the previous command (the
        # states of moderate size; the kernel clamps those beyond 2^510 of its units).
        last = state[1]
        moderate = np.abs(last) < 1e6
        slack = 1e-12 * (1.0 + np.abs(last))
        assert (lb >= last + limits.ddq_min * DT - slack)[moderate].all()
        assert (ub <= last + limits.ddq_max * DT + slack)[moderate].all()


# --------------------------------------------------------------------------------------------
# Bad input: the documented errors
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_a_non_finite_state_raises_on_every_path(case, calculator, value):
    for index, field in enumerate(case.model.state):
        state = single(case.states((1,)))
        state[index][1] = value
        message = f"{field} is not finite at joint 1"
        for call in [
            lambda s: calculator(*s),
            lambda s: calculator(*s, out=(np.empty(N), np.empty(N))),
            lambda s: calculator(*(x.tolist() for x in s)),
            lambda s: calculator.with_info(*s),
            lambda s: case.bounds(*s),
            lambda s: case.with_info(*s),
        ]:
            with pytest.raises(InvalidStateError, match=message) as caught:
                call(state)
            assert (caught.value.field, caught.value.joint) == (field, 1)
            np.testing.assert_equal(caught.value.value, value)


def test_a_state_of_the_wrong_size_or_count_is_refused(case, calculator):
    count = len(case.model.state)
    zeros = [np.zeros(N) for _ in range(count)]
    with pytest.raises(InvalidStateError, match=f"do not broadcast with {N} joints"):
        calculator(*(np.zeros(2 * N) for _ in range(count)))
    with pytest.raises(InvalidStateError, match=f"do not broadcast with {N} joints"):
        calculator(*zeros[:-1], np.zeros(N - 1), out=(np.empty(N), np.empty(N)))
    with pytest.raises(InvalidStateError, match=f"do not broadcast with {N} joints"):
        case.bounds(*zeros[:-1], np.zeros(N - 1))
    names = re.escape(", ".join(case.model.state))
    for wrong in (count - 1, count + 1):
        with pytest.raises(TypeError):
            calculator(*(np.zeros(N) for _ in range(wrong)))
        with pytest.raises(TypeError, match=rf"takes the state \({names}\), got {wrong}"):
            calculator.terms(*(np.zeros(N) for _ in range(wrong)))


@pytest.mark.parametrize("dt", [0.0, -1e-3, np.nan, np.inf, "1e-3", True])
def test_a_bad_time_step_is_an_invalid_time_step_error_naming_dt(case, dt):
    state = case.states(())
    for call in [
        lambda: case.calculator(dt=dt),
        lambda: case.bounds(*state, dt=dt),
        lambda: case.with_info(*state, dt=dt),
        lambda: case.model.is_viable(*state, case.limits, dt, *case.parameters),
        lambda: case.model.satisfies_condition(case.limits, dt, *case.parameters),
    ]:
        with pytest.raises(InvalidTimeStepError, match="dt must be") as caught:
            call()
        assert isinstance(caught.value, InvalidStateError) and caught.value.field == "dt"


def test_limits_the_model_does_not_honour_are_refused_naming_the_field(case):
    """A finite value of a field of JointLimits the model does not honour (the jerk limit,
    for every model but the jerk-limited one) raises instead of being ignored; a model that
    honours it gives other bounds with it (at rest with the previous command 0, the jerk
    window ``+-dddq_max dt = +-5`` inside the acceleration limits ``+-12``)."""
    state = [np.zeros(N) for _ in case.model.state]
    arguments = (LIMITS, DT, *case.parameters)
    if "dddq_max" in case.model.honours:
        with_jerk = case.model.bounds(*state, *arguments, **case.options)
        np.testing.assert_array_equal(with_jerk[1], [5.0] * (N - 1) + [12.0])
        return
    calls = {
        "calculator": lambda: case.model.calculator(*arguments, **case.options),
        "bounds": lambda: case.model.bounds(*state, *arguments, **case.options),
        "with_info": lambda: case.model.bounds_with_info(*state, *arguments, **case.options),
        "is_viable": lambda: case.model.is_viable(*state, *arguments),
    }
    for name, call in calls.items():
        with pytest.raises(InvalidLimitsError, match="dddq_max is finite at joints") as caught:
            call()
        assert caught.value.field == "dddq_max", name
        assert re.search(r"use core\.(jerk_acc_bounds|is_jerk_viable)", str(caught.value)), name


# --------------------------------------------------------------------------------------------
# out=: the caller's arrays, written as given or refused; a call that raises writes nothing
# --------------------------------------------------------------------------------------------


def test_out_writes_the_callers_arrays_on_both_paths(case, calculator):
    state = case.states((40,))
    expected = calculator(*state)
    lb, ub = np.full((40, N), 787.0), np.full((40, N), 787.0)
    assert calculator(*state, out=(lb, ub)) == (lb, ub)
    assert_same_bits((lb, ub), expected)
    one = (np.full(N, 787.0), np.full(N, 787.0))
    for i in range(40):
        result = calculator(*(x[i] for x in state), out=one)
        assert result[0] is one[0] and result[1] is one[1]
        assert_same_bits(one, (expected[0][i], expected[1][i]))
    listed = [np.empty(N), np.empty(N)]
    calculator(*(x[0] for x in state), out=listed)
    np.testing.assert_array_equal(listed[0], expected[0][0])


def _read_only(shape):
    array = np.zeros(shape)
    array.setflags(write=False)
    return array


# Each: (what, out for a (4, n) batch, message, the field at fault).
BAD_BATCH_OUTS = [
    ("Fortran order", lambda: (np.zeros((4, N), order="F"), np.zeros((4, N))), "C-contig", "lb"),
    ("transposed", lambda: (np.zeros((N, 4)).T, np.zeros((4, N))), "C-contiguous", "lb"),
    ("row-strided", lambda: (np.zeros((8, N))[::2], np.zeros((4, N))), "C-contiguous", "lb"),
    ("read-only", lambda: (np.zeros((4, N)), _read_only((4, N))), "read-only", "ub"),
    ("float32", lambda: (np.zeros((4, N), np.float32), np.zeros((4, N))), "float64", "lb"),
    ("wrong shape", lambda: (np.zeros((N, 4)), np.zeros((N, 4))), "shape", "lb"),
    ("flat", lambda: (np.zeros(4 * N), np.zeros(4 * N)), "shape", "lb"),
    ("not arrays", lambda: (np.zeros((4, N)).tolist(), np.zeros((4, N))), "numpy array", "lb"),
    ("not a pair", lambda: (np.zeros((4, N)),), "pair", "out"),
    ("an array", lambda: np.zeros((2, 4, N)), "pair", "out"),
]


@pytest.mark.parametrize(
    ("what", "make", "message", "field"), BAD_BATCH_OUTS, ids=[b[0] for b in BAD_BATCH_OUTS]
)
def test_batch_out_arrays_that_cannot_be_written_as_given_are_refused(
    case, calculator, what, make, message, field
):
    state = case.states((4,))
    out = make()
    before = [np.array(x, copy=True) for x in out]
    with pytest.raises(InvalidOutputError, match=message) as caught:
        calculator(*state, out=out)
    assert (caught.value.field, caught.value.joint, caught.value.value) == (field, None, None)
    for old, new in zip(before, out, strict=True):
        np.testing.assert_array_equal(np.asarray(new), old)


BAD_SINGLE_OUTS = [
    ("strided", lambda: (np.zeros(2 * N)[::2], np.zeros(N)), "C-contiguous"),
    ("reversed", lambda: (np.zeros(N)[::-1], np.zeros(N)), "C-contiguous"),
    ("read-only", lambda: (_read_only(N), np.zeros(N)), "read-only"),
    ("float32", lambda: (np.zeros(N, np.float32), np.zeros(N)), "float64"),
    ("int", lambda: (np.zeros(N, int), np.zeros(N)), "float64"),
    ("too short", lambda: (np.zeros(N - 1), np.zeros(N - 1)), "shape"),
    ("too long", lambda: (np.zeros(2 * N), np.zeros(2 * N)), "shape"),
    ("2-D", lambda: (np.zeros((1, N)), np.zeros((1, N))), "shape"),
]


@pytest.mark.parametrize(
    ("what", "make", "message"), BAD_SINGLE_OUTS, ids=[b[0] for b in BAD_SINGLE_OUTS]
)
def test_single_state_out_arrays_that_cannot_be_written_are_refused(
    case, calculator, what, make, message
):
    out = make()
    before = [np.array(x, copy=True) for x in out]
    with pytest.raises(InvalidOutputError, match=message) as caught:
        calculator(*single(case.states((1,))), out=out)
    assert caught.value.field == "lb"
    for old, new in zip(before, out, strict=True):
        np.testing.assert_array_equal(new, old)


def test_out_arrays_sharing_memory_with_each_other_are_refused(case, calculator):
    state = single(case.states((1,)))
    same, buffer = np.zeros(N), np.zeros(2 * N - 1)
    with pytest.raises(InvalidOutputError, match="lb and ub share memory") as caught:
        calculator(*state, out=(same, same))
    assert caught.value.field == "out"
    with pytest.raises(InvalidOutputError, match="lb and ub share memory"):
        calculator(*state, out=(buffer[:N], buffer[N - 1 :]))  # one element in common
    calculator(*state, out=(buffer[:N], np.zeros(N)))  # disjoint parts of one buffer are fine
    np.testing.assert_array_equal(buffer[:N], calculator(*state)[0])


def test_out_arrays_sharing_memory_with_the_state_are_refused(case, calculator):
    for index, field in enumerate(case.model.state):
        state = single(case.states((1,)))
        kept = [x.copy() for x in state]
        buffer = np.zeros(2 * N - 1)  # the state array, then outputs overlapping it by one
        buffer[:N] = state[index]
        state[index] = buffer[:N]
        with pytest.raises(InvalidOutputError, match=f"lb shares memory with the state {field}"):
            calculator(*state, out=(buffer[N - 1 :], np.zeros(N)))
        with pytest.raises(
            InvalidOutputError, match=f"ub shares memory with the state {field}"
        ) as c:
            calculator(*state, out=(np.zeros(N), state[index]))
        assert c.value.field == "ub"
        for array, old in zip(state, kept, strict=True):  # nothing was written
            np.testing.assert_array_equal(array, old)
        batch = list(case.states((4,)))
        with pytest.raises(InvalidOutputError, match=f"lb shares memory with the state {field}"):
            calculator(*batch, out=(batch[index], np.zeros((4, N))))


@pytest.mark.parametrize("shape", [(), (40,), (PARALLEL_MIN_SIZE // N + 3,)])
@pytest.mark.parametrize("joint", [0, N - 1])
def test_a_call_that_raises_leaves_out_and_repaired_unwritten(case, calculator, shape, joint):
    """A NaN anywhere (the last joint of the last state, or the first) raises before any bound
    is written: on the single-state path, in a batch, and in a batch split over threads."""
    state = case.states(shape)
    state[-1][(*(s - 1 for s in shape), joint)] = np.nan
    full = (*shape, N)
    for repaired in (None, np.zeros(full, dtype=bool)):
        lb, ub = np.full(full, 7.0), np.full(full, 8.0)
        with pytest.raises(InvalidStateError, match=f"{case.model.state[-1]} is not finite"):
            calculator(*state, out=(lb, ub), repaired=repaired)
        assert (lb == 7.0).all() and (ub == 8.0).all()
        assert repaired is None or not repaired.any()


# --------------------------------------------------------------------------------------------
# repaired=
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [(), (300,), (5, 4)])
def test_repaired_is_the_mask_of_with_info(case, calculator, shape):
    state = case.states(shape, seed=3)
    info = calculator.with_info(*state)
    mask = np.empty(info.lb.shape, dtype=bool)
    lb, ub = calculator(*state, repaired=mask)
    np.testing.assert_array_equal(mask, info.repaired)
    assert_same_bits((lb, ub), (info.lb, info.ub))
    assert 0 < mask.sum() < mask.size or shape == ()
    out = np.empty(info.lb.shape), np.empty(info.lb.shape)
    calculator(*state, out=out, repaired=mask)
    np.testing.assert_array_equal(out[0], info.lb)


def test_repaired_flags_a_state_outside_the_kernel(case, calculator):
    """Joint 0 at 1.5 rad/s 1 mm from ``q_max`` cannot stop (eq. (8): sqrt(2 * 12 * 1e-3) =
    0.15 rad/s): its interval is repaired, the others (at rest mid-range) are not."""
    state = [np.zeros(N) for _ in case.model.state]
    state[0][0], state[1][0] = LIMITS.q_max[0] - 1e-3, 1.5
    mask = np.zeros(N, dtype=bool)
    calculator(*state, out=(np.empty(N), np.empty(N)), repaired=mask)
    assert mask.tolist() == [True] + [False] * (N - 1)
    viable = case.model.is_viable(*state, case.limits, DT, *case.parameters)
    assert viable.dtype == bool and viable.tolist() == [False] + [True] * (N - 1)


@pytest.mark.parametrize(
    "make",
    [
        lambda: np.zeros(N),
        lambda: np.zeros(N - 1, dtype=bool),
        lambda: np.zeros(2 * N, dtype=bool)[::2],
        lambda: [False] * N,
    ],
    ids=["float", "short", "strided", "list"],
)
def test_a_repaired_array_that_cannot_be_written_is_refused(case, calculator, make):
    with pytest.raises(InvalidOutputError, match="repaired") as caught:
        calculator(*case.states(()), repaired=make())
    assert caught.value.field == "repaired"


def test_a_repaired_array_sharing_memory_with_the_bounds_is_refused(case, calculator):
    lb, ub = np.empty(N), np.empty(N)
    with pytest.raises(InvalidOutputError, match="repaired shares memory with lb"):
        calculator(*case.states(()), out=(lb, ub), repaired=lb.view(bool)[:N])


# --------------------------------------------------------------------------------------------
# The condition: per joint; outside it, one warning naming the joints
# --------------------------------------------------------------------------------------------


def test_the_condition_holds_per_joint_on_the_limits_of_the_suite(case):
    satisfied = case.model.satisfies_condition(case.limits, DT, *case.parameters)
    assert satisfied.dtype == bool and satisfied.shape == (N,) and satisfied.all()


def test_a_calculator_outside_its_condition_warns_naming_the_joints(case):
    """Each model's own condition decides, and only the failing joint (1) is named; the
    robust case's limits are inside (11), so the robust condition itself decides. A model
    exact without a condition (``None``: the velocity bounds) holds it for every limits and
    time step and never warns."""
    if OUTSIDE_CONDITION[case.model.name] is None:
        rng = np.random.default_rng(4)
        for dt in (1e-4, 1e-3, 0.02, 1.0):
            span = rng.uniform(1e-3, 5.0, 4)
            limits = JointLimits(-span, span, rng.uniform(1e-3, 10.0, 4), rng.uniform(1e-2, 1e3, 4))
            assert case.model.satisfies_condition(limits, dt, *case.parameters).all()
            with warnings.catch_warnings():
                warnings.simplefilter("error", ConditionWarning)
                case.calculator(limits, dt)
        return
    limits, dt = OUTSIDE_CONDITION[case.model.name]
    satisfied = case.model.satisfies_condition(limits, dt, *case.parameters)
    assert satisfied.tolist() == [True, False]
    message = re.escape("joints [1] fail ") + ".*no feasible continuation"
    with pytest.warns(ConditionWarning, match=message) as caught:
        case.calculator(limits, dt)
    assert len(caught) == 1


def test_the_function_forms_warn_once_per_limits():
    limits = JointLimits(-1.0, 1.0, 0.1 + 1e-9, 12.0)  # fails (11) at 10 ms; in no other test
    with pytest.warns(ConditionWarning) as caught:
        for _ in range(3):
            core.acc_bounds(0.0, 0.0, limits, 0.01)
            core.acc_bounds_with_info(0.5, 0.0, limits, 0.01)
    assert len(caught) == 1


# --------------------------------------------------------------------------------------------
# The predicates: eq. (10) where the models coincide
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
