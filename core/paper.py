"""The paper's individual equations and algorithms, for reproducing its figures.

A controller needs only what :mod:`core` exports (Algorithm 3 and its guarantees); the
pieces it is assembled from are exposed here for plots, studies and tests: each
constraint's bounds (Algorithm 1, eq. (23), Algorithm 2), the viability curves (8)-(9),
the braking drop behind condition (11) and its remedy, and the regions of Fig. 3.
"""

from core.nominal.constraint_bounds import (
    acc_bounds_from_pos_limits,
    acc_bounds_from_vel_limits,
    acc_bounds_from_viability,
)
from core.nominal.regions import Region, lower_bound_region, upper_bound_region
from core.nominal.viability import (
    braking_drop,
    limits_satisfying_discretization_condition,
    max_viable_velocity,
    min_viable_velocity,
)

__all__ = [
    "Region",
    "acc_bounds_from_pos_limits",
    "acc_bounds_from_vel_limits",
    "acc_bounds_from_viability",
    "braking_drop",
    "limits_satisfying_discretization_condition",
    "lower_bound_region",
    "max_viable_velocity",
    "min_viable_velocity",
    "upper_bound_region",
]
