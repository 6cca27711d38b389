"""Algorithm 4 (core.torque) against an independent per-sample loop, and its guarantees."""

import os

import numpy as np
import pinocchio as pin
import pytest

import core
from core import torque
from core.torque import acc_bounds_from_torque, sample_states, torque_acc_bounds


def sample_manipulator() -> pin.Model:
    """pinocchio's 6-DoF sample manipulator (gravity along -z) with limits under which every
    Algorithm 4 interval is non-empty: |dq| <= 2 rad/s, |tau| <= 100 N m."""
    model = pin.buildSampleModelManipulator()
    model.velocityLimit = np.full(model.nv, 2.0)
    model.effortLimit = np.full(model.nv, 100.0)
    return model


@pytest.fixture(scope="module")
def model():
    return sample_manipulator()


def brute_force(model, n_samples, seed, tau_max):
    """Algorithm 4 as printed: one state at a time, one joint at a time, plain Python."""
    rng = np.random.Generator(np.random.PCG64(seed))
    data = model.createData()
    lo, hi = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
    v = np.array(model.velocityLimit)
    n = model.nv
    ub, lb = [np.inf] * n, [-np.inf] * n
    ub_at, lb_at = [None] * n, [None] * n
    for i in range(n_samples):
        u = rng.random(2 * n)
        q = lo + (hi - lo) * u[:n]
        dq = v * (2.0 * u[n:] - 1.0)
        mass = pin.crba(model, data, q).copy()
        bias = pin.nonLinearEffects(model, data, q, dq).copy()
        for j in range(n):
            upper = (tau_max[j] - bias[j]) / mass[j, j]
            lower = (-tau_max[j] - bias[j]) / mass[j, j]
            if upper < ub[j]:
                ub[j], ub_at[j] = upper, i
            if lower > lb[j]:
                lb[j], lb_at[j] = lower, i
    return np.array(lb), np.array(ub), np.array(lb_at), np.array(ub_at)


def test_matches_brute_force_loop(model):
    tau_max = np.array(model.effortLimit)
    lb, ub, lb_at, ub_at = brute_force(model, 500, 3, tau_max)
    result = torque_acc_bounds(model, 500, seed=3)
    np.testing.assert_array_equal(result.lb, lb)
    np.testing.assert_array_equal(result.ub, ub)
    np.testing.assert_array_equal(result.lb_sample, lb_at)
    np.testing.assert_array_equal(result.ub_sample, ub_at)
    assert result.n_samples == 500 and result.seed == 3 and result.seconds > 0.0


def test_contract_function_and_lazy_export(model):
    lb, ub = core.acc_bounds_from_torque(model, 200, tau_max=7.0, seed=1)
    result = torque_acc_bounds(model, 200, tau_max=np.full(model.nv, 7.0), seed=1)
    np.testing.assert_array_equal(lb, result.lb)
    np.testing.assert_array_equal(ub, result.ub)
    assert core.acc_bounds_from_torque is acc_bounds_from_torque


def test_seeding_is_deterministic(model):
    first = acc_bounds_from_torque(model, 300, seed=11)
    again = acc_bounds_from_torque(model, 300, seed=11)
    other = acc_bounds_from_torque(model, 300, seed=12)
    np.testing.assert_array_equal(first[0], again[0])
    np.testing.assert_array_equal(first[1], again[1])
    assert not np.array_equal(first[1], other[1])


def test_independent_of_chunk_size(model, monkeypatch):
    reference = torque_acc_bounds(model, 1000, seed=5)
    monkeypatch.setattr(torque, "CHUNK_SIZE", 37)
    chunked = torque_acc_bounds(model, 1000, seed=5)
    for name in ("lb", "ub", "lb_sample", "ub_sample"):
        np.testing.assert_array_equal(getattr(chunked, name), getattr(reference, name))
    q, dq = sample_states(model, 0, 1000, seed=5)
    q_tail, dq_tail = sample_states(model, 600, 400, seed=5)
    np.testing.assert_array_equal(q[600:], q_tail)
    np.testing.assert_array_equal(dq[600:], dq_tail)


def test_independent_of_worker_count(model, monkeypatch):
    monkeypatch.setattr(torque, "CHUNK_SIZE", 500)
    serial = torque_acc_bounds(model, 2100, seed=9, workers=1)
    parallel = torque_acc_bounds(model, 2100, seed=9, workers=2)
    assert serial.workers == 1 and parallel.workers == 2
    for name in ("lb", "ub", "lb_sample", "ub_sample"):
        np.testing.assert_array_equal(getattr(parallel, name), getattr(serial, name))


