"""Algorithm 1 (accBoundsFromPosLimits): position limits over the whole time step, eq. (13).

With constant acceleration ``a`` over the step, the position ``q + t dq + t^2 a / 2`` must
stay below ``q_max`` for every ``t`` in ``[0, dt]``. Writing ``d = q_max - q`` and
``v = dq``, the constraint at a fixed ``t > 0`` reads ``a <= g(t) = 2 (d - t v) / t^2``, so
the exact upper bound is ``min over t in (0, dt] of g(t)``. ``g`` has its only stationary
point at the apex time ``t* = 2 d / v`` (eq. (16) at the apex), where it equals
``ddq_M2 = -v^2 / (2 d)`` (eq. (19)); otherwise the minimum is at ``t = dt``,
``ddq_M3 = 2 (d - dt v) / dt^2`` (eq. (20)). Hence

    ub = ddq_M2  if the apex is inside the step (2 d < dt v, which implies v > 0),
    ub = ddq_M3  otherwise.

This is the paper's case analysis over the six orderings of Fig. 2a written as one test
(``ddq_M3 <= ddq_M1`` iff ``2 d <= dt v``, and then ``ddq_M2 <= ddq_M3 <= ddq_M1``), without
its 0/0 at ``(q_max, 0)``: the apex test is strict, so ``dq = 0`` always takes ``ddq_M3``
(= 0 there). A position beyond the limit (``d < 0``) admits no acceleration: ``-inf``.
"""

from __future__ import annotations

import numpy as np

from .limits import JointLimits, check_state, check_time_step
from .sides import LOWER, UPPER, SideState, StepConstants


def upper_acc_bound_from_position(state: SideState, k: StepConstants) -> np.ndarray:
    """One-sided Algorithm 1: largest ``a`` keeping ``q(t) <= q_max`` on ``[0, dt]``.

    Returns ``ddq_M2`` (19) where the position apex falls inside the step, ``ddq_M3`` (20)
    elsewhere, and ``-inf`` where ``d < 0`` (or ``d = 0`` with ``v > 0``).
    """
    bound = (state.d - state.dtv) * k.two_over_dt2
    # The apex test 2 d < dt v, written so that a tiny v at d = 0 cannot underflow dt v to 0;
    # and -v^2 / (2 d) as (v / -2d) v, so that v^2 cannot underflow to 0 / 0 at d = 0.
    apex = state.two_d * k.inv_dt < state.v
    with np.errstate(divide="ignore"):
        np.divide(state.v, -state.two_d, out=bound, where=apex)
    np.multiply(bound, state.v, out=bound, where=apex)
    np.copyto(bound, -np.inf, where=state.d < k.zero)
    return bound


def acc_bounds_from_pos_limits(q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    """Algorithm 1: the interval of accelerations keeping ``q_min <= q(t) <= q_max`` on ``[0, dt]``.

    Broadcasts over leading batch axes; the last axis is the joint axis. The bounds may be
    infinite for states outside the position limits; :func:`core.acc_bounds` combines them.
    """
    dt = check_time_step(dt)
    q, dq = check_state(q, dq, limits)
    k = StepConstants.build(limits, dt, q.ndim - 1)
    bound = upper_acc_bound_from_position(SideState.from_state(q, dq, k), k)
    return -bound[LOWER], bound[UPPER]
