"""One joint: its state in kernel units, mirrored onto both limits, the two sides combined.

The limits of joint ``j`` are column ``j`` of the table of :func:`core.units.kernel_table`,
in the kernel's units (the joint's range and ``dt`` rounded to powers of two). A state is
converted to them (exactly, by powers of two), the distance and velocity clamped to
``STATE_BOUND``, the sides evaluated, and the bounds converted back.
"""

from __future__ import annotations

import math

from core.kernel.baselines import braking_distance_bound, naive_bound
from core.kernel.jit import kernel
from core.kernel.layout import ACC_ERROR, BRAKING_DISTANCE, DQ_ERROR, NAIVE, Q_ERROR, ROBUST, SETTLE
from core.kernel.sides import (
    interval_from_sides,
    interval_position_bound,
    settling_side_bounds,
    side_bounds,
    tightest,
)
from core.robust.kernel import robust_side_bounds
from core.units import (
    DDQ_MAX,
    DDQ_MIN,
    DQ_MAX,
    DT,
    FROM_ACCELERATION,
    Q_MAX,
    Q_MIN,
    STATE_BOUND,
    TO_POSITION,
    TO_VELOCITY,
)


@kernel
def clamp(x):
    """``x`` limited to ``[-STATE_BOUND, STATE_BOUND]`` (infinities included)."""
    return min(max(x, -STATE_BOUND), STATE_BOUND)


@kernel
def to_kernel_units(x, factor):
    """``x * factor`` (a power of two), exact but for underflow, which keeps the sign.

    A tiny nonzero position offset or velocity that would round to zero in kernel units
    becomes the smallest float of its sign instead: which side of a limit a state is on,
    and which way it moves, survive the change of units.
    """
    y = x * factor
    if y == 0.0 and x != 0.0:
        return math.copysign(5e-324, x)
    return y


@kernel
def toward_upper(q, dq, table, j):
    """The state seen from ``q_max``: ``(d, v, brake, acc) = (q_max - q, dq, -ddq_min, ddq_max)``.

    ``q`` and ``dq`` in the caller's units, the result in kernel units.
    """
    d = table[Q_MAX, j] - to_kernel_units(q, table[TO_POSITION, j])
    v = to_kernel_units(dq, table[TO_VELOCITY, j])
    return clamp(d), clamp(v), -table[DDQ_MIN, j], table[DDQ_MAX, j]


@kernel
def toward_lower(q, dq, table, j):
    """The mirrored state seen from ``q_min``: ``(q - q_min, -dq, ddq_max, -ddq_min)``.

    Both return ``(d, v, brake, acc)``, the arguments of :mod:`core.kernel.sides`.
    """
    d = to_kernel_units(q, table[TO_POSITION, j]) - table[Q_MIN, j]
    v = -to_kernel_units(dq, table[TO_VELOCITY, j])
    return clamp(d), clamp(v), table[DDQ_MAX, j], -table[DDQ_MIN, j]


@kernel
def joint_sides(method, q, dq, table, j):
    """Both sides of joint ``j`` by ``method`` (``ALGORITHM_3``, ``SETTLE`` or ``ROBUST``), in
    kernel units.

    Returns ``(up, lo, acc_up, acc_lo)``: each side's ``(position, velocity, viability)``
    bounds (:func:`core.kernel.sides.side_bounds`, with the settling bound for ``SETTLE``
    (:func:`core.kernel.sides.settling_side_bounds`), or their robust form
    :func:`core.robust.kernel.robust_side_bounds` with the error rows of the table), its
    acceleration limit, and the position bound each side's interval takes: Algorithm 1's
    row with the allowances for rounding of :func:`core.kernel.sides.interval_position_bound`
    (the robust bounds take the row).
    Returns ``(up, lo, acc_up, acc_lo, position_up, position_lo)``.
    """
    dt, dq_max = table[DT, j], table[DQ_MAX, j]
    d_up, v_up, brake_up, acc_up = toward_upper(q, dq, table, j)
    d_lo, v_lo, brake_lo, acc_lo = toward_lower(q, dq, table, j)
    if method == ROBUST:
        acc_error, q_error, dq_error = table[ACC_ERROR, j], table[Q_ERROR, j], table[DQ_ERROR, j]
        up = robust_side_bounds(d_up, v_up, brake_up, dt, dq_max, acc_error, q_error, dq_error)
        lo = robust_side_bounds(d_lo, v_lo, brake_lo, dt, dq_max, acc_error, q_error, dq_error)
        return up, lo, acc_up, acc_lo, up[0], lo[0]
    if method == SETTLE:
        up = settling_side_bounds(d_up, v_up, brake_up, dt, dq_max)
        lo = settling_side_bounds(d_lo, v_lo, brake_lo, dt, dq_max)
    else:
        up = side_bounds(d_up, v_up, brake_up, dt, dq_max)
        lo = side_bounds(d_lo, v_lo, brake_lo, dt, dq_max)
    position_up = interval_position_bound(up[0], d_up, v_up, dt, -brake_up)
    position_lo = interval_position_bound(lo[0], d_lo, v_lo, dt, -brake_lo)
    return up, lo, acc_up, acc_lo, position_up, position_lo


