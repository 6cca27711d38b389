"""The jerk analogue of condition (11): room to come to rest after the greedy stop.

The per-side bounds of :mod:`core.jerk` let greedy braking reach the limit with zero
velocity while braking at up to ``|ddq_min|``. From there the joint must come to rest
(``dq = 0`` and ``ddq = 0``) with jerk-limited steps, which takes it back from the limit:
this *recovery* must fit in the range ``q_max - q_min`` and its reverse speed in ``dq_max``
(docs/jerk_bounds.md). The worst case is the apex at the start of a step braking at ``b``:
that step ends with velocity ``-b dt``; then the acceleration ramps up by ``s = dddq_max dt``
per step to a peak and back down to 0, the peak chosen so that the velocity ends at 0.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .limits import JointLimits, check_time_step
from .viability import satisfies_discretization_condition


def recovery_profile(brake: float, step: float, n_peak: int, peak: float) -> list[float]:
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


def recovery(brake: float, accelerate: float, step: float, dt: float) -> tuple[float, float]:
    """``(displacement, reverse speed)`` of the recovery from an apex braking at ``brake``.

    The peak acceleration is the smallest (at most ``accelerate``, held as long as needed)
    with which the velocity returns to zero: found by bisection on the velocity, which is
    monotone in the peak.
    """

    def final_velocity(peak: float, n_peak: int) -> float:
        return dt * math.fsum(recovery_profile(brake, step, n_peak, peak))

    n_peak = 0
    while final_velocity(accelerate, n_peak) < 0.0:
        n_peak += 1
    lo, hi = 0.0, accelerate
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if final_velocity(mid, n_peak) < 0.0 else (lo, mid)
    v = x = lowest_v = 0.0
    for a in recovery_profile(brake, step, n_peak, hi):
        x += dt * v + 0.5 * dt * dt * a
        v += dt * a
        lowest_v = min(lowest_v, v)
    return -x, -lowest_v


def satisfies_jerk_discretization_condition(
    limits: JointLimits, dt: float
) -> npt.NDArray[np.bool_]:
    """Per joint: the recovery of :func:`recovery` fits both ways, and (11) holds.

    ``q_max - q_min`` at least the displacement and ``dq_max`` at least the reverse speed of
    the recovery from either limit. Joints without a jerk limit, or whose jerk step covers
    the acceleration range (greedy braking is Algorithm 3's), check condition (11) only.
    """
    dt = check_time_step(dt)
    ok = satisfies_discretization_condition(limits, dt)
    for j in range(limits.n_joints):
        step = float(limits.dddq_max[j]) * dt
        up, down = float(-limits.ddq_min[j]), float(limits.ddq_max[j])
        if not step < up + down:
            continue
        span = float(limits.q_max[j] - limits.q_min[j])
        for brake, accelerate in ((up, down), (down, up)):
            displacement, speed = recovery(brake, accelerate, step, dt)
            ok[j] &= displacement <= span and speed <= float(limits.dq_max[j])
    return ok
