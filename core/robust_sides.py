"""The robust bounds in the compiled kernel: each side of (12) at its worst corner.

For the side of one limit, in the frame of :mod:`core.kernel` (``d`` the distance to the
limit, ``v`` the velocity toward it), the worst measured state is ``(d - eq, v + edq)``, the
worst error ``+E`` adds to the command, and braking away from the limit is reduced by ``E``
(see :mod:`core.robust`). Each robust one-side bound is therefore the nominal one of
:mod:`core.kernel.sides` at the shifted state and braking, minus ``E``; the acceleration
limit of the command is unchanged. Everything is evaluated in the kernel's units
(:mod:`core.units`), with the errors converted to them in :func:`robust_table`, so the
robust bounds inherit the kernel's domain guarantees. Imported (with numba) on first use.
"""

from __future__ import annotations

import math

import numpy as np

from .kernel.jit import MASK, STATES, TABLE, entry, kernel
from .kernel.joints import toward_lower, toward_upper
from .kernel.sides import interval_from_sides, side_bounds, tightest
from .limits import FloatArray, JointLimits
from .units import DQ_MAX, DT, FROM_ACCELERATION, TO_POSITION, TO_VELOCITY, kernel_table

#: Rows of the robust table after those of the kernel's: ``E``, ``eq``, ``edq`` in its units.
ACC_ERROR, Q_ERROR, DQ_ERROR = 9, 10, 11


def _to_kernel_units(error: FloatArray, factor: FloatArray) -> FloatArray:
    """``error * factor`` (a power of two, exact), with a positive error that would underflow
    kept as the smallest positive float: an error is never rounded away."""
    scaled = error * factor
    return np.where((scaled == 0.0) & (error > 0.0), 5e-324, scaled)


def robust_table(
    limits: JointLimits,
    dt: float,
    acc_error: FloatArray,
    q_error: FloatArray,
    dq_error: FloatArray,
) -> FloatArray:
    """The table of :func:`core.units.kernel_table` with the three error rows, ``(12, n)``.

    A zero velocity error is stored as ``-0.0``: adding it is the exact identity (adding
    ``+0.0`` would turn a velocity of ``-0.0`` into ``+0.0``), so zero errors reproduce
    Algorithm 3 bit for bit.
    """
    table = kernel_table(limits, dt)
    with np.errstate(under="ignore"):
        rows = [
            _to_kernel_units(acc_error, 1.0 / table[FROM_ACCELERATION]),
            _to_kernel_units(q_error, table[TO_POSITION]),
            _to_kernel_units(dq_error, table[TO_VELOCITY]),
        ]
    rows[2] = np.where(rows[2] > 0.0, rows[2], -0.0)
    return np.ascontiguousarray(np.concatenate([table, np.stack(rows)]), dtype=np.float64)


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
def robust_joint_sides(q, dq, table, j):
    """Joint ``j``'s robust bounds, in kernel units: ``(upper terms, lower terms, acc_up,
    acc_lo)``, the terms being each side's ``(position, velocity, viability)`` bounds."""
    dt, dq_max = table[DT, j], table[DQ_MAX, j]
    acc_error, q_error, dq_error = table[ACC_ERROR, j], table[Q_ERROR, j], table[DQ_ERROR, j]
    d_up, v_up, brake_up, acc_up = toward_upper(q, dq, table, j)
    d_lo, v_lo, brake_lo, acc_lo = toward_lower(q, dq, table, j)
    up = robust_side_bounds(d_up, v_up, brake_up, dt, dq_max, acc_error, q_error, dq_error)
    lo = robust_side_bounds(d_lo, v_lo, brake_lo, dt, dq_max, acc_error, q_error, dq_error)
    return up, lo, acc_up, acc_lo


@entry(f"int64({STATES}, {STATES}, {TABLE}, {STATES}, {STATES})")
def fill_robust_bounds(q, dq, table, lb, ub):
    """Robust ``lb``, ``ub`` of every joint-state, with the empty-interval policy.

    Returns the flat index of the first non-finite state, or ``-1``.
    """
    n = table.shape[1]
    for s in range(q.size // n):
        for j in range(n):
            i = s * n + j
            if not (math.isfinite(q[i]) and math.isfinite(dq[i])):
                return i
            up, lo, acc_up, acc_lo = robust_joint_sides(q[i], dq[i], table, j)
            low, high, _ = interval_from_sides(
                tightest(lo[0], lo[1], lo[2], acc_lo),
                tightest(up[0], up[1], up[2], acc_up),
                -acc_lo,
                acc_up,
            )
            unit = table[FROM_ACCELERATION, j]
            lb[i], ub[i] = low * unit, high * unit
    return -1


@entry(f"int64({STATES}, {STATES}, {TABLE}, {STATES}, {STATES}, {TABLE}, {TABLE}, {MASK}, {MASK})")
def fill_robust_terms(q, dq, table, lb, ub, lower, upper, repaired, conflict):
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
            up, lo, acc_up, acc_lo = robust_joint_sides(q[i], dq[i], table, j)
            low = -tightest(lo[0], lo[1], lo[2], acc_lo)
            high = tightest(up[0], up[1], up[2], acc_up)
            conflict[i] = not (low <= high) and low > -acc_lo and high < acc_up
            low, high, repaired[i] = interval_from_sides(-low, high, -acc_lo, acc_up)
            unit = table[FROM_ACCELERATION, j]
            lb[i], ub[i] = low * unit, high * unit
            for c in range(3):
                upper[c, i] = up[c] * unit
                lower[c, i] = -lo[c] * unit
            upper[3, i] = acc_up * unit
            lower[3, i] = -acc_lo * unit
    return -1
