"""Exact joint acceleration bounds for discrete-time control (Del Prete, RA-L 2018).

This namespace is what a controller author needs: the limits, Algorithm 3 and its
calculator, viability and condition (11), the robust bounds (docs/robust_bounds.md), the
baselines, the jerk-limited bounds (docs/jerk_bounds.md), Algorithm 4 and the errors.
The individual equations and algorithms the bounds are assembled from live in
:mod:`core.paper`. Every function broadcasts over leading batch axes and the joint axis
(last). The arithmetic is a compiled scalar kernel (:mod:`core.kernel`, numba), imported
and compiled (or loaded from its disk cache) on first use; the torque module (Algorithm 4)
is the only one that needs pinocchio. Both are imported lazily so that ``import core``
stays light.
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
from .exceptions import (
    BoundsError,
    ConditionWarning,
    EmptyRobustKernelError,
    InvalidErrorBoundsError,
    InvalidLimitsError,
    InvalidOutputError,
    InvalidStateError,
    InvalidTimeStepError,
)
from .jerk import (
    JerkAccBounds,
    JerkAccBoundsCalculator,
    JerkConstraint,
    is_jerk_viable,
    jerk_acc_bounds,
    jerk_acc_bounds_with_info,
    satisfies_jerk_discretization_condition,
)
from .limits import JointLimits
from .robust import (
    RobustAccBounds,
    RobustAccBoundsCalculator,
    is_robust_viable,
    robust_acc_bounds,
    robust_acc_bounds_with_info,
)
from .robust_invariant_set import in_robust_invariant_set
from .robust_model import ErrorBounds
from .robust_viability import satisfies_robust_discretization_condition
from .viability import is_viable, satisfies_discretization_condition


def __getattr__(name: str) -> object:
    if name == "acc_bounds_from_torque":
        from .torque import acc_bounds_from_torque

        return acc_bounds_from_torque
    raise AttributeError(f"module 'core' has no attribute {name!r}")


__all__ = [
    "AccBounds",
    "AccBoundsCalculator",
    "BoundsError",
    "ConditionWarning",
    "Constraint",
    "EmptyRobustKernelError",
    "ErrorBounds",
    "InvalidErrorBoundsError",
    "InvalidLimitsError",
    "InvalidOutputError",
    "InvalidStateError",
    "InvalidTimeStepError",
    "JerkAccBounds",
    "JerkAccBoundsCalculator",
    "JerkConstraint",
    "JointLimits",
    "RobustAccBounds",
    "RobustAccBoundsCalculator",
    "acc_bounds",
    "acc_bounds_from_torque",
    "acc_bounds_with_info",
    "braking_distance_acc_bounds",
    "in_robust_invariant_set",
    "is_jerk_viable",
    "is_robust_viable",
    "is_viable",
    "jerk_acc_bounds",
    "jerk_acc_bounds_with_info",
    "naive_acc_bounds",
    "resolve_empty_intervals",
    "robust_acc_bounds",
    "robust_acc_bounds_with_info",
    "satisfies_discretization_condition",
    "satisfies_jerk_discretization_condition",
    "satisfies_robust_discretization_condition",
]
