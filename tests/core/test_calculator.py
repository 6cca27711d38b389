"""The calculator skeleton (core.calculator), the same for Algorithm 3 and the robust bounds:
the short path equals the general one, out= writes the caller's arrays or refuses them,
the robust batches use the threads, the caches are keyed by value."""

import core_reference as ref
import numba
import numpy as np
import pytest

import core
from core import (
    AccBoundsCalculator,
    ErrorBounds,
    InvalidOutputError,
    InvalidStateError,
    JointLimits,
    RobustAccBoundsCalculator,
)
from core.calculator import BoundsCalculator, KernelEntries
from core.kernel import batch, layout, outputs
from core.kernel.jit import STATES, TABLE

JOINTS = [ref.FIG3, ref.FIG4, ref.Joint(-1.0, 0.5, 3.0, 20.0, -5.0)]
DT = 0.01
LIMITS = JointLimits(
    [j.q_min for j in JOINTS],
    [j.q_max for j in JOINTS],
    [j.dq_max for j in JOINTS],
    [j.ddq_max for j in JOINTS],
    [j.ddq_min for j in JOINTS],
)
ERRORS = ErrorBounds(ddq=[0.5, 1.0, 0.25], q=1e-3, dq=1e-2)

CALCULATORS = {
    "nominal": lambda: AccBoundsCalculator(LIMITS, DT),
    "robust": lambda: RobustAccBoundsCalculator(LIMITS, DT, ERRORS),
}


@pytest.fixture(params=sorted(CALCULATORS))
def calculator(request):
    return CALCULATORS[request.param]()


def states(shape, seed=0):
    return ref.random_states(np.random.default_rng(seed), shape, JOINTS)


def per_row_bounds(calculator, q, dq):
    """The bounds of each state by its own call on fresh contiguous copies (the short path)."""
    rows = [calculator(q[i].copy(), dq[i].copy()) for i in range(q.shape[0])]
    return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])


def test_short_path_equals_the_batch_bit_for_bit(calculator):
    q, dq = states((500,))
    lb, ub = calculator(q, dq)
    row_lb, row_ub = per_row_bounds(calculator, q, dq)
    np.testing.assert_array_equal(row_lb, lb)
    np.testing.assert_array_equal(row_ub, ub)
    info = calculator.with_info(q, dq)
    np.testing.assert_array_equal(info.lb, lb)
    np.testing.assert_array_equal(info.ub, ub)
    assert info.repaired.any()  # the sample reaches the empty-interval policy


def test_inputs_the_short_path_does_not_take_give_the_same_bits(calculator):
    q, dq = states((1,))
    expected = calculator(q[0].copy(), dq[0].copy())
    frozen = q[0].copy()
    frozen.setflags(write=False)
    wide = np.zeros((2, 3))
    wide[0] = dq[0]
    for state in [
        (q[0].tolist(), dq[0].tolist()),  # lists
        (frozen, dq[0]),  # read-only
        (q[0], np.asfortranarray(wide)[0]),  # strided
        (q, dq),  # a batch of one: shape (1, 3)
    ]:
        lb, ub = calculator(*state)
        np.testing.assert_array_equal(lb.reshape(-1), expected[0])
        np.testing.assert_array_equal(ub.reshape(-1), expected[1])


@pytest.mark.parametrize("field", ["q", "dq"])
@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_a_non_finite_state_raises_on_every_path(calculator, field, value):
    q, dq = states((1,))
    state = {"q": q[0].copy(), "dq": dq[0].copy()}
    state[field][1] = value
    message = f"{field} is not finite at joint 1"
    with pytest.raises(InvalidStateError, match=message) as caught:
        calculator(state["q"], state["dq"])
    assert (caught.value.field, caught.value.joint) == (field, 1)
    np.testing.assert_equal(caught.value.value, value)
    with pytest.raises(InvalidStateError, match=message):
        calculator(state["q"], state["dq"], out=(np.empty(3), np.empty(3)))
    with pytest.raises(InvalidStateError, match=message):
        calculator(state["q"].tolist(), state["dq"].tolist())
    with pytest.raises(InvalidStateError, match=message):
        calculator.with_info(state["q"], state["dq"])


def test_a_state_of_the_wrong_size_is_refused_not_read_past(calculator):
    with pytest.raises(InvalidStateError, match="do not broadcast with 3 joints"):
        calculator(np.zeros(6), np.zeros(6))
    with pytest.raises(InvalidStateError, match="do not broadcast with 3 joints"):
        calculator(np.zeros(3), np.zeros(2), out=(np.empty(3), np.empty(3)))
    with pytest.raises(TypeError, match="dq"):
        calculator(np.zeros(3))
    with pytest.raises(TypeError, match=r"takes the state \(q, dq\), got 1"):
        calculator.terms(np.zeros(3))


