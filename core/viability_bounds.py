"""Algorithm 2 (accBoundsFromViability): the next state must be viable, eq. (24).

Upper side, with ``d = q_max - q``, ``v = dq`` and braking limit ``B = |ddq_min|``:
``v + dt a <= sqrt(2 B (d - dt v - dt^2 a / 2))``. It holds for ``a <= ddq_1 = -v / dt``
(eq. (25)) and, beyond, between the roots ``ddq_2 <= ddq_3`` of the parabola (26)-(28).
The parabola's vertex is ``ddq_1 - B / 2 < ddq_1`` and its value at ``ddq_1`` is
``B (dt v - 2 d)``, so the feasible set is connected (the paper's argument of Fig. 2b) and
the bound is ``max(ddq_1, ddq_3)``, ``ddq_3`` where ``dt v <= 2 d`` and ``ddq_1`` elsewhere.

Written in the next velocity ``w = v + dt a``, (26) reads ``w^2 + B dt w - K <= 0`` with
``K = B (2 d - dt v)``, whose larger root is

    w_3 = 2 K / (B dt + sqrt(B^2 dt^2 + 4 K)),

a sum of positive terms with no cancellation (the quadratic formula of (28) loses digits
near the boundary of ``Vc``). ``K < 0`` is exactly the case ``ddq_3 < ddq_1`` (or no real
root), where the bound is ``w = 0``; clamping ``K`` at zero therefore gives
``max(ddq_1, ddq_3) = (max(w_3, 0) - v) / dt`` in one expression, no branch.
"""

from __future__ import annotations

import numpy as np

from .limits import JointLimits, check_state, check_time_step
from .sides import LOWER, UPPER, SideState, StepConstants


def upper_acc_bound_from_viability(state: SideState, k: StepConstants) -> np.ndarray:
    """One-sided Algorithm 2: largest ``a`` whose next state satisfies eq. (8).

    Computes ``(w_3 - v) / dt`` with ``4 K = 4 B (2 d - dt v)`` clamped at zero:
    ``w_3 / dt = (4 K / (B dt + sqrt((B dt)^2 + 4 K))) / (2 dt)``.
    """
    four_k = np.maximum(k.four_brake * (state.two_d - state.dtv), k.zero)
    root = np.sqrt(k.brake_dt_sq + four_k)
    return four_k / (k.brake_dt + root) * k.half_inv_dt - state.v_over_dt


def acc_bounds_from_viability(q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    """Algorithm 2: the interval of accelerations whose next state lies in ``Vc``, eq. (10).

    Only the viability inequalities (8)-(9) at ``t = dt`` are imposed; Algorithm 3 combines
    them with the position, velocity and acceleration limits.
    """
    dt = check_time_step(dt)
    q, dq = check_state(q, dq, limits)
    k = StepConstants.build(limits, dt, q.ndim - 1)
    bound = upper_acc_bound_from_viability(SideState.from_state(q, dq, k), k)
    return -bound[LOWER], bound[UPPER]
