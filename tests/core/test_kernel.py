"""The compiled kernel (core.kernel): its entry points, the parallel path, the out= form, one
compiled signature per entry point, and a light ``import core``."""

import subprocess
import sys

import core_reference as ref
import numba
import numpy as np
import pytest
from core_support import limits_of

from core import AccBoundsCalculator, BoundsError, acc_bounds, acc_bounds_with_info
from core.kernel import batch, jit, parallel, sides

JOINTS = [ref.FIG3, ref.FIG4, ref.Joint(-1.0, 0.5, 3.0, 20.0, -5.0)]
DT = 0.01


def large_batch(seed=0):
    n_states = batch.PARALLEL_MIN_SIZE // len(JOINTS) + 1001
    q, dq = ref.random_states(np.random.default_rng(seed), (n_states,), JOINTS)
    assert q.size >= batch.PARALLEL_MIN_SIZE  # the parallel path is taken
    return q, dq


def in_chunks(function, q, dq, size=997):
    parts = [function(q[s : s + size], dq[s : s + size]) for s in range(0, q.shape[0], size)]
    return [np.concatenate(p) for p in zip(*parts, strict=True)]


def test_parallel_path_equals_small_batches():
    limits = limits_of(*JOINTS)
    calculator = AccBoundsCalculator(limits, DT)
    q, dq = large_batch()
    lb, ub = calculator(q, dq)
    small_lb, small_ub = in_chunks(calculator, q, dq)
    np.testing.assert_array_equal(lb, small_lb)
    np.testing.assert_array_equal(ub, small_ub)
    info = calculator.with_info(q, dq)
    assert info.repaired.any() and not info.repaired.all()
    np.testing.assert_array_equal(info.lb, lb)
    np.testing.assert_array_equal(info.ub, ub)
    small = [calculator.with_info(q[s : s + 997], dq[s : s + 997]) for s in range(0, len(q), 997)]
    for field in ("lower", "upper"):
        np.testing.assert_array_equal(
            getattr(info, field), np.concatenate([getattr(p, field) for p in small], axis=1)
        )
    np.testing.assert_array_equal(info.repaired, np.concatenate([p.repaired for p in small]))
    for index in [0, 1, parallel.CHUNK_SIZE // 3, parallel.CHUNK_SIZE // 3 + 1, len(q) - 1]:
        one_lb, one_ub = acc_bounds(q[index], dq[index], limits, DT)
        np.testing.assert_array_equal(lb[index], one_lb)
        np.testing.assert_array_equal(ub[index], one_ub)


def test_results_do_not_depend_on_the_number_of_threads():
    calculator = AccBoundsCalculator(limits_of(*JOINTS), DT)
    q, dq = large_batch(seed=1)
    results = []
    previous = numba.get_num_threads()
    try:
        for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
            numba.set_num_threads(threads)
            info = calculator.with_info(q, dq)
            results.append((*calculator(q, dq), info.lower, info.upper, info.repaired))
    finally:
        numba.set_num_threads(previous)
    for got in results[1:]:
        for expected, value in zip(results[0], got, strict=True):
            np.testing.assert_array_equal(expected, value)


def test_non_finite_state_in_a_large_batch_is_reported():
    calculator = AccBoundsCalculator(limits_of(*JOINTS), DT)
    q, dq = large_batch()
    dq[-5, 2] = np.nan
    with pytest.raises(BoundsError, match="dq is not finite at joint 2"):
        calculator(q, dq)
    with pytest.raises(BoundsError, match="dq is not finite at joint 2"):
        calculator.with_info(q, dq)


def test_out_form_writes_into_the_given_arrays():
    limits = limits_of(*JOINTS)
    calculator = AccBoundsCalculator(limits, DT)
    q, dq = ref.random_states(np.random.default_rng(2), (20,), JOINTS)
    lb, ub = np.empty(3), np.empty(3)
    for i in range(20):
        result = calculator(q[i], dq[i], out=(lb, ub))
        assert result[0] is lb and result[1] is ub
        expected = acc_bounds(q[i], dq[i], limits, DT)
        np.testing.assert_array_equal(lb, expected[0])
        np.testing.assert_array_equal(ub, expected[1])
    batch_out = (np.empty((20, 3)), np.empty((20, 3)))
    calculator(q, dq, out=batch_out)
    np.testing.assert_array_equal(batch_out[0], acc_bounds(q, dq, limits, DT)[0])


@pytest.mark.parametrize(
    "out",
    [
        (np.empty(2), np.empty(3)),  # wrong shape
        (np.empty(3, dtype=np.float32), np.empty(3)),  # wrong dtype
        (np.empty(6)[::2], np.empty(3)),  # not contiguous
        (np.empty(3),),  # not a pair
        ([0.0, 0.0, 0.0], np.empty(3)),  # not an array
    ],
)
def test_out_arrays_of_the_wrong_kind_raise(out):
    calculator = AccBoundsCalculator(limits_of(*JOINTS), DT)
    with pytest.raises(BoundsError, match="out"):
        calculator(np.zeros(3), np.zeros(3), out=out)


def test_each_entry_point_has_one_compiled_signature():
    # Inputs of every kind (ints, lists, scalars, read-only, non-contiguous, float32, batch
    # shapes) are normalised before the kernel: nothing compiles a second specialisation.
    limits = limits_of(*JOINTS)
    calculator = AccBoundsCalculator(limits, DT)
    q, dq = ref.random_states(np.random.default_rng(3), (4, 6), JOINTS)
    frozen = q[0, 0].copy()
    frozen.setflags(write=False)
    for state in [
        (q, dq),
        (q[0, 0], dq[0, 0]),
        (np.asfortranarray(q[0]), dq[0]),
        (q[:, ::2], dq[:, ::2]),
        ([0, 0, 0], [1, 0, -1]),
        (0.0, 0.0),
        (frozen, dq[0, 0].astype(np.float32)),
    ]:
        shape = calculator(*state)[0].shape
        calculator.with_info(*state)
        calculator(*state, repaired=np.empty(shape, bool))
    entries = [batch.fill_state, batch.fill_bounds, batch.fill_terms, batch.fill_resolved]
    for entry in [*entries, batch.fill_flagged_state]:
        assert len(entry.dispatcher.signatures) == 1, entry


def test_joint_bounds_are_the_two_mirrored_sides():
    # The kernel's joint loop is the two sides of core.kernel.sides, mirrored by hand here.
    joint = ref.Joint(-1.0, 0.5, 3.0, 20.0, -5.0)
    q, dq = ref.random_states(np.random.default_rng(4), (200,), [joint])
    info = acc_bounds_with_info(q, dq, limits_of(joint), DT)
    for i in range(200):
        x, v = float(q[i, 0]), float(dq[i, 0])
        upper = sides.side_bounds(joint.q_max - x, v, -joint.ddq_min, DT, joint.dq_max)
        lower = sides.side_bounds(x - joint.q_min, -v, joint.ddq_max, DT, joint.dq_max)
        assert list(info.upper[:3, i, 0]) == list(upper)
        assert list(info.lower[:3, i, 0]) == [-b for b in lower]
        tight_up = sides.tightest(*upper, joint.ddq_max)
        tight_lo = sides.tightest(*lower, -joint.ddq_min)
        lb, ub, repaired = sides.interval_from_sides(tight_lo, tight_up, -5.0, 20.0)
        assert (lb, ub, repaired) == (info.lb[i, 0], info.ub[i, 0], info.repaired[i, 0])


def test_import_core_does_not_import_numba():
    code = "import sys, core; assert 'numba' not in sys.modules, 'numba imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_cached_code_is_stamped_with_the_whole_package_source():
    # A change in a function that others inline (core.kernel.sides) must invalidate them too.
    for entry in [
        batch.fill_bounds.dispatcher,
        parallel.fill_bounds_parallel.dispatcher,
        sides.position_bound,
    ]:
        locator = entry._cache._impl.locator
        assert isinstance(locator, jit.UserDirLocator | jit.InTreeLocator), type(locator)
        assert locator.get_source_stamp() == jit.source_fingerprint()
