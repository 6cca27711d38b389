"""The jerk-limited calculator (core.jerk) as a calculator of core.calculator: the short path
equals the general one, out= writes the caller's arrays or refuses them (InvalidOutputError,
before anything is written, overlaps with q, dq and ddq_prev included), a large batch (one
thread) gives each state the single-state call's bounds."""

import numpy as np
import pytest

from core import (
    InvalidOutputError,
    InvalidStateError,
    JerkAccBoundsCalculator,
    JerkConstraint,
    JointLimits,
)
from core.kernel import batch

LIMITS = JointLimits(
    [-1.0, -0.5, -2.0],
    [1.0, 0.8, 0.5],
    [2.0, 1.5, 3.0],
    [10.0, 8.0, 6.0],
    [-10.0, -12.0, -2.0],
    dddq_max=[5000.0, 300.0, np.inf],
)
DT = 1e-3


@pytest.fixture(scope="module")
def calculator():
    return JerkAccBoundsCalculator(LIMITS, DT)


def states(shape, seed=0):
    """``(q, dq, ddq_prev)`` in and around the limits (so that some intervals are repaired)."""
    rng = np.random.default_rng(seed)
    span = LIMITS.q_max - LIMITS.q_min
    q = LIMITS.q_min - 0.1 * span + 1.2 * span * rng.random((*shape, 3))
    dq = LIMITS.dq_max * rng.uniform(-1.2, 1.2, (*shape, 3))
    ddq = LIMITS.ddq_min + (LIMITS.ddq_max - LIMITS.ddq_min) * rng.uniform(-0.1, 1.1, (*shape, 3))
    return q, dq, ddq


def test_short_path_equals_the_batch_and_with_info_bit_for_bit(calculator):
    q, dq, ddq = states((2000,))
    lb, ub = calculator(q, dq, ddq)
    rows = [calculator(q[i].copy(), dq[i].copy(), ddq[i].copy()) for i in range(len(q))]
    np.testing.assert_array_equal(np.array([r[0] for r in rows]), lb)
    np.testing.assert_array_equal(np.array([r[1] for r in rows]), ub)
    info = calculator.with_info(q, dq, ddq)
    np.testing.assert_array_equal(info.lb, lb)
    np.testing.assert_array_equal(info.ub, ub)
    assert info.lower.shape == info.upper.shape == (len(JerkConstraint), 2000, 3)
    assert info.repaired.any() and not info.repaired.all()
    assert (calculator.calc(q, dq, ddq)[0] == lb).all()


def test_conflicts_are_the_repairs_where_both_sides_bind(calculator):
    """A conflict (the skeleton's ``terms``) is a repair where each side's kinematic bound
    (position, peak velocity, peak position) is strictly tighter than the window within the
    acceleration limits, read off the per-constraint rows."""
    terms = calculator.terms(*states((20000,), seed=3))
    kinematic = slice(JerkConstraint.POSITION, None)
    limits = slice(JerkConstraint.WINDOW, JerkConstraint.POSITION)
    low_binds = terms.lower[kinematic].max(axis=0) > terms.lower[limits].max(axis=0)
    high_binds = terms.upper[kinematic].min(axis=0) < terms.upper[limits].min(axis=0)
    window_empty = terms.lower[limits].max(axis=0) > terms.upper[limits].min(axis=0)
    expected = terms.repaired & low_binds & high_binds & ~window_empty
    np.testing.assert_array_equal(terms.conflict, expected)
    assert terms.conflict.any() and (terms.repaired & ~terms.conflict).any()


@pytest.mark.parametrize("field", ["q", "dq", "ddq_prev"])
def test_a_non_finite_state_raises_on_every_path(calculator, field):
    q, dq, ddq = (x[0].copy() for x in states((1,)))
    state = {"q": q, "dq": dq, "ddq_prev": ddq}
    state[field][2] = np.nan
    message = f"{field} is not finite at joint 2"
    for call in [
        lambda: calculator(*state.values()),
        lambda: calculator(*state.values(), out=(np.empty(3), np.empty(3))),
        lambda: calculator(*(x.tolist() for x in state.values())),
        lambda: calculator.with_info(*state.values()),
    ]:
        with pytest.raises(InvalidStateError, match=message):
            call()


def test_a_state_of_the_wrong_size_or_count_is_refused(calculator):
    with pytest.raises(InvalidStateError, match="do not broadcast with 3 joints"):
        calculator(np.zeros(3), np.zeros(3), np.zeros(2), out=(np.empty(3), np.empty(3)))
    with pytest.raises(InvalidStateError, match="do not broadcast with 3 joints"):
        calculator(np.zeros(6), np.zeros(6), np.zeros(6))
    with pytest.raises(TypeError, match=r"takes the state \(q, dq, ddq_prev\), got 2"):
        calculator(np.zeros(3), np.zeros(3))


def test_out_writes_the_callers_arrays_on_both_paths(calculator):
    q, dq, ddq = states((40,))
    expected = calculator(q, dq, ddq)
    lb, ub = np.full((40, 3), 787.0), np.full((40, 3), 787.0)
    assert calculator(q, dq, ddq, out=(lb, ub)) == (lb, ub)
    np.testing.assert_array_equal(lb, expected[0])
    np.testing.assert_array_equal(ub, expected[1])
    one = (np.full(3, 787.0), np.full(3, 787.0))
    for i in range(40):
        result = calculator(q[i], dq[i], ddq[i], out=one)
        assert result[0] is one[0] and result[1] is one[1]
        np.testing.assert_array_equal(one[0], expected[0][i])
        np.testing.assert_array_equal(one[1], expected[1][i])


