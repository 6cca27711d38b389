"""Algorithms 1-3 transcribed literally, one joint at a time in plain Python.

This is the benchmark baseline "what a straightforward implementation costs": a per-joint
loop over the paper's pseudo-code with the ``math`` module. It is not used by the library.
Its one departure from the printed Algorithm 1 is the ``dq > 0`` test (the paper's
``dq >= 0`` divides 0 by 0 at ``(q_max, 0)``).
"""

from __future__ import annotations

import math


def acc_bounds_from_pos_limits(q, dq, q_min, q_max, dt):
    """Algorithm 1."""
    ddq_m1 = -dq / dt
    ddq_m3 = 2.0 * (q_max - q - dt * dq) / (dt * dt)
    ddq_lo3 = 2.0 * (q_min - q - dt * dq) / (dt * dt)
    if dq > 0.0:
        ub = ddq_m3 if ddq_m3 > ddq_m1 else min(ddq_m1, -dq * dq / (2.0 * (q_max - q)))
        return ddq_lo3, ub
    if dq < 0.0 and ddq_lo3 >= ddq_m1:
        return max(ddq_m1, dq * dq / (2.0 * (q - q_min))), ddq_m3
    return ddq_lo3, ddq_m3


def acc_bounds_from_viability(q, dq, q_min, q_max, ddq_max, dt):
    """Algorithm 2."""
    a = dt * dt
    ddq_1 = -dq / dt
    b = dt * (2.0 * dq + ddq_max * dt)
    c = dq * dq - 2.0 * ddq_max * (q_max - q - dt * dq)
    delta = b * b - 4.0 * a * c
    ub = max(ddq_1, (-b + math.sqrt(delta)) / (2.0 * a)) if delta >= 0.0 else ddq_1
    b = 2.0 * dt * dq - ddq_max * dt * dt
    c = dq * dq - 2.0 * ddq_max * (q + dt * dq - q_min)
    delta = b * b - 4.0 * a * c
    lb = min(ddq_1, (-b - math.sqrt(delta)) / (2.0 * a)) if delta >= 0.0 else ddq_1
    return lb, ub


def acc_bounds(q, dq, q_min, q_max, dq_max, ddq_max, dt):
    """Algorithm 3 over sequences of joints."""
    lower, upper = [], []
    for j in range(len(q)):
        pos_lb, pos_ub = acc_bounds_from_pos_limits(q[j], dq[j], q_min[j], q_max[j], dt)
        via_lb, via_ub = acc_bounds_from_viability(q[j], dq[j], q_min[j], q_max[j], ddq_max[j], dt)
        lower.append(max(pos_lb, (-dq_max[j] - dq[j]) / dt, via_lb, -ddq_max[j]))
        upper.append(min(pos_ub, (dq_max[j] - dq[j]) / dt, via_ub, ddq_max[j]))
    return lower, upper
