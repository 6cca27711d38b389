"""One side of the heuristics that Algorithm 3 replaces (see :mod:`core.baselines`)."""

from __future__ import annotations

import math

from core.kernel.jit import kernel


@kernel
def naive_bound(d, v, acc, dt, dq_max):
    """Eq. (2), one side: the next position and velocity within the limits, and ``a <= acc``.

    ``min(acc, (dq_max - v) / dt, 2 (d - dt v) / dt^2)``.
    """
    return min(min(acc, (dq_max - v) / dt), 2.0 * (d - dt * v) / (dt * dt))


@kernel
def max_viable_speed(d, brake):
    """Eq. (8) seen from one limit: ``sqrt(2 brake d)``, the fastest approach that can stop.

    Positions beyond the limit (``d < 0``) give 0.
    """
    return math.sqrt(2.0 * brake * max(d, 0.0))


@kernel
def braking_distance_bound(d, v, brake, acc, dt, dq_max):
    """Eq. (2) and a braking-distance velocity limit, one side (Flacco et al. 2015).

    The next velocity must not exceed :func:`max_viable_speed` at the current position
    (eq. (8) now, not at the next state): ``a <= (sqrt(2 brake d) - v) / dt``.
    """
    return min(naive_bound(d, v, acc, dt, dq_max), (max_viable_speed(d, brake) - v) / dt)