def _read_only(shape):
    array = np.zeros(shape)
    array.setflags(write=False)
    return array


# Each: (what, out for a (4, 3) batch, message).
BAD_BATCH_OUTS = [
    ("Fortran order", lambda: (np.zeros((4, 3), order="F"), np.zeros((4, 3))), "C-contiguous"),
    ("transposed", lambda: (np.zeros((3, 4)).T, np.zeros((4, 3))), "C-contiguous"),
    ("row-strided", lambda: (np.zeros((8, 3))[::2], np.zeros((4, 3))), "C-contiguous"),
    ("read-only", lambda: (np.zeros((4, 3)), _read_only((4, 3))), "read-only"),
    ("float32", lambda: (np.zeros((4, 3), np.float32), np.zeros((4, 3))), "float64"),
    ("wrong shape", lambda: (np.zeros((3, 4)), np.zeros((3, 4))), "shape"),
    ("not a pair", lambda: (np.zeros((4, 3)),), "pair"),
]


@pytest.mark.parametrize(
    ("what", "make", "message"), BAD_BATCH_OUTS, ids=[b[0] for b in BAD_BATCH_OUTS]
)
def test_batch_out_arrays_that_cannot_be_written_as_given_are_refused(
    calculator, what, make, message
):
    q, dq, ddq = states((4,))
    out = make()
    before = [np.array(x, copy=True) for x in out]
    with pytest.raises(InvalidOutputError, match=message):
        calculator(q, dq, ddq, out=out)
    for old, new in zip(before, out, strict=True):
        np.testing.assert_array_equal(new, old)


BAD_SINGLE_OUTS = [
    ("strided", lambda: (np.zeros(6)[::2], np.zeros(3)), "C-contiguous"),
    ("read-only", lambda: (_read_only(3), np.zeros(3)), "read-only"),
    ("float32", lambda: (np.zeros(3, np.float32), np.zeros(3)), "float64"),
    ("too short", lambda: (np.zeros(2), np.zeros(2)), "shape"),
    ("too long", lambda: (np.zeros(6), np.zeros(6)), "shape"),
]


@pytest.mark.parametrize(
    ("what", "make", "message"), BAD_SINGLE_OUTS, ids=[b[0] for b in BAD_SINGLE_OUTS]
)
def test_single_state_out_arrays_that_cannot_be_written_are_refused(
    calculator, what, make, message
):
    q, dq, ddq = (x[0].copy() for x in states((1,)))
    with pytest.raises(InvalidOutputError, match=message):
        calculator(q, dq, ddq, out=make())


@pytest.mark.parametrize("field", ["q", "dq", "ddq_prev"])
def test_out_arrays_sharing_memory_with_the_state_are_refused(calculator, field):
    state = dict(zip(("q", "dq", "ddq_prev"), (x[0].copy() for x in states((1,))), strict=True))
    kept = {name: array.copy() for name, array in state.items()}
    buffer = np.zeros(5)  # the state array, then the outputs overlapping it by one element
    buffer[:3] = state[field]
    state[field] = buffer[:3]
    with pytest.raises(InvalidOutputError, match=f"lb shares memory with the state {field}"):
        calculator(*state.values(), out=(buffer[2:], np.zeros(3)))
    with pytest.raises(InvalidOutputError, match=f"ub shares memory with the state {field}"):
        calculator(*state.values(), out=(np.zeros(3), state[field]))
    for name, array in state.items():  # nothing was written
        np.testing.assert_array_equal(array, kept[name])
    batch_state = list(states((4,)))
    index = ("q", "dq", "ddq_prev").index(field)
    with pytest.raises(InvalidOutputError, match=f"lb shares memory with the state {field}"):
        calculator(*batch_state, out=(batch_state[index], np.zeros((4, 3))))


def test_out_arrays_sharing_memory_with_each_other_are_refused(calculator):
    q, dq, ddq = (x[0].copy() for x in states((1,)))
    same, buffer = np.zeros(3), np.zeros(5)
    with pytest.raises(InvalidOutputError, match="lb and ub share memory"):
        calculator(q, dq, ddq, out=(same, same))
    with pytest.raises(InvalidOutputError, match="lb and ub share memory"):
        calculator(q, dq, ddq, out=(buffer[:3], buffer[2:]))
    calculator(q, dq, ddq, out=(buffer[:3], np.zeros(3)))  # disjoint parts of one buffer
    np.testing.assert_array_equal(buffer[:3], calculator(q, dq, ddq)[0])


def test_a_large_batch_equals_its_states_computed_one_by_one(calculator):
    """Beyond ``PARALLEL_MIN_SIZE`` joint-states (where the other calculators split over
    threads) every state's bounds are those of the single-state call."""
    q, dq, ddq = states((batch.PARALLEL_MIN_SIZE // 3 + 1001,), seed=5)
    assert q.size >= batch.PARALLEL_MIN_SIZE
    lb, ub = calculator(q, dq, ddq)
    terms = calculator.terms(q, dq, ddq)
    np.testing.assert_array_equal(terms.lb, lb)
    np.testing.assert_array_equal(terms.ub, ub)
    rng = np.random.default_rng(0)
    for s in [0, 1, len(q) - 1, *rng.choice(len(q), size=200, replace=False)]:
        one = calculator(q[s].copy(), dq[s].copy(), ddq[s].copy())
        np.testing.assert_array_equal(one[0], lb[s])
        np.testing.assert_array_equal(one[1], ub[s])
