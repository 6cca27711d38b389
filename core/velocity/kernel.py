"""The compiled kernel of the velocity bounds (:mod:`core.velocity.bounds`): one side, one
joint, the loops over a range of states and the entry points.

A joint's limits are column ``j`` of :func:`core.units.kernel_table` (Algorithm 3's table):
the state is converted to kernel units and mirrored onto each limit by
:func:`core.kernel.joints.toward_upper` and :func:`~core.kernel.joints.toward_lower`, which
give ``(d, v, brake, acc)`` (distance to the limit, the previous command toward it, the
largest decrease and increase of the command per unit time). In these units the distance and
velocity are clamped to ``STATE_BOUND = 2^510`` and ``h = brake dt >= 2^-501``, so
``R / h <= 2^1013``: eq. (V4)'s square root and the lines (V3) neither overflow nor give NaN
for any finite state. Velocities are in ``P / T`` and converted back by the inverse of the
table's ``TO_VELOCITY`` row (a power of two: exact).

The entry points follow :class:`core.calculator.KernelEntries` with the state ``(q, dq_prev)``
and the signatures of :mod:`core.kernel.batch`; ``method`` is ``VELOCITY``
(:mod:`core.kernel.layout`), the model's one method. Batches run on one thread.
"""

from __future__ import annotations

import math

import numpy as np

from core.kernel.batch import FLAGGED
from core.kernel.jit import BOUNDS, TERMS, entry, kernel
from core.kernel.joints import toward_lower, toward_upper
from core.kernel.layout import DONE, NOT_ONE_STATE, OVERLAP
from core.kernel.outputs import overlap
from core.kernel.ranges import first_non_finite
from core.kernel.sides import resolve_rounded_intervals, tightest
from core.units import DQ_MAX, DT, TO_VELOCITY


@kernel
def braking_ramp_bound(r, h):
    """Eq. (V3)-(V4): ``S^-1(r) = min_j (r / (j + 1) + h j / 2)``, the largest first command
    whose braking ramp (the command falling by ``h`` per step to 0) moves at most ``r dt``.

    ``j* = floor((sqrt(1 + 8 r / h) - 1) / 2)`` (eq. (V4), one square root); the lines at
    ``j* - 1``, ``j*``, ``j* + 1`` (those ``>= 1``) and ``L_0(r) = r`` are evaluated and the
    smallest taken: every line bounds ``S^-1`` from above, so a ``j*`` off by one through
    rounding costs nothing. For ``r <= 0`` the minimum is ``L_0(r) = r``, the one-step box.
    """
    x = max(r, 0.0) / h
    star = np.floor(0.5 * (math.sqrt(1.0 + 8.0 * x) - 1.0))
    first = max(star - 1.0, 1.0)
    best = r
    for k in range(3):
        j = first + k
        best = min(best, r / (j + 1.0) + 0.5 * h * j)
    return best


@kernel
def velocity_side(d, v, brake, acc, dt, dq_max):
    """One side's upper bounds on the command toward the limit, eq. (V6):
    ``(position, velocity, viability, window)`` = ``(R, V, S^-1(R), v_prev + h_u)`` with
    ``R = d / dt``, ``h_d = brake dt`` and ``h_u = acc dt``."""
    r = d / dt
    return r, dq_max, braking_ramp_bound(r, brake * dt), v + acc * dt


@kernel
def velocity_joint_sides(q, dq_prev, table, j):
    """Both sides of joint ``j`` in kernel units, the lower one mirrored (``q -> -q``,
    ``v_prev -> -v_prev``, the limits and the command changes swapped)."""
    dt, dq_max = table[DT, j], table[DQ_MAX, j]
    d_up, v_up, brake_up, acc_up = toward_upper(q, dq_prev, table, j)
    d_lo, v_lo, brake_lo, acc_lo = toward_lower(q, dq_prev, table, j)
    up = velocity_side(d_up, v_up, brake_up, acc_up, dt, dq_max)
    lo = velocity_side(d_lo, v_lo, brake_lo, acc_lo, dt, dq_max)
    return up, lo


@kernel
def velocity_interval(up, lo):
    """``(lb, ub, repaired, conflict)`` in kernel units: the intersection of eq. (V6), then the
    empty-interval policy.

    An empty interval becomes the point ``(clip(lb) + clip(ub)) / 2``, ``clip`` the projection
    onto the command-change window ``[v_prev - h_d, v_prev + h_u]`` (the ``ACCELERATION`` row,
    never empty): the command change always holds, and where one side binds the point is full
    braking ``v_prev - h_d`` (or ``v_prev + h_u``). Ends crossing by at most ``CROSSING``
    (:mod:`core.kernel.sides`: a few hundred ulps of the terms) are a one-point interval split
    by rounding, not flagged. A conflict is a repair where both sides bind inside the window.
    """
    w_hi, w_lo = up[3], -lo[3]
    upper = tightest(up[0], up[1], up[2], w_hi)
    lower = -tightest(lo[0], lo[1], lo[2], lo[3])
    conflict = not (lower <= upper) and w_lo < lower and upper < w_hi
    lb, ub, repaired = resolve_rounded_intervals(lower, upper, w_lo, w_hi)
    return lb, ub, repaired, conflict


