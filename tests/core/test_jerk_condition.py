"""The closed-form jerk condition (core.jerk.condition) against the per-step implementation it
replaced, kept here as the reference: the profile built step by step and its peak found by
bisection on the summed velocity."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import core
from core import JointLimits
from core.jerk.condition import recovery


def reference_profile(brake: float, step: float, n_peak: int, peak: float) -> list[float]:
    """The accelerations ``-brake, ramp up by step to peak, ramp down by step to 0``."""
    accelerations = [-brake]
    a = -brake
    while a + step < peak:
        a += step
        accelerations.append(a)
    accelerations.extend([peak] * n_peak)
    a = peak
    while a > 0.0:
        a = max(a - step, 0.0)
        accelerations.append(a)
    return accelerations


def reference_recovery(
    brake: float, accelerate: float, step: float, dt: float
) -> tuple[float, float]:
    """``(displacement, reverse speed)``: the peak by bisection, the profile step by step."""

    def final_velocity(peak: float, n_peak: int) -> float:
        return dt * math.fsum(reference_profile(brake, step, n_peak, peak))

    n_peak = 0
    while final_velocity(accelerate, n_peak) < 0.0:
        n_peak += 1
    lo, hi = 0.0, accelerate
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if final_velocity(mid, n_peak) < 0.0 else (lo, mid)
    v = x = lowest_v = 0.0
    for a in reference_profile(brake, step, n_peak, hi):
        x += dt * v + 0.5 * dt * dt * a
        v += dt * a
        lowest_v = min(lowest_v, v)
    return -x, -lowest_v


def reference_condition(limits: JointLimits, dt: float) -> np.ndarray:
    ok = core.satisfies_discretization_condition(limits, dt)
    for j in range(limits.n_joints):
        step = float(limits.dddq_max[j]) * dt
        up, down = float(-limits.ddq_min[j]), float(limits.ddq_max[j])
        if not step < up + down:
            continue
        span = float(limits.q_max[j] - limits.q_min[j])
        for brake, accelerate in ((up, down), (down, up)):
            displacement, speed = reference_recovery(brake, accelerate, step, dt)
            ok[j] &= displacement <= span and speed <= float(limits.dq_max[j])
    return ok


def random_ramps(rng: np.random.Generator, count: int) -> list[tuple[float, float, float, float]]:
    """``(brake, accelerate, step, dt)`` with ramps of 1 to 150 steps, no ratio an integer
    (where the reference's repeated additions decide a tie by their rounding)."""
    ramps = []
    for _ in range(count):
        brake, accelerate = rng.uniform(0.5, 20.0, size=2)
        step = (brake + accelerate) / rng.uniform(1.05, 150.0)
        ramps.append(
            (float(brake), float(accelerate), float(step), float(10 ** rng.uniform(-3, -1)))
        )
    return ramps


def test_the_recovery_is_the_reference_one():
    """Displacement and reverse speed agree to rounding on random ramps, short and long,
    with the peak held or not."""
    for brake, accelerate, step, dt in random_ramps(np.random.default_rng(5), 300):
        got = recovery(brake, accelerate, step, dt)
        expected = reference_recovery(brake, accelerate, step, dt)
        np.testing.assert_allclose(got, expected, rtol=1e-9, err_msg=str((brake, accelerate, step)))


@pytest.mark.parametrize(
    ("brake", "accelerate", "step"),
    [(10.0, 10.0, 5.0), (4.0, 9.0, 0.5), (12.0, 8.0, 2.0), (10.0, 10.0, 0.25), (3.0, 1.0, 1.0)],
)
def test_ramps_of_whole_steps_are_the_reference_ones(brake, accelerate, step):
    """Ratios that are whole numbers in exact arithmetic (FR3: 10, 10, 5): where the ramp's
    values land on the peak exactly, as the reference's repeated additions do here."""
    np.testing.assert_allclose(
        recovery(brake, accelerate, step, 1e-3),
        reference_recovery(brake, accelerate, step, 1e-3),
        rtol=1e-9,
    )


def test_the_verdict_is_the_reference_one_on_a_dense_sweep():
    """Joints whose range and velocity limit straddle the recovery's (0.8 to 1.25 times), so
    that both verdicts occur, and the built-in kinds of limits (FR3, asymmetric, slow ramps)."""
    rng = np.random.default_rng(11)
    verdicts = []
    for brake, accelerate, step, dt in random_ramps(rng, 250):
        displacement, speed = reference_recovery(brake, accelerate, step, dt)
        mirrored, mirrored_speed = reference_recovery(accelerate, brake, step, dt)
        span = max(displacement, mirrored) * rng.uniform(0.8, 1.25)
        dq_max = max(speed, mirrored_speed, dt * max(brake, accelerate)) * rng.uniform(0.8, 1.25)
        limits = JointLimits(0.0, span, dq_max, accelerate, -brake, step / dt)
        expected = reference_condition(limits, dt)
        np.testing.assert_array_equal(
            core.satisfies_jerk_discretization_condition(limits, dt), expected
        )
        verdicts.append(bool(expected[0]))
    assert 50 < sum(verdicts) < 200
    built_in = [
        (JointLimits(-1.0, 1.0, 2.0, 10.0, -10.0, 5000.0), 1e-3),
        (JointLimits(-0.5, 0.8, 1.5, 8.0, -12.0, 300.0), 0.01),
        (JointLimits(-2.0, 2.0, 2.0, 12.0, -12.0, 400.0), 0.01),
        (JointLimits(-1.0, 1.0, 3.0, 10.0, -5.0, 20.0), 0.01),
        (JointLimits(0.0, 0.01, 0.3, 10.0, -10.0, [200.0 * 2.0**k for k in range(8)]), 0.01),
        (JointLimits(-0.5, -0.4932, 0.072, 9.0, -4.0, 300.0), 2e-3),
    ]
    for limits, dt in built_in:
        np.testing.assert_array_equal(
            core.satisfies_jerk_discretization_condition(limits, dt),
            reference_condition(limits, dt),
        )


@pytest.mark.parametrize("dddq_max", [1e-12, 1e-3, 0.3])
def test_tiny_jerk_limits_are_decided_at_once(dddq_max):
    """Ramps of 10^15 steps cost what ramps of three do (the reference ran out of memory at
    1e-12): a recovery that long fits in no range."""
    limits = JointLimits(-0.5, -0.4932, 0.072, 9.0, -4.0, dddq_max)
    start = time.perf_counter()
    ok = core.satisfies_jerk_discretization_condition(limits, 2e-3)
    assert time.perf_counter() - start < 0.05
    assert not ok.any()
