"""The regions of Fig. 3: which constraint sets the acceleration upper bound at each state.

Region 0 holds the feasible states that cannot be reached from inside the limits (faster
toward ``q_max`` than accelerating from rest at ``q_min`` allows, or the mirror: the
implicit position-acceleration boundary of Fig. 1); region 1 the states outside ``Vc``.
In the other regions a different term of Algorithm 3 sets the upper bound: 2 position
(13), 3 velocity (23), 4 the acceleration limit, 5 viability (24).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
import numpy.typing as npt

from core.limits import JointLimits
from core.nominal.acceleration_bounds import Constraint, acc_bounds_with_info
from core.nominal.viability import is_viable


class Region(IntEnum):
    """Regions of Fig. 3."""

    UNREACHABLE = 0
    NOT_VIABLE = 1
    POSITION = 2
    VELOCITY = 3
    ACCELERATION = 4
    VIABILITY = 5


_REGION_OF_CONSTRAINT = np.array(
    [Region.POSITION, Region.VELOCITY, Region.VIABILITY, Region.ACCELERATION]
)


def reachable(q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits) -> npt.NDArray[np.bool_]:
    """Whether ``(q, dq)`` lies below the implicit position-acceleration boundary of Fig. 1.

    Starting at rest at ``q_min`` and accelerating at ``ddq_max`` the speed at ``q`` is
    ``sqrt(2 ddq_max (q - q_min))``; no trajectory inside the limits is faster (and the mirror
    from ``q_max`` with ``|ddq_min|``).
    """
    q = np.asarray(q, dtype=float)
    dq = np.asarray(dq, dtype=float)
    fastest_up = np.sqrt(2.0 * limits.ddq_max * np.maximum(q - limits.q_min, 0.0))
    fastest_down = np.sqrt(2.0 * -limits.ddq_min * np.maximum(limits.q_max - q, 0.0))
    return (dq <= fastest_up) & (dq >= -fastest_down)


def upper_bound_region(
    q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> npt.NDArray[np.intp]:
    """Region of Fig. 3 (a :class:`Region` value) for each state."""
    info = acc_bounds_with_info(q, dq, limits, dt)
    region = _REGION_OF_CONSTRAINT[info.active_upper]
    region = np.where(reachable(q, dq, limits), region, Region.UNREACHABLE)
    return np.where(is_viable(q, dq, limits), region, Region.NOT_VIABLE)


def lower_bound_region(
    q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> npt.NDArray[np.intp]:
    """Region of the mirrored joint: which constraint sets the lower bound."""
    return upper_bound_region(
        -np.asarray(q, dtype=float), -np.asarray(dq, dtype=float), limits.mirrored(), dt
    )


__all__ = ["Constraint", "Region", "lower_bound_region", "reachable", "upper_bound_region"]
