"""The robust bounds in the compiled kernel: each side of (12) at its worst corner.

For the side of one limit, in the frame of :mod:`core.kernel` (``d`` the distance to the
limit, ``v`` the velocity toward it), the worst measured state is ``(d - eq, v + edq)``, the
worst error ``+E`` adds to the command, and braking away from the limit is reduced by ``E``
(see :mod:`core.robust`). Each robust one-side bound is therefore the nominal one of
:mod:`core.kernel.sides` at the shifted state and braking, minus ``E``; the acceleration
limit of the command is unchanged. The joint's limits and errors arrive as one column of
the table of :func:`robust_table`. Imported (with numba) on first use.
"""

from __future__ import annotations

import math

import numpy as np

from .kernel.jit import MASK, STATES, TABLE, entry, kernel
from .kernel.joints import (
    DDQ_MAX,
    DDQ_MIN,
    DQ_MAX,
    Q_MAX,
    Q_MIN,
    limit_table,
    toward_lower,
    toward_upper,
)
from .kernel.sides import interval_from_sides, side_bounds, tightest

#: Rows of the robust table after those of the limit table: ``E``, ``eq`` and ``edq``.
ACC_ERROR, Q_ERROR, DQ_ERROR = 5, 6, 7


def robust_table(limits, acc_error, q_error, dq_error) -> np.ndarray:
    """The limit table of :mod:`core.kernel.joints` with the three error rows, ``(8, n)``.

    A zero velocity error is stored as ``-0.0``: adding it is the exact identity (adding
    ``+0.0`` would turn a velocity of ``-0.0`` into ``+0.0``), so zero errors reproduce
    Algorithm 3 bit for bit.
    """
    dq_error = np.where(dq_error > 0.0, dq_error, -0.0)
    rows = [limit_table(limits), np.stack([acc_error, q_error, dq_error])]
    return np.ascontiguousarray(np.concatenate(rows), dtype=np.float64)


@kernel
def robust_side_bounds(d, v, brake, dt, dq_max, acc_error, q_error, dq_error):
    """One side's robust ``(position, velocity, viability)`` bounds on the command.

    Algorithm 1, eq. (23) and Algorithm 2 at the worst corner ``(d - eq, v + edq)``, with the
    braking ``brake - E``, each minus ``E``.
    """
    position, velocity, viability = side_bounds(
        d - q_error, v + dq_error, brake - acc_error, dt, dq_max
    )
    return position - acc_error, velocity - acc_error, viability - acc_error


@kernel
def robust_joint_sides(q, dq, table, j, dt):
    """Joint ``j``'s robust bounds of both sides: ``(upper terms, lower terms, acc_up, acc_lo)``.

    The terms are the ``(position, velocity, viability)`` bounds of each side, in its own frame.
    """
    dq_max, ddq_max, ddq_min = table[DQ_MAX, j], table[DDQ_MAX, j], table[DDQ_MIN, j]
    acc_error, q_error, dq_error = table[ACC_ERROR, j], table[Q_ERROR, j], table[DQ_ERROR, j]
    d_up, v_up, brake_up, acc_up = toward_upper(q, dq, table[Q_MAX, j], ddq_max, ddq_min)
    d_lo, v_lo, brake_lo, acc_lo = toward_lower(q, dq, table[Q_MIN, j], ddq_max, ddq_min)
    up = robust_side_bounds(d_up, v_up, brake_up, dt, dq_max, acc_error, q_error, dq_error)
    lo = robust_side_bounds(d_lo, v_lo, brake_lo, dt, dq_max, acc_error, q_error, dq_error)
    return up, lo, acc_up, acc_lo


@entry(f"int64({STATES}, {STATES}, {TABLE}, float64, {STATES}, {STATES})")
def fill_robust_bounds(q, dq, table, dt, lb, ub):
    """Robust ``lb``, ``ub`` of every joint-state, with the empty-interval policy.

    Returns the flat index of the first non-finite state, or ``-1``.
    """
    n = table.shape[1]
    for s in range(q.size // n):
        for j in range(n):
            i = s * n + j
            if not (math.isfinite(q[i]) and math.isfinite(dq[i])):
                return i
            up, lo, acc_up, acc_lo = robust_joint_sides(q[i], dq[i], table, j, dt)
            lb[i], ub[i], _ = interval_from_sides(
                tightest(lo[0], lo[1], lo[2], acc_lo),
                tightest(up[0], up[1], up[2], acc_up),
                table[DDQ_MIN, j],
                table[DDQ_MAX, j],
            )
    return -1


@entry(
    f"int64({STATES}, {STATES}, {TABLE}, float64, {STATES}, {STATES}, {TABLE}, {TABLE}, "
    f"{MASK}, {MASK})"
)
def fill_robust_terms(q, dq, table, dt, lb, ub, lower, upper, repaired, conflict):
    """:func:`fill_robust_bounds` with the per-constraint bounds, repairs and conflicts.

    ``lower`` and ``upper`` are ``(4, size)``, in the order of :class:`core.Constraint`; a
    conflict is a repair where both sides bind (``lb > ddq_min`` and ``ub < ddq_max``).
    """
    n = table.shape[1]
    for s in range(q.size // n):
        for j in range(n):
            i = s * n + j
            if not (math.isfinite(q[i]) and math.isfinite(dq[i])):
                return i
            ddq_min, ddq_max = table[DDQ_MIN, j], table[DDQ_MAX, j]
            up, lo, acc_up, acc_lo = robust_joint_sides(q[i], dq[i], table, j, dt)
            for c in range(3):
                upper[c, i] = up[c]
                lower[c, i] = -lo[c]
            upper[3, i] = acc_up
            lower[3, i] = -acc_lo
            low = tightest(lo[0], lo[1], lo[2], acc_lo)
            high = tightest(up[0], up[1], up[2], acc_up)
            conflict[i] = not (-low <= high) and -low > ddq_min and high < ddq_max
            lb[i], ub[i], repaired[i] = interval_from_sides(low, high, ddq_min, ddq_max)
    return -1
