"""One joint of the jerk-limited bounds: both sides, the interval, the loops over a range of
states (the entry points are :mod:`core.jerk.kernel.batch`).

The limits of joint ``j`` are column ``j`` of :func:`core.jerk.table.jerk_kernel_table`: the
table of Algorithm 3 (:mod:`core.units`) with the jerk step ``s = dddq_max dt`` and the
acceleration factor appended. A side is evaluated in kernel units; the ramp computations of
:mod:`core.jerk.kernel.sides` are in ramp units (``s``, ``s dt``, ``s dt^2``), converted here.
Where ``s >= ddq_max - ddq_min`` (``inf`` included) greedy braking reaches the acceleration
limit in one step, the constraints are Algorithm 3's own functions and, with ``s = inf``, the
bounds are Algorithm 3's, bit for bit.

Three methods (:mod:`core.kernel.layout`): ``JERK_LIMITED``, the exact bounds,
``JERK_SETTLE``, the settling bounds (:mod:`core.jerk.kernel.settle`), whose peak-position
row also holds the settling bound (with a one-step ramp, the nominal one of
:func:`core.kernel.sides.settling_bound`, so that with ``s = inf`` they are
``acc_bounds(..., settle=True)``'s bit for bit), and ``JERK_ENVELOPE``, the exact bounds
with a velocity envelope, whose bounds (:mod:`core.jerk.kernel.envelope`) join the
peak-velocity rows before the interval is formed.
"""

from __future__ import annotations

import math

from core.jerk.kernel.envelope import envelope_sides
from core.jerk.kernel.settle import settling_ramp_bound
from core.jerk.kernel.sides import peak_position_bound, peak_velocity_bound
from core.jerk.table import JERK_STEP, TO_ACCELERATION
from core.kernel.jit import kernel, shared
from core.kernel.joints import clamp, toward_lower, toward_upper
from core.kernel.layout import DONE, JERK_ENVELOPE, JERK_SETTLE
from core.kernel.sides import (
    ROUNDING,
    at_rest_on_limit,
    interval_position_bound,
    position_bound,
    resolve_rounded_intervals,
    settling_bound,
    tightest,
    velocity_bound,
    viability_bound,
)
from core.units import DQ_MAX, DT, FROM_ACCELERATION

#: Ramp-unit velocities are clamped to this (see :func:`ramp_side`).
RAMP_VELOCITY_BOUND = 2.0**100
#: Ramp-unit distances of the settling bound are clamped to this: beyond it every clamped
#: state's stop fits (its displacement is below ``2^300``), so the whole window settles.
RAMP_DISTANCE_BOUND = 2.0**400


@shared
def ramp_side(d, v, peak_v, a_prev, brake, acc, dt, dq_max, s, settle):
    """``(peak velocity, peak position)`` bounds of one side for ``s < acc + brake``.

    Converts to ramp units and back. For the peak position the velocity is clamped to
    ``[-(A + 1)(A + 2) / 2 - 2, dq_max + b + 2]`` (ramp units, ``A = acc / s``, ``b = brake / s``):
    below it no command of the window gives a positive velocity, above it no command
    meets the velocity limit (the velocity bound then rules); the distance is clamped to
    the largest apex any clamped state reaches, beyond which the whole window is admissible.
    The peak position of greedy braking is that of velocity ``peak_v`` (``v`` but at rest on
    the limit, see :func:`jerk_side`). With ``settle`` it is also limited by the settling bound
    (:func:`core.jerk.kernel.settle.settling_ramp_bound`, the distance clamped to
    :data:`RAMP_DISTANCE_BOUND`), with a slack of ``ROUNDING`` in position for the window's
    lowest command: on the boundary stop while it brakes the interval is that one point,
    which the rounding of the last step must not empty.
    """
    hs = dt * s
    v_r = v / hs
    dq_r = dq_max / hs
    b_r = brake / s
    acc_r = acc / s
    velocity = peak_velocity_bound(min(dq_r - v_r, RAMP_VELOCITY_BOUND)) * s
    low_v = -0.5 * (acc_r + 1.0) * (acc_r + 2.0) - 2.0
    high_v = dq_r + b_r + 2.0
    top_v = high_v + (acc_r + 1.0) * (0.5 * acc_r + 1.0)
    far = top_v * (acc_r + b_r + 3.0 + top_v / b_r)
    v_c = min(max(v_r, low_v), high_v)
    peak_v_c = min(max(peak_v / hs, low_v), high_v)
    d_c = min(d / (dt * hs), far)
    a_r = a_prev / s
    lo = max(a_r - 1.0, -b_r)
    hi = max(min(a_r + 1.0, acc_r), lo)
    slack = ROUNDING / (dt * hs)
    peak = peak_position_bound(lo, hi, peak_v_c, d_c, b_r, slack) * s
    if settle:
        d_s = min(d / (dt * hs), RAMP_DISTANCE_BOUND)
        peak = min(peak, settling_ramp_bound(lo, hi, v_c, d_s, b_r, slack) * s)
    return velocity, peak