def test_out_writes_the_callers_arrays_on_both_paths(calculator):
    q, dq = states((40,))
    expected = calculator(q, dq)
    lb, ub = np.full((40, 3), 787.0), np.full((40, 3), 787.0)
    assert calculator(q, dq, out=(lb, ub)) == (lb, ub)
    np.testing.assert_array_equal(lb, expected[0])
    np.testing.assert_array_equal(ub, expected[1])
    one = (np.full(3, 787.0), np.full(3, 787.0))
    for i in range(40):
        result = calculator(q[i], dq[i], out=one)
        assert result[0] is one[0] and result[1] is one[1]
        np.testing.assert_array_equal(one[0], expected[0][i])
        np.testing.assert_array_equal(one[1], expected[1][i])
    listed = [np.empty(3), np.empty(3)]
    calculator(q[0], dq[0], out=listed)
    np.testing.assert_array_equal(listed[0], expected[0][0])


def _read_only(shape):
    array = np.zeros(shape)
    array.setflags(write=False)
    return array


# Each: (what, out for a (4, 3) batch, message, the field at fault); every one refused
# before anything is written.
BAD_BATCH_OUTS = [
    (
        "Fortran order",
        lambda: (np.zeros((4, 3), order="F"), np.zeros((4, 3))),
        "C-contiguous",
        "lb",
    ),
    ("transposed", lambda: (np.zeros((3, 4)).T, np.zeros((4, 3))), "C-contiguous", "lb"),
    ("row-strided", lambda: (np.zeros((8, 3))[::2], np.zeros((4, 3))), "C-contiguous", "lb"),
    ("read-only", lambda: (np.zeros((4, 3)), _read_only((4, 3))), "read-only", "ub"),
    ("float32", lambda: (np.zeros((4, 3), np.float32), np.zeros((4, 3))), "float64", "lb"),
    ("wrong shape", lambda: (np.zeros((3, 4)), np.zeros((3, 4))), "shape", "lb"),
    ("flat", lambda: (np.zeros(12), np.zeros(12)), "shape", "lb"),
    ("not arrays", lambda: (np.zeros((4, 3)).tolist(), np.zeros((4, 3))), "numpy array", "lb"),
    ("not a pair", lambda: (np.zeros((4, 3)),), "pair", "out"),
    ("an array", lambda: np.zeros((2, 4, 3)), "pair", "out"),
]


@pytest.mark.parametrize(
    ("what", "make", "message", "field"), BAD_BATCH_OUTS, ids=[b[0] for b in BAD_BATCH_OUTS]
)
def test_batch_out_arrays_that_cannot_be_written_as_given_are_refused(
    calculator, what, make, message, field
):
    q, dq = states((4,))
    out = make()
    before = [np.array(x, copy=True) for x in out]
    with pytest.raises(InvalidOutputError, match=message) as caught:
        calculator(q, dq, out=out)
    assert (caught.value.field, caught.value.joint, caught.value.value) == (field, None, None)
    for old, new in zip(before, out, strict=True):
        np.testing.assert_array_equal(np.asarray(new), old)


BAD_SINGLE_OUTS = [
    ("strided", lambda: (np.zeros(6)[::2], np.zeros(3)), "C-contiguous"),
    ("reversed", lambda: (np.zeros(3)[::-1], np.zeros(3)), "C-contiguous"),
    ("read-only", lambda: (_read_only(3), np.zeros(3)), "read-only"),
    ("float32", lambda: (np.zeros(3, np.float32), np.zeros(3)), "float64"),
    ("int", lambda: (np.zeros(3, int), np.zeros(3)), "float64"),
    ("too short", lambda: (np.zeros(2), np.zeros(2)), "shape"),
    ("too long", lambda: (np.zeros(6), np.zeros(6)), "shape"),
    ("2-D", lambda: (np.zeros((1, 3)), np.zeros((1, 3))), "shape"),
]


@pytest.mark.parametrize(
    ("what", "make", "message"), BAD_SINGLE_OUTS, ids=[b[0] for b in BAD_SINGLE_OUTS]
)
def test_single_state_out_arrays_that_cannot_be_written_are_refused(
    calculator, what, make, message
):
    q, dq = states((1,))
    with pytest.raises(InvalidOutputError, match=message) as caught:
        calculator(q[0], dq[0], out=make())
    assert caught.value.field == "lb"


