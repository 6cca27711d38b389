"""The viability set of the velocity model and its (empty) discretization condition.

A state ``(q, dq_prev)`` is viable when some command sequence meets every limit forever; the
bounds of :mod:`core.velocity.bounds` are the exact set of first commands of such sequences,
so a state in the limits is viable exactly when that interval is non-empty
(docs/velocity_bounds.md, "Exactness").
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from core.limits import JointLimits, check_time_step
from core.velocity.bounds import velocity_bounds_with_info

__all__ = ["is_velocity_viable", "satisfies_velocity_discretization_condition"]


def is_velocity_viable(
    q: npt.ArrayLike, dq_prev: npt.ArrayLike, limits: JointLimits, dt: float
) -> npt.NDArray[np.bool_]:
    """Whether ``q`` lies in ``[q_min, q_max]`` and the interval of
    :func:`core.velocity_bounds` is non-empty (no repair was needed), per joint.

    Broadcasts like :func:`core.velocity_bounds` and raises the same errors.
    """
    info = velocity_bounds_with_info(q, dq_prev, limits, dt)
    position = np.asarray(q, dtype=np.float64)
    inside = (position >= limits.q_min) & (position <= limits.q_max)
    return np.broadcast_to(inside, info.lb.shape) & ~info.repaired


def satisfies_velocity_discretization_condition(
    limits: JointLimits, dt: float
) -> npt.NDArray[np.bool_]:
    """True for every joint: the velocity bounds need no discretization condition.

    The command is held over each step and the position is linear within it, so the samples
    are the whole trajectory, and each side's braking ramp breaks nothing on the other side;
    the intersection of the two sides is exact for every limits and time step
    (docs/velocity_bounds.md, "Exactness"). It has the shape of the other models' conditions.
    """
    check_time_step(dt)
    return np.ones(limits.n_joints, dtype=bool)