@kernel
def jerk_side(d, v, a_prev, brake, acc, dt, dq_max, s, settle):
    """One side's upper bounds ``(window, position, peak velocity, peak position)``.

    ``window = a_prev + s``; ``position`` is Algorithm 1 (step 0), admitting the window's
    strongest braking where it overshoots by rounding only. With a ramp longer than
    one step the peaks are those of greedy braking (:func:`ramp_side`); otherwise greedy
    braking is ``a``, then ``-brake``: the peak velocity is eq. (23) and the peak position
    Algorithm 2, or with ``settle`` the settling bound.

    Algorithm 1 takes the allowances for rounding of
    :func:`core.kernel.sides.interval_position_bound`, as Algorithm 3's interval does; a joint
    at rest on its limit to rounding also has its outward velocity counted as 0 for greedy
    braking's peak position.
    """
    window = a_prev + s
    strongest = max(a_prev - s, -brake)
    position = interval_position_bound(position_bound(d, v, dt), d, v, dt, strongest)
    position_v = min(v, 0.0) if at_rest_on_limit(d, v, dt) else v
    if s >= acc + brake:
        velocity = velocity_bound(v, dq_max, dt)
        if settle:
            return window, position, velocity, settling_bound(d, v, brake, dt)
        return window, position, velocity, viability_bound(d, v, brake, dt)
    velocity, peak = ramp_side(d, v, position_v, a_prev, brake, acc, dt, dq_max, s, settle)
    return window, position, velocity, peak


@kernel
def jerk_joint_sides(method, q, dq, ddq_prev, table, j):
    """Both sides of joint ``j`` by ``method``, in kernel units: ``(up, lo, acc_up, acc_lo,
    a_prev)``.

    The lower side is the mirror: ``q -> -q``, ``a_prev -> -a_prev``, the limits swapped.
    ``JERK_ENVELOPE`` joins the envelope's bounds to the peak-velocity bounds
    (:func:`core.jerk.kernel.envelope.envelope_sides`).
    """
    settle = method == JERK_SETTLE
    dt, dq_max, s = table[DT, j], table[DQ_MAX, j], table[JERK_STEP, j]
    a_prev = clamp(ddq_prev * table[TO_ACCELERATION, j])
    d_up, v_up, brake_up, acc_up = toward_upper(q, dq, table, j)
    d_lo, v_lo, brake_lo, acc_lo = toward_lower(q, dq, table, j)
    up = jerk_side(d_up, v_up, a_prev, brake_up, acc_up, dt, dq_max, s, settle)
    lo = jerk_side(d_lo, v_lo, -a_prev, brake_lo, acc_lo, dt, dq_max, s, settle)
    if method == JERK_ENVELOPE:
        up, lo = envelope_sides(
            q, v_up, v_lo, up, lo, acc_up, acc_lo, brake_up, brake_lo, dt, s, table, j
        )
    return up, lo, acc_up, acc_lo, a_prev


