"""One joint: its state mirrored onto both limits, and the two sides combined.

The limits of a joint arrive as one column of the table built by :func:`limit_table`.
"""

from __future__ import annotations

import numpy as np

from .baselines import braking_distance_bound, naive_bound
from .jit import kernel
from .sides import interval_from_sides, side_bound, side_bounds, tightest

#: Rows of the limit table.
Q_MIN, Q_MAX, DQ_MAX, DDQ_MAX, DDQ_MIN = range(5)

#: The bounds :func:`joint_bounds` computes.
ALGORITHM_3, NAIVE, BRAKING_DISTANCE = range(3)


def limit_table(limits) -> np.ndarray:
    """The limits of :class:`core.JointLimits` as one contiguous ``(5, n)`` float64 array."""
    rows = [limits.q_min, limits.q_max, limits.dq_max, limits.ddq_max, limits.ddq_min]
    return np.ascontiguousarray(np.stack(rows), dtype=np.float64)


@kernel
def toward_upper(q, dq, q_max, ddq_max, ddq_min):
    """The state seen from ``q_max``: ``(q_max - q, dq, -ddq_min, ddq_max)``."""
    return q_max - q, dq, -ddq_min, ddq_max


@kernel
def toward_lower(q, dq, q_min, ddq_max, ddq_min):
    """The mirrored state seen from ``q_min``: ``(q - q_min, -dq, ddq_max, -ddq_min)``.

    Both return ``(d, v, brake, acc)``, the arguments of :mod:`core.kernel.sides`.
    """
    return q - q_min, -dq, ddq_max, -ddq_min


@kernel
def joint_bounds(method, q, dq, limits, j, dt):
    """``(lb, ub, repaired)`` of joint ``j`` by ``method``.

    ``ALGORITHM_3``: Algorithm 3 with the empty-interval policy. ``NAIVE`` (eq. (2)) and
    ``BRAKING_DISTANCE``: the heuristics, unrepaired (``repaired`` is always false).
    """
    dq_max, ddq_max, ddq_min = limits[DQ_MAX, j], limits[DDQ_MAX, j], limits[DDQ_MIN, j]
    d_up, v_up, brake_up, acc_up = toward_upper(q, dq, limits[Q_MAX, j], ddq_max, ddq_min)
    d_lo, v_lo, brake_lo, acc_lo = toward_lower(q, dq, limits[Q_MIN, j], ddq_max, ddq_min)
    if method == NAIVE:
        upper = naive_bound(d_up, v_up, acc_up, dt, dq_max)
        lower = naive_bound(d_lo, v_lo, acc_lo, dt, dq_max)
        return -lower, upper, False
    if method == BRAKING_DISTANCE:
        upper = braking_distance_bound(d_up, v_up, brake_up, acc_up, dt, dq_max)
        lower = braking_distance_bound(d_lo, v_lo, brake_lo, acc_lo, dt, dq_max)
        return -lower, upper, False
    upper = side_bound(d_up, v_up, brake_up, acc_up, dt, dq_max)
    lower = side_bound(d_lo, v_lo, brake_lo, acc_lo, dt, dq_max)
    return interval_from_sides(lower, upper, ddq_min, ddq_max)


@kernel
def joint_terms(q, dq, limits, j, dt, lower, upper, i):
    """Algorithm 3 for joint ``j`` with its per-constraint bounds.

    Writes the position, velocity, viability and acceleration bounds (the order of
    :class:`core.Constraint`) into ``lower[:, i]`` and ``upper[:, i]`` and returns
    ``(lb, ub, repaired)``.
    """
    dq_max, ddq_max, ddq_min = limits[DQ_MAX, j], limits[DDQ_MAX, j], limits[DDQ_MIN, j]
    d_up, v_up, brake_up, acc_up = toward_upper(q, dq, limits[Q_MAX, j], ddq_max, ddq_min)
    d_lo, v_lo, brake_lo, acc_lo = toward_lower(q, dq, limits[Q_MIN, j], ddq_max, ddq_min)
    up = side_bounds(d_up, v_up, brake_up, dt, dq_max)
    lo = side_bounds(d_lo, v_lo, brake_lo, dt, dq_max)
    for c in range(3):
        upper[c, i] = up[c]
        lower[c, i] = -lo[c]
    upper[3, i] = acc_up
    lower[3, i] = -acc_lo
    return interval_from_sides(
        tightest(lo[0], lo[1], lo[2], acc_lo),
        tightest(up[0], up[1], up[2], acc_up),
        ddq_min,
        ddq_max,
    )
