"""Algorithms 1-3 transcribed into plain vectorised numpy, the batch benchmark's baseline.

This is "what a straightforward numpy implementation costs": the paper's pseudo-code with
each branch an ``np.where`` over the whole batch, one temporary array per operation. Like
:mod:`verify.benchmarks.scalar_reference` (its one-joint-at-a-time counterpart) it uses the
paper's symmetric acceleration limits and the quadratic formula (28), departs from the
printed Algorithm 1 only by the ``dq > 0`` test, and is not used by the library.
"""

from __future__ import annotations

import numpy as np


def acc_bounds_from_pos_limits(q, dq, q_min, q_max, dt):
    """Algorithm 1, vectorised."""
    ddq_m1 = -dq / dt
    ddq_m3 = 2.0 * (q_max - q - dt * dq) / (dt * dt)
    ddq_lo3 = 2.0 * (q_min - q - dt * dq) / (dt * dt)
    with np.errstate(divide="ignore", invalid="ignore"):
        ddq_m2 = -dq * dq / (2.0 * (q_max - q))
        ddq_lo2 = dq * dq / (2.0 * (q - q_min))
    moving_up = dq > 0.0
    ub = np.where(moving_up & (ddq_m3 <= ddq_m1), np.minimum(ddq_m1, ddq_m2), ddq_m3)
    moving_down = (dq < 0.0) & (ddq_lo3 >= ddq_m1)
    lb = np.where(moving_down, np.maximum(ddq_m1, ddq_lo2), ddq_lo3)
    return lb, ub


def acc_bounds_from_viability(q, dq, q_min, q_max, ddq_max, dt):
    """Algorithm 2, vectorised (both roots of (26)-(28))."""
    a = dt * dt
    ddq_1 = -dq / dt
    b = dt * (2.0 * dq + ddq_max * dt)
    c = dq * dq - 2.0 * ddq_max * (q_max - q - dt * dq)
    delta = b * b - 4.0 * a * c
    root = (-b + np.sqrt(np.maximum(delta, 0.0))) / (2.0 * a)
    ub = np.where(delta >= 0.0, np.maximum(ddq_1, root), ddq_1)
    b = 2.0 * dt * dq - ddq_max * dt * dt
    c = dq * dq - 2.0 * ddq_max * (q + dt * dq - q_min)
    delta = b * b - 4.0 * a * c
    root = (-b - np.sqrt(np.maximum(delta, 0.0))) / (2.0 * a)
    lb = np.where(delta >= 0.0, np.minimum(ddq_1, root), ddq_1)
    return lb, ub


def acc_bounds(q, dq, q_min, q_max, dq_max, ddq_max, dt):
    """Algorithm 3 over a batch ``(..., n)``; the limits broadcast along the joint axis."""
    pos_lb, pos_ub = acc_bounds_from_pos_limits(q, dq, q_min, q_max, dt)
    via_lb, via_ub = acc_bounds_from_viability(q, dq, q_min, q_max, ddq_max, dt)
    lb = np.maximum(np.maximum(pos_lb, (-dq_max - dq) / dt), np.maximum(via_lb, -ddq_max))
    ub = np.minimum(np.minimum(pos_ub, (dq_max - dq) / dt), np.minimum(via_ub, ddq_max))
    return lb, ub