@kernel
def jerk_interval(up, lo, acc_up, acc_lo, a_prev):
    """``(lb, ub, repaired, conflict)`` in kernel units: the tightest bounds, then the
    empty-interval policy.

    An empty interval becomes the point ``(clip(lb) + clip(ub)) / 2``, ``clip`` the projection
    onto the jerk window within the acceleration limits (with ``s = inf``: Algorithm 3's
    policy). A window outside the acceleration limits (``ddq_prev`` beyond a limit by more
    than ``s``) is replaced by that limit. A conflict is a repair of a non-empty window where
    both sides bind (each kinematic bound strictly inside the window), as in
    :func:`core.kernel.joints.joint_terms`.
    """
    w_hi = min(acc_up, up[0])
    w_lo = -min(acc_lo, lo[0])
    upper = tightest(up[1], up[2], up[3], w_hi)
    lower = tightest(lo[1], lo[2], lo[3], -w_lo)
    conflict = not (-lower <= upper) and w_lo < -lower and upper < w_hi and w_lo <= w_hi
    if w_lo > w_hi:
        w_lo = w_hi = acc_up if a_prev > acc_up else -acc_lo
    lb, ub, repaired = resolve_rounded_intervals(-lower, upper, w_lo, w_hi)
    return lb, ub, repaired, conflict


@kernel
def jerk_joint_bounds(method, q, dq, ddq_prev, table, j):
    """``(lb, ub, repaired)`` of joint ``j`` by ``method`` in the caller's units."""
    up, lo, acc_up, acc_lo, a_prev = jerk_joint_sides(method, q, dq, ddq_prev, table, j)
    lb, ub, repaired, _ = jerk_interval(up, lo, acc_up, acc_lo, a_prev)
    unit = table[FROM_ACCELERATION, j]
    return lb * unit, ub * unit, repaired


@kernel
def jerk_joint_terms(method, q, dq, ddq_prev, table, j, lower, upper, i):
    """``(lb, ub, repaired, conflict)`` of joint ``j``, writing the per-constraint bounds into
    column ``i``.

    Rows in the order of :class:`core.jerk.bounds.JerkConstraint`: window, acceleration, position,
    peak velocity, peak position.
    """
    up, lo, acc_up, acc_lo, a_prev = jerk_joint_sides(method, q, dq, ddq_prev, table, j)
    lb, ub, repaired, conflict = jerk_interval(up, lo, acc_up, acc_lo, a_prev)
    unit = table[FROM_ACCELERATION, j]
    upper[0, i] = up[0] * unit
    lower[0, i] = -lo[0] * unit
    upper[1, i] = acc_up * unit
    lower[1, i] = -acc_lo * unit
    for c in range(1, 4):
        upper[c + 1, i] = up[c] * unit
        lower[c + 1, i] = -lo[c] * unit
    return lb * unit, ub * unit, repaired, conflict


@kernel
def first_non_finite(q, dq, ddq, start, stop):
    """The first flat index in ``start .. stop - 1`` of a non-finite joint-state, or ``DONE``:
    every range checks all its states before it writes anything."""
    for i in range(start, stop):
        if not (math.isfinite(q[i]) and math.isfinite(dq[i]) and math.isfinite(ddq[i])):
            return i
    return DONE


@kernel
def jerk_bounds_range(method, q, dq, ddq, table, lb, ub, start, stop):
    """``lb``, ``ub`` of states ``start`` to ``stop``; the first non-finite index, or ``-1``."""
    n = table.shape[1]
    failure = first_non_finite(q, dq, ddq, start * n, stop * n)
    if failure != DONE:
        return failure
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            lb[i], ub[i], _ = jerk_joint_bounds(method, q[i], dq[i], ddq[i], table, j)
    return DONE


@kernel
def jerk_flagged_range(method, q, dq, ddq, table, lb, ub, repaired, start, stop):
    """:func:`jerk_bounds_range` with the repairs of the empty-interval policy."""
    n = table.shape[1]
    failure = first_non_finite(q, dq, ddq, start * n, stop * n)
    if failure != DONE:
        return failure
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            lb[i], ub[i], repaired[i] = jerk_joint_bounds(method, q[i], dq[i], ddq[i], table, j)
    return DONE


@kernel
def jerk_terms_range(
    method, q, dq, ddq, table, lb, ub, lower, upper, repaired, conflict, start, stop
):
    """:func:`jerk_bounds_range` with the per-constraint bounds, repairs and conflicts."""
    n = table.shape[1]
    failure = first_non_finite(q, dq, ddq, start * n, stop * n)
    if failure != DONE:
        return failure
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            lb[i], ub[i], repaired[i], conflict[i] = jerk_joint_terms(
                method, q[i], dq[i], ddq[i], table, j, lower, upper, i
            )
    return DONE
