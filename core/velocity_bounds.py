"""Velocity inequalities, eq. (23): the velocity is linear in time, so ``|dq(dt)| <= dq_max``."""

from __future__ import annotations

import numpy as np

from .limits import JointLimits, check_state, check_time_step
from .sides import LOWER, UPPER, SideState, StepConstants


def upper_acc_bound_from_velocity(state: SideState, k: StepConstants) -> np.ndarray:
    """One-sided eq. (23): ``(dq_max - v) / dt``, the largest ``a`` with ``v + dt a <= dq_max``."""
    return k.dq_max_over_dt - state.v_over_dt


def acc_bounds_from_vel_limits(q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (23): ``(-dq_max - dq) / dt <= a <= (dq_max - dq) / dt``, per joint.

    ``q`` only sets the broadcast shape, so that every ``acc_bounds_from_*`` has one signature.
    """
    dt = check_time_step(dt)
    q, dq = check_state(q, dq, limits)
    k = StepConstants.build(limits, dt, q.ndim - 1)
    bound = upper_acc_bound_from_velocity(SideState.from_state(q, dq, k), k)
    return -bound[LOWER], bound[UPPER]