def test_out_arrays_sharing_memory_are_refused(calculator):
    q, dq = states((1,))
    q, dq = q[0].copy(), dq[0].copy()
    same = np.zeros(3)
    buffer = np.zeros(5)
    with pytest.raises(InvalidOutputError, match="lb and ub share memory") as caught:
        calculator(q, dq, out=(same, same))
    assert caught.value.field == "out"
    with pytest.raises(InvalidOutputError, match="lb and ub share memory"):
        calculator(q, dq, out=(buffer[:3], buffer[2:]))  # one element in common
    with pytest.raises(InvalidOutputError, match="ub shares memory with the state q") as caught:
        calculator(q, dq, out=(np.zeros(3), q))
    assert caught.value.field == "ub"
    state = np.zeros(6)
    state[3:] = dq
    with pytest.raises(InvalidOutputError, match="lb shares memory with the state dq"):
        calculator(q, state[3:], out=(state[2:5], np.zeros(3)))
    batch_q, batch_dq = states((4,))
    with pytest.raises(InvalidOutputError, match="lb shares memory with the state q"):
        calculator(batch_q, batch_dq, out=(batch_q, np.zeros((4, 3))))
    # Disjoint parts of one buffer are fine.
    calculator(q, dq, out=(buffer[:3], np.zeros(3)))
    np.testing.assert_array_equal(buffer[:3], calculator(q, dq)[0])