@kernel
def joint_interval(method, q, dq, table, j):
    """``(lb, ub, repaired)`` of joint ``j`` by ``method``, in the caller's units.

    ``ALGORITHM_3``, ``SETTLE`` and ``ROBUST``: the tightest of each side's constraints and its
    acceleration limit, with the empty-interval policy (``repaired`` where it applied).
    ``NAIVE`` (eq. (2)) and ``BRAKING_DISTANCE``: the heuristics, unrepaired.
    """
    unit = table[FROM_ACCELERATION, j]
    if method in (NAIVE, BRAKING_DISTANCE):
        dt, dq_max = table[DT, j], table[DQ_MAX, j]
        d_up, v_up, brake_up, acc_up = toward_upper(q, dq, table, j)
        d_lo, v_lo, brake_lo, acc_lo = toward_lower(q, dq, table, j)
        if method == NAIVE:
            upper = naive_bound(d_up, v_up, acc_up, dt, dq_max)
            lower = naive_bound(d_lo, v_lo, acc_lo, dt, dq_max)
        else:
            upper = braking_distance_bound(d_up, v_up, brake_up, acc_up, dt, dq_max)
            lower = braking_distance_bound(d_lo, v_lo, brake_lo, acc_lo, dt, dq_max)
        return -lower * unit, upper * unit, False
    up, lo, acc_up, acc_lo, position_up, position_lo = joint_sides(method, q, dq, table, j)
    lb, ub, repaired = interval_from_sides(
        tightest(position_lo, lo[1], lo[2], acc_lo),
        tightest(position_up, up[1], up[2], acc_up),
        -acc_lo,
        acc_up,
    )
    return lb * unit, ub * unit, repaired


@kernel
def joint_bounds(method, q, dq, table, j):
    """``(lb, ub)`` of joint ``j`` by ``method`` (:func:`joint_interval` without the flag)."""
    lb, ub, _ = joint_interval(method, q, dq, table, j)
    return lb, ub


@kernel
def joint_terms(method, q, dq, table, j, lower, upper, i):
    """:func:`joint_bounds` (``ALGORITHM_3``, ``SETTLE`` or ``ROBUST``) with per-constraint bounds.

    Writes the position, velocity, viability and acceleration bounds (the order of
    :class:`core.Constraint`) into ``lower[:, i]`` and ``upper[:, i]`` and returns
    ``(lb, ub, repaired, conflict)``; a conflict is a repair where both sides bind (the
    lower bound above ``ddq_min`` and the upper one below ``ddq_max``).
    """
    up, lo, acc_up, acc_lo, position_up, position_lo = joint_sides(method, q, dq, table, j)
    low = -tightest(position_lo, lo[1], lo[2], acc_lo)
    high = tightest(position_up, up[1], up[2], acc_up)
    conflict = not (low <= high) and low > -acc_lo and high < acc_up
    lb, ub, repaired = interval_from_sides(-low, high, -acc_lo, acc_up)
    unit = table[FROM_ACCELERATION, j]
    for c in range(3):
        upper[c, i] = up[c] * unit
        lower[c, i] = -lo[c] * unit
    upper[3, i] = acc_up * unit
    lower[3, i] = -acc_lo * unit
    return lb * unit, ub * unit, repaired, conflict
