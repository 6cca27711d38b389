"""Exact joint acceleration bounds for discrete-time control (Del Prete, RA-L 2018).

Everything here is numpy, vectorised over leading batch axes and the joint axis (last).
The torque module (Algorithm 4) is the only one that needs pinocchio; it is imported
lazily so that ``import core`` stays light.
"""

from .acceleration_bounds import (
    AccBounds,
    AccBoundsCalculator,
    Constraint,
    acc_bounds,
    acc_bounds_with_info,
    resolve_empty_intervals,
)
from .baselines import braking_distance_acc_bounds, naive_acc_bounds
from .exceptions import BoundsError, InvalidLimitsError, InvalidStateError
from .limits import JointLimits
from .position_bounds import acc_bounds_from_pos_limits
from .regions import Region, lower_bound_region, upper_bound_region
from .velocity_bounds import acc_bounds_from_vel_limits
from .viability import (
    braking_drop,
    is_viable,
    limits_satisfying_discretization_condition,
    max_viable_velocity,
    min_viable_velocity,
    satisfies_discretization_condition,
)
from .viability_bounds import acc_bounds_from_viability


def __getattr__(name: str):
    if name == "acc_bounds_from_torque":
        from .torque import acc_bounds_from_torque

        return acc_bounds_from_torque
    raise AttributeError(f"module 'core' has no attribute {name!r}")


__all__ = [
    "AccBounds",
    "AccBoundsCalculator",
    "BoundsError",
    "Constraint",
    "InvalidLimitsError",
    "InvalidStateError",
    "JointLimits",
    "Region",
    "acc_bounds",
    "acc_bounds_from_pos_limits",
    "acc_bounds_from_torque",
    "acc_bounds_from_vel_limits",
    "acc_bounds_from_viability",
    "acc_bounds_with_info",
    "braking_distance_acc_bounds",
    "braking_drop",
    "is_viable",
    "limits_satisfying_discretization_condition",
    "lower_bound_region",
    "max_viable_velocity",
    "min_viable_velocity",
    "naive_acc_bounds",
    "resolve_empty_intervals",
    "satisfies_discretization_condition",
    "upper_bound_region",
]
