"""The heuristics that Algorithm 3 replaces, for comparison.

None of these repairs an empty interval: returning ``lb > ub`` is precisely the failure the
paper points out for eq. (2), and a controller must decide what to do with it.
"""

from __future__ import annotations

import numpy as np

from .limits import JointLimits, check_state, check_time_step
from .viability import max_viable_velocity, min_viable_velocity


def naive_acc_bounds(q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (2): keep the next position and velocity within limits, ignoring what follows.

    ``ub = min(ddq_max, (dq_max - dq) / dt, 2 (q_max - q - dt dq) / dt^2)`` and the mirror
    for ``lb``. Passing a multiple of the control step as ``dt`` gives the larger-``dt``
    heuristic of the paper's references [1], [2].
    """
    dt = check_time_step(dt)
    q, dq = check_state(q, dq, limits)
    ub = np.minimum.reduce(
        [
            np.broadcast_to(limits.ddq_max, q.shape),
            (limits.dq_max - dq) / dt,
            2.0 * (limits.q_max - q - dt * dq) / (dt * dt),
        ]
    )
    lb = np.maximum.reduce(
        [
            np.broadcast_to(limits.ddq_min, q.shape),
            (-limits.dq_max - dq) / dt,
            2.0 * (limits.q_min - q - dt * dq) / (dt * dt),
        ]
    )
    return lb, ub


def braking_distance_acc_bounds(q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (2) plus a braking-distance velocity limit, as in IK libraries (Flacco et al. 2015).

    The next velocity must not exceed the speed from which the joint can still brake
    before the limit, ``dq(dt) <= sqrt(2 |ddq_min| (q_max - q))`` (eq. (8) at the current
    position, not the next one), and the mirror toward ``q_min``.
    """
    lb, ub = naive_acc_bounds(q, dq, limits, dt)
    dq = np.asarray(dq, dtype=float)
    ub = np.minimum(ub, (max_viable_velocity(q, limits) - dq) / dt)
    lb = np.maximum(lb, (min_viable_velocity(q, limits) - dq) / dt)
    return lb, ub