@kernel
def velocity_joint_bounds(q, dq_prev, table, j):
    """``(lb, ub, repaired)`` of joint ``j`` in the caller's units."""
    up, lo = velocity_joint_sides(q, dq_prev, table, j)
    lb, ub, repaired, _ = velocity_interval(up, lo)
    unit = 1.0 / table[TO_VELOCITY, j]
    return lb * unit, ub * unit, repaired


@kernel
def velocity_joint_terms(q, dq_prev, table, j, lower, upper, i):
    """``(lb, ub, repaired, conflict)`` of joint ``j``, writing the per-constraint bounds into
    column ``i``, rows in the order of :class:`core.Constraint`: the one-step position box,
    the velocity limit, the braking ramp, the command-change window."""
    up, lo = velocity_joint_sides(q, dq_prev, table, j)
    lb, ub, repaired, conflict = velocity_interval(up, lo)
    unit = 1.0 / table[TO_VELOCITY, j]
    for c in range(4):
        upper[c, i] = up[c] * unit
        lower[c, i] = -lo[c] * unit
    return lb * unit, ub * unit, repaired, conflict


@kernel
def velocity_bounds_range(q, dq_prev, table, lb, ub, start, stop):
    """``lb``, ``ub`` of states ``start`` to ``stop``; the first non-finite index, or ``DONE``."""
    n = table.shape[1]
    failure = first_non_finite(q, dq_prev, start * n, stop * n)
    if failure != DONE:
        return failure
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            lb[i], ub[i], _ = velocity_joint_bounds(q[i], dq_prev[i], table, j)
    return DONE


@kernel
def velocity_flagged_range(q, dq_prev, table, lb, ub, repaired, start, stop):
    """:func:`velocity_bounds_range` with the repairs of the empty-interval policy."""
    n = table.shape[1]
    failure = first_non_finite(q, dq_prev, start * n, stop * n)
    if failure != DONE:
        return failure
    for s in range(start, stop):
        for j in range(n):
            i = s * n + j
            lb[i], ub[i], repaired[i] = velocity_joint_bounds(q[i], dq_prev[i], table, j)
    return DONE


@entry(BOUNDS)
def fill_velocity_state(method, q, dq_prev, table, lb, ub):
    """One state, the controller's call: :func:`velocity_bounds_range` after the checks of
    :mod:`core.kernel.outputs` (those of :func:`core.kernel.batch.fill_state`)."""
    n = table.shape[1]
    if q.size != n or dq_prev.size != n or lb.size != n or ub.size != n:
        return NOT_ONE_STATE
    if overlap(lb, ub) or overlap(lb, q) or overlap(ub, q):
        return OVERLAP
    if overlap(lb, dq_prev) or overlap(ub, dq_prev):
        return OVERLAP
    return velocity_bounds_range(q, dq_prev, table, lb, ub, 0, 1)


@entry(FLAGGED)
def fill_velocity_flagged_state(method, q, dq_prev, table, lb, ub, repaired):
    """:func:`fill_velocity_state` that also writes the repairs, ``repaired`` checked likewise."""
    n = table.shape[1]
    if q.size != n or dq_prev.size != n or lb.size != n or ub.size != n or repaired.size != n:
        return NOT_ONE_STATE
    if overlap(lb, ub) or overlap(lb, q) or overlap(ub, q):
        return OVERLAP
    if overlap(lb, dq_prev) or overlap(ub, dq_prev):
        return OVERLAP
    if overlap(repaired, lb) or overlap(repaired, ub) or overlap(repaired, q):
        return OVERLAP
    if overlap(repaired, dq_prev):
        return OVERLAP
    return velocity_flagged_range(q, dq_prev, table, lb, ub, repaired, 0, 1)


@entry(BOUNDS)
def fill_velocity_bounds(method, q, dq_prev, table, lb, ub):
    """:func:`velocity_bounds_range` over every state."""
    return velocity_bounds_range(q, dq_prev, table, lb, ub, 0, q.size // table.shape[1])


@entry(TERMS)
def fill_velocity_terms(method, q, dq_prev, table, lb, ub, lower, upper, repaired, conflict):
    """Every state with the per-constraint bounds ``(4, m n)``, the repairs and the conflicts."""
    n = table.shape[1]
    failure = first_non_finite(q, dq_prev, 0, q.size)
    if failure != DONE:
        return failure
    for i in range(q.size):
        lb[i], ub[i], repaired[i], conflict[i] = velocity_joint_terms(
            q[i], dq_prev[i], table, i % n, lower, upper, i
        )
    return DONE
