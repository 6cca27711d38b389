"""The calculator skeleton (core.calculator) beyond the contract every model's calculator
keeps (test_model_contract.py): the robust batches use the threads, a robust calculator for
other errors equals a new one, the caches are keyed by value, and a calculator with a third
state array and entries of its own gets the skeleton's call."""

import core_reference as ref
import numba
import numpy as np
import pytest
from core_support import limits_of

import core
from core import (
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
LIMITS = limits_of(*JOINTS)
ERRORS = ErrorBounds(ddq=[0.5, 1.0, 0.25], q=1e-3, dq=1e-2)


def states(shape, seed=0):
    return ref.random_states(np.random.default_rng(seed), shape, JOINTS)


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
    from core import units
    from core.nominal import acceleration_bounds
    from core.robust import bounds as robust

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
