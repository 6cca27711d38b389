"""The jerk analogue of condition (11): room to come to rest after the greedy stop.

The per-side bounds of :mod:`core.jerk.bounds` let greedy braking reach the limit with zero
velocity while braking at up to ``|ddq_min|``. From there the joint must come to rest
(``dq = 0`` and ``ddq = 0``) with jerk-limited steps, which takes it back from the limit:
this *recovery* must fit in the range ``q_max - q_min`` and its reverse speed in ``dq_max``
(docs/jerk_bounds.md). The worst case is the apex at the start of a step braking at ``b``:
that step ends with velocity ``-b dt``; then the acceleration ramps up by ``s = dddq_max dt``
per step to a peak and back down to 0, the peak chosen so that the velocity ends at 0.

Everything is in *ramp units* (accelerations in ``s``, velocities in ``s dt``, positions in
``s dt^2``) and in closed form: the profile is three arithmetic runs (the ramp up, the peak
held, the ramp down), whose sums are polynomials in their lengths, so the check costs the
same for a ramp of three steps and of ``10^15`` (docs/jerk_bounds.md, Section 4).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from core.limits import JointLimits, check_time_step
from core.nominal.viability import satisfies_discretization_condition

#: Bound on the correcting moves of a rounded root (one or two suffice; more only where the
#: ramp is so long that consecutive step counts are no longer distinct floats).
_MOVES = 64


class Profile(NamedTuple):
    """A recovery profile in ramp units: ``-b + k`` for ``k = 0 .. up``, ``held`` times
    ``peak``, ``peak - k`` for ``k = 1 .. down``, then one step at 0."""

    b: float
    up: float
    held: float
    peak: float
    down: float


def _ramp_up_steps(peak: float, b: float) -> float:
    """``up``: the ramp ``-b, -b + 1, ...`` goes on while the next value is below ``peak``."""
    return max(math.ceil(peak + b) - 1.0, 0.0)


def _ramp_down_steps(peak: float) -> float:
    """``down``: the positive values of ``peak - 1, peak - 2, ...``."""
    return max(math.ceil(peak) - 1.0, 0.0)


def _final_velocity(p: Profile) -> float:
    """The sum of the profile's accelerations."""
    rise = (p.up + 1.0) * (0.5 * p.up - p.b)
    return rise + p.held * p.peak + p.down * p.peak - 0.5 * p.down * (p.down + 1.0)


def _profile(peak: float, held: float, b: float) -> Profile:
    return Profile(b, _ramp_up_steps(peak, b), held, peak, _ramp_down_steps(peak))


def _run_sums(first: float, slope: float, length: float, start: float) -> tuple[float, float]:
    """``(sum a_i, sum i a_i)`` of the run ``a_i = first + slope (i - start)``,
    ``i = start .. start + length - 1``."""
    t1 = 0.5 * length * (length - 1.0)
    t2 = t1 * (2.0 * length - 1.0) / 3.0
    total = length * first + slope * t1
    return total, start * total + first * t1 + slope * t2


def _displacement_and_speed(p: Profile) -> tuple[float, float]:
    """``(-x, -min v)`` of the profile: how far it carries the joint back from the limit,
    and its largest reverse speed (reached where the accelerations turn non-negative).

    Held over step ``i``, ``a_i`` moves the joint by ``v_i + a_i / 2`` with ``v_i`` the sum of
    the earlier ones, so over ``N`` steps ``x = (N - 1/2) sum a_i - sum i a_i``.
    """
    runs = [(-p.b, 1.0, p.up + 1.0), (p.peak, 0.0, p.held), (p.peak - 1.0, -1.0, p.down)]
    start = total = weighted = 0.0
    for first, slope, length in runs:
        run_total, run_weighted = _run_sums(first, slope, length, start)
        total, weighted = total + run_total, weighted + run_weighted
        start += length
    steps = start + 1.0  # the last step, at 0
    x = (steps - 0.5) * total - weighted
    negative = min(p.up + 1.0, math.ceil(p.b))
    lowest = negative * (0.5 * (negative - 1.0) - p.b)
    return -x, -lowest