def test_runs_in_this_process_unless_asked_for_workers(model, monkeypatch):
    def no_pool(*args, **kwargs):
        raise AssertionError("forked worker processes without being asked")

    monkeypatch.setattr(torque, "PARALLEL_MIN_SAMPLES", 100)
    monkeypatch.setattr(torque, "CHUNK_SIZE", 100)
    monkeypatch.setattr(torque, "ProcessPoolExecutor", no_pool)
    assert torque_acc_bounds(model, 1000, seed=2).workers == 1
    assert torque.parallel_workers(99) == 1
    assert torque.parallel_workers(1000) == len(os.sched_getaffinity(0))


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_a_worker_count_below_one_or_not_an_integer_is_refused(model, workers):
    with pytest.raises(core.BoundsError, match="workers"):
        torque_acc_bounds(model, 10, workers=workers)


def test_bounds_hold_at_every_sample(model):
    """Each sampled state with only joint j accelerating at its bound stays within tau_max."""
    tau_max = np.array(model.effortLimit)
    result = torque_acc_bounds(model, 200, seed=2)
    assert not result.empty.any()
    q, dq = sample_states(model, 0, 200, seed=2)
    data = model.createData()
    for qi, dqi in zip(q, dq, strict=True):
        mass = pin.crba(model, data, qi).copy()
        bias = pin.nonLinearEffects(model, data, qi, dqi).copy()
        for j in range(model.nv):
            for a in (result.lb[j], result.ub[j]):
                assert abs(mass[j, j] * a + bias[j]) <= tau_max[j] * (1 + 1e-12)


def test_empty_interval_against_gravity(model):
    """A torque limit below the gravity torque at the shoulder leaves no feasible interval."""
    tau_max = np.array(model.effortLimit)
    tau_max[1] = 0.5  # shoulder2 lifts the whole arm: gravity needs far more than 0.5 N m
    result = torque_acc_bounds(model, 300, tau_max=tau_max, seed=0)
    assert result.empty_joints == [1]
    assert result.lb[1] > result.ub[1]
    assert not result.empty[[0, 2, 3, 4, 5]].any()


def test_coupled_variant_is_conservative_and_sound(model):
    a = np.full(model.nv, 2.0)
    paper = torque_acc_bounds(model, 300, seed=4)
    coupled = torque_acc_bounds(model, 300, seed=4, coupled_acc_max=a)
    assert np.all(coupled.lb >= paper.lb) and np.all(coupled.ub <= paper.ub)
    zero = torque_acc_bounds(model, 300, seed=4, coupled_acc_max=0.0)
    np.testing.assert_array_equal(zero.lb, paper.lb)
    np.testing.assert_array_equal(zero.ub, paper.ub)
    # Soundness: any other-joint accelerations within +-a keep |tau_j| <= tau_max_j.
    tau_max = np.array(model.effortLimit)
    q, dq = sample_states(model, 0, 300, seed=4)
    data = model.createData()
    rng = np.random.default_rng(0)
    for qi, dqi in zip(q[:40], dq[:40], strict=True):
        mass = pin.crba(model, data, qi).copy()
        bias = pin.nonLinearEffects(model, data, qi, dqi).copy()
        for j in range(model.nv):
            worst = a * np.sign(mass[j])  # the vertex maximising the coupling torque
            for ddq_j, sign in ((coupled.ub[j], 1.0), (coupled.lb[j], -1.0)):
                for others in (sign * worst, rng.uniform(-a, a)):
                    ddq = others.copy()
                    ddq[j] = ddq_j
                    assert abs(mass[j] @ ddq + bias[j]) <= tau_max[j] * (1 + 1e-12)
    assert paper.self_consistent
    assert coupled.self_consistent == bool(
        np.all(np.maximum(-coupled.lb, coupled.ub) <= a) and not coupled.empty.any()
    )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_samples": 0}, "n_samples"),
        ({"n_samples": 10, "tau_max": -1.0}, "tau_max"),
        ({"n_samples": 10, "coupled_acc_max": np.inf}, "coupled_acc_max"),
    ],
)
def test_invalid_arguments(model, kwargs, match):
    with pytest.raises(core.BoundsError, match=match):  # a ValueError, like every core error
        torque_acc_bounds(model, **kwargs)


def test_infinite_limits_rejected():
    model = sample_manipulator()
    model.velocityLimit = np.full(model.nv, np.inf)
    with pytest.raises(core.InvalidLimitsError, match="velocityLimit") as caught:
        torque_acc_bounds(model, 10)
    fields = (caught.value.field, caught.value.joint, caught.value.value)
    assert fields == ("model.velocityLimit", 0, np.inf)