def test_robust_batches_use_the_threads_and_do_not_depend_on_their_number(monkeypatch):
    from core.kernel import parallel

    calculator = RobustAccBoundsCalculator(LIMITS, DT, ERRORS)
    q, dq = states((batch.PARALLEL_MIN_SIZE // 3 + 1001,), seed=5)
    assert q.size >= batch.PARALLEL_MIN_SIZE
    threaded = []
    for name in ("fill_bounds_parallel", "fill_terms_parallel"):
        entry = getattr(parallel, name)

        def spy(*args, entry=entry, name=name):
            threaded.append(name)
            return entry(*args)

        monkeypatch.setattr(parallel, name, spy)
    results = []
    previous = numba.get_num_threads()
    try:
        for threads in (1, 2):
            numba.set_num_threads(threads)
            info = calculator.with_info(q, dq)
            fields = (info.lower, info.upper, info.repaired, info.conflict)
            results.append((*calculator(q, dq), *fields))
    finally:
        numba.set_num_threads(previous)
    assert threaded == ["fill_terms_parallel", "fill_bounds_parallel"] * 2
    for expected, got in zip(*results, strict=True):
        np.testing.assert_array_equal(expected, got)
    # The chunks of the threaded loop give each state the bounds of its own call.
    for i in [0, 1, 2730, 2731, q.shape[0] - 1]:
        lb, ub = calculator(q[i].copy(), dq[i].copy())
        np.testing.assert_array_equal(results[0][0][i], lb)
        np.testing.assert_array_equal(results[0][1][i], ub)


def test_robust_with_errors_equals_a_new_calculator():
    base = RobustAccBoundsCalculator(LIMITS, DT, ERRORS)
    assert base.with_errors(ErrorBounds(ddq=[0.5, 1.0, 0.25], q=1e-3, dq=1e-2)) is base
    q, dq = states((300,), seed=6)
    for errors in [ErrorBounds(), ErrorBounds(ddq=2.0), ErrorBounds(ddq=0.1, q=1e-4, dq=0.3)]:
        other = base.with_errors(errors)
        fresh = RobustAccBoundsCalculator(LIMITS, DT, errors)
        for got, expected in zip(other(q, dq), fresh(q, dq), strict=True):
            np.testing.assert_array_equal(got, expected)
        assert other.errors is errors
    np.testing.assert_array_equal(
        base(q, dq)[0], RobustAccBoundsCalculator(LIMITS, DT, ERRORS)(q, dq)[0]
    )
    with pytest.raises(core.EmptyRobustKernelError):
        base.with_errors(ErrorBounds(ddq=50.0))


def limits_copy(**changes):
    fields = {
        name: getattr(LIMITS, name).copy()
        for name in ("q_min", "q_max", "dq_max", "ddq_max", "ddq_min")
    }
    return JointLimits(**(fields | changes))


def test_limits_and_errors_are_equal_by_value():
    assert limits_copy() == LIMITS and hash(limits_copy()) == hash(LIMITS)
    assert limits_copy(ddq_max=[10.0, 12.0, 20.000000000000004]) != LIMITS
    assert limits_copy(q_min=[-0.5, -2.0, -1.0], q_max=[0.5, 2.0, 0.5]) == LIMITS
    assert ErrorBounds(ddq=1.0, q=0.5) == ErrorBounds(1.0, 0.5, 0.0)
    assert ErrorBounds(ddq=1.0) != ErrorBounds(ddq=[1.0, 1.0])  # another shape
    assert ErrorBounds(dq=0.0) != ErrorBounds(dq=-0.0)  # another bit pattern
    assert ErrorBounds() != LIMITS and LIMITS != "limits"
    assert len({LIMITS, limits_copy(), JointLimits(-1.0, 1.0, 1.0, 1.0)}) == 2


def test_caches_hit_for_equal_limits_and_errors():
    from core import acceleration_bounds, robust, units

    q, dq = states((2,), seed=7)
    core.acc_bounds(q, dq, limits_copy(), DT)
    core.robust_acc_bounds(q, dq, limits_copy(), DT, ErrorBounds(ddq=0.5))
    caches = (acceleration_bounds._calculator, robust._calculator)
    hits = [cached.cache_info().hits for cached in caches]
    core.acc_bounds(q, dq, limits_copy(), DT)
    core.robust_acc_bounds(q, dq, limits_copy(), DT, ErrorBounds(ddq=0.5))
    core.acc_bounds_with_info(q, dq, limits_copy(), DT)
    assert [cached.cache_info().hits for cached in caches] == [hits[0] + 2, hits[1] + 1]
    assert units.kernel_table(limits_copy(), DT) is units.kernel_table(limits_copy(), DT)


# A third calculator with one more state array, as the jerk-limited one has: the
# skeleton with entries of its own (here the window [p - 1, p + 1] around a previous
# acceleration p, clipped to the acceleration limits).
@numba.njit(error_model="numpy")
def _window_range(q, dq, p, table, lb, ub, stop):
    for i in range(stop):
        if not (np.isfinite(q[i]) and np.isfinite(dq[i]) and np.isfinite(p[i])):
            return i
        j = i % table.shape[1]
        lb[i] = max(p[i] - 1.0, table[0, j])
        ub[i] = min(p[i] + 1.0, table[1, j])
    return layout.DONE


@numba.njit(f"int64(int64, {STATES}, {STATES}, {STATES}, {TABLE}, {STATES}, {STATES})")
def _window_state(method, q, dq, p, table, lb, ub):
    n = table.shape[1]
    if q.size != n or dq.size != n or p.size != n or lb.size != n or ub.size != n:
        return layout.NOT_ONE_STATE
    if outputs.overlap(lb, ub):
        return layout.OVERLAP
    for x in (q, dq, p):
        if outputs.overlap(lb, x) or outputs.overlap(ub, x):
            return layout.OVERLAP
    return _window_range(q, dq, p, table, lb, ub, n)


def _window_batch(method, q, dq, p, table, lb, ub):
    return _window_range(q, dq, p, table, lb, ub, q.size)


class WindowCalculator(BoundsCalculator):
    STATE = ("q", "dq", "ddq_prev")

    def __init__(self, limits):
        table = np.ascontiguousarray(np.stack([limits.ddq_min, limits.ddq_max]))
        entries = KernelEntries(_window_state, _window_batch, terms=None)
        super().__init__(limits, DT, table, 0, entries)


def test_a_calculator_with_three_state_arrays_gets_the_skeletons_call():
    calculator = WindowCalculator(LIMITS)
    q, dq = states((5,))
    p = np.linspace(-12.0, 25.0, 15).reshape(5, 3)
    expected = (np.maximum(p - 1.0, LIMITS.ddq_min), np.minimum(p + 1.0, LIMITS.ddq_max))
    for got, want in zip(calculator(q, dq, p), expected, strict=True):
        np.testing.assert_array_equal(got, want)
    one = (np.empty(3), np.empty(3))
    assert calculator(q[2], dq[2], p[2], out=one) == one
    np.testing.assert_array_equal(one[1], expected[1][2])
    broadcast = calculator(q, dq, 0.5)[0]  # a scalar previous acceleration broadcasts
    np.testing.assert_array_equal(broadcast, np.full((5, 3), -0.5))
    with pytest.raises(InvalidStateError, match="ddq_prev is not finite at joint 2") as caught:
        calculator(q[0], dq[0], [0.0, 0.0, np.nan])
    assert (caught.value.field, caught.value.joint) == ("ddq_prev", 2)
    with pytest.raises(InvalidStateError, match=r"ddq_prev \(2,\) do not broadcast") as caught:
        calculator(q[0], dq[0], np.zeros(2))
    assert (caught.value.field, caught.value.joint) == ("ddq_prev", None)
    with pytest.raises(InvalidOutputError, match="ub shares memory with the state ddq_prev"):
        calculator(q[0], dq[0], p[0], out=(np.empty(3), p[0]))
    with pytest.raises(InvalidOutputError, match="C-contiguous"):
        calculator(q, dq, p, out=(np.empty((3, 5)).T, np.empty((5, 3))))