def _held_steps(accelerate: float, b: float, rest: float) -> float:
    """The fewest steps at the peak ``accelerate`` after which the velocity is at least
    ``rest`` (0 to rounding, see :func:`recovery`)."""
    short = _final_velocity(_profile(accelerate, 0.0, b))
    held = max(math.ceil((rest - short) / accelerate), 0.0)
    for _ in range(_MOVES):
        if held > 0.0 and _final_velocity(_profile(accelerate, held - 1.0, b)) >= rest:
            held -= 1.0
        elif _final_velocity(_profile(accelerate, held, b)) < rest:
            held += 1.0
        else:
            break
    return held


def _lowest_peak(accelerate: float, held: float, b: float, rest: float) -> Profile:
    """The profile of the smallest peak in ``(0, accelerate]`` whose velocity ends at least
    at ``rest``.

    The final velocity is non-decreasing in the peak: linear between the peaks where a run
    changes length, continuous where the ramp down gains a step (at an integer peak) and
    jumping up where the ramp up gains one (at ``peak = k - b``: the new step is the peak).
    The ramp length ``up = k`` comes first, the smallest whose last peak ``k + 1 - b`` ends
    at a non-negative velocity (near the root of the quadratic the runs' sums approach);
    then, within it, the peak: the left end if the jump already reaches 0, else the root of
    the linear piece that crosses it. Where the root is a jump, the profile is the one just
    above it (the new step included).
    """

    def ends_on_or_above(k: float) -> bool:
        peak = min(k + 1.0 - b, accelerate)
        return _final_velocity(Profile(b, k, held, peak, _ramp_down_steps(peak))) >= rest

    lowest_k = math.floor(b)  # the ramp length of the smallest peaks
    root = 0.5 * (1.0 - held + math.sqrt((held - 1.0) ** 2 + 2.0 * b * (b + 1.0)))
    k = min(max(math.floor(root + b) - 1.0, lowest_k), _ramp_up_steps(accelerate, b))
    for _ in range(_MOVES):
        if k > lowest_k and ends_on_or_above(k - 1.0):
            k -= 1.0
        elif not ends_on_or_above(k):
            k += 1.0
        else:
            break
    left, right = max(k - b, 0.0), min(k + 1.0 - b, accelerate)
    first = math.floor(left)  # the ramp down just above ``left``
    if _final_velocity(Profile(b, k, held, left, first)) >= rest:
        return Profile(b, k, held, left, first)  # just above the jump: the new step in
    for down in (first, first + 1.0):
        # On this piece the final velocity is c + (held + down) peak.
        c = _final_velocity(Profile(b, k, held, 0.0, down))
        top = min(down + 1.0, right)
        if c + (held + down) * top >= rest:
            peak = max((rest - c) / (held + down), left)
            return Profile(b, k, held, min(peak, top), down)
    return Profile(b, k, held, right, _ramp_down_steps(right))


def recovery(brake: float, accelerate: float, step: float, dt: float) -> tuple[float, float]:
    """``(displacement, reverse speed)`` of the recovery from an apex braking at ``brake``.

    The peak acceleration is the smallest (at most ``accelerate``, held as long as needed)
    with which the velocity returns to zero (:func:`_lowest_peak`), in closed form. The
    decisions are those of exact arithmetic: a profile whose final velocity is zero to
    rounding (``|v| <= tol``, a *tie*, e.g. 12 steps at the peak with ``9 / 0.6`` and
    ``4 / 0.6`` steps of ramp) has come to rest.
    """
    b, top = brake / step, accelerate / step
    rest = -1e-12 * (1.0 + (b + top) ** 2)
    held = _held_steps(top, b, rest)
    displacement, speed = _displacement_and_speed(_lowest_peak(top, held, b, rest))
    return displacement * step * dt * dt, speed * step * dt


def satisfies_jerk_discretization_condition(
    limits: JointLimits, dt: float
) -> npt.NDArray[np.bool_]:
    """Per joint: the recovery of :func:`recovery` fits both ways, and (11) holds.

    ``q_max - q_min`` at least the displacement and ``dq_max`` at least the reverse speed of
    the recovery from either limit. Joints without a jerk limit, or whose jerk step covers
    the acceleration range (greedy braking is Algorithm 3's), check condition (11) only.
    O(1) per joint.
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
