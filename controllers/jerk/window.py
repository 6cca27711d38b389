"""The jerk window: the accelerations reachable in one step from the previous one.

With the acceleration ``a_k`` held over step ``k`` and the robot's check
``|a_k - a_{k-1}| <= dddq_max dt``, the admissible next accelerations are

    W(a_prev) = [max(a_prev - dddq_max dt, ddq_min), min(a_prev + dddq_max dt, ddq_max)],

non-empty whenever ``a_prev`` is within the acceleration limits.
"""

from __future__ import annotations

import numpy as np

from core import JointLimits


def jerk_limit(limits: JointLimits) -> np.ndarray:
    """The jerk limits ``dddq_max`` of ``limits`` [rad/s^3], shape ``(n,)``, all finite.

    Raises:
        ValueError: the limits carry no (finite) jerk limit.
    """
    dddq_max = getattr(limits, "dddq_max", None)
    value = None if dddq_max is None else np.broadcast_to(dddq_max, (limits.n_joints,))
    if value is None or not np.isfinite(value).all():
        raise ValueError(f"these limits have no finite jerk limit (dddq_max = {dddq_max})")
    return np.asarray(value, dtype=float)


def jerk_window(ddq_prev, limits: JointLimits, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``W(ddq_prev)`` (module docstring) for states of any leading shape ``(..., n)``."""
    step = jerk_limit(limits) * dt
    ddq_prev = np.asarray(ddq_prev, dtype=float)
    low = np.maximum(ddq_prev - step, limits.ddq_min)
    high = np.minimum(ddq_prev + step, limits.ddq_max)
    return low, high


def clip_to_window(lb, ub, low, high) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``[lb, ub]`` intersected with ``[low, high]``; where they are disjoint, the end of the
    window nearest to ``[lb, ub]`` (the jerk limit wins). Returns ``(lb, ub, disjoint)``.

    Clipping both ends into the window does both at once: ``lb <= ub`` stays true and a
    disjoint interval collapses onto the nearer end.
    """
    lb, ub = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
    disjoint = (ub < low) | (lb > high)
    return np.clip(lb, low, high), np.clip(ub, low, high), disjoint


def with_jerk_limit(limits: JointLimits, dddq_max) -> JointLimits:
    """``limits`` with the jerk limits ``dddq_max`` (scalar or per joint) [rad/s^3]."""
    return JointLimits(
        limits.q_min, limits.q_max, limits.dq_max, limits.ddq_max, limits.ddq_min, dddq_max=dddq_max
    )
