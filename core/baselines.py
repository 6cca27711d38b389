"""The heuristics that Algorithm 3 replaces, for comparison.

Both run in the compiled kernel (:mod:`core.kernel.baselines`), as controllers call them
every step. None of these repairs an empty interval: returning ``lb > ub`` is precisely the
failure the paper points out for eq. (2), and a controller must decide what to do with it.
"""

from __future__ import annotations

import numpy as np

from .inputs import drivers, flat, kernel_state
from .limits import JointLimits, check_finite, check_time_step


def _heuristic(method: int, q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    dt = check_time_step(dt)
    batch = drivers()
    q, dq, shape = kernel_state(q, dq, limits.n_joints)
    lb, ub = np.empty(shape), np.empty(shape)
    if batch.bounds(method, q, dq, batch.limit_table(limits), dt, flat(lb), flat(ub)) >= 0:
        check_finite(q.reshape(shape), dq.reshape(shape))
    return lb, ub


def naive_acc_bounds(q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (2): keep the next position and velocity within limits, ignoring what follows.

    ``ub = min(ddq_max, (dq_max - dq) / dt, 2 (q_max - q - dt dq) / dt^2)`` and the mirror
    for ``lb``. Passing a multiple of the control step as ``dt`` gives the larger-``dt``
    heuristic of the paper's references [1], [2].
    """
    return _heuristic(drivers().NAIVE, q, dq, limits, dt)


def braking_distance_acc_bounds(q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (2) plus a braking-distance velocity limit, as in IK libraries (Flacco et al. 2015).

    The next velocity must not exceed the speed from which the joint can still brake
    before the limit, ``dq(dt) <= sqrt(2 |ddq_min| (q_max - q))`` (eq. (8) at the current
    position, not the next one), and the mirror toward ``q_min``.
    """
    return _heuristic(drivers().BRAKING_DISTANCE, q, dq, limits, dt)
