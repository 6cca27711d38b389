"""Exact joint acceleration bounds for discrete-time control (Del Prete, RA-L 2018).

This namespace is what a controller author needs, grouped by model in ``__all__``: the
shared pieces (the limits, the result type, Algorithm 4), the nominal model (Algorithm 3,
viability and condition (11), the baselines), the robust bounds (docs/robust_bounds.md), the
jerk-limited bounds (docs/jerk_bounds.md), the velocity bounds of a velocity-commanded joint
(docs/velocity_bounds.md) and the errors. Every model has the same shape
(:mod:`core.models` lists them): ``x_acc_bounds(*state, limits, dt, ...)``,
``x_acc_bounds_with_info`` (an :class:`AccBounds`), ``XAccBoundsCalculator(limits, dt, ...)``
called with the state (``out=``, ``.with_info``), a viability predicate and a discretization
condition (the velocity bounds, of the next velocity command, are ``velocity_bounds`` and
``VelocityBoundsCalculator``). A model refuses limits it cannot honour
(:class:`InvalidLimitsError`): only the jerk-limited bounds take a finite ``dddq_max``.
The individual equations and algorithms the bounds are assembled from live in
:mod:`core.paper`. Every function broadcasts over leading batch axes and the joint axis
(last). The arithmetic is a compiled scalar kernel (:mod:`core.kernel`, numba), imported
and compiled (or loaded from its disk cache) on first use; the torque module (Algorithm 4)
is the only one that needs pinocchio. Both are imported lazily so that ``import core``
stays light.
"""

from core.baselines import braking_distance_acc_bounds, naive_acc_bounds
from core.calculator import AccBounds
from core.envelope import VelocityEnvelope
from core.exceptions import (
    BoundsError,
    ConditionWarning,
    EmptyRobustKernelError,
    InvalidErrorBoundsError,
    InvalidLimitsError,
    InvalidOutputError,
    InvalidStateError,
    InvalidTimeStepError,
)
from core.jerk.bounds import (
    JerkAccBounds,
    JerkAccBoundsCalculator,
    JerkConstraint,
    is_jerk_viable,
    jerk_acc_bounds,
    jerk_acc_bounds_with_info,
    satisfies_jerk_discretization_condition,
)
from core.limits import JointLimits
from core.nominal.acceleration_bounds import (
    AccBoundsCalculator,
    Constraint,
    acc_bounds,
    acc_bounds_with_info,
    resolve_empty_intervals,
)
from core.nominal.viability import is_viable, satisfies_discretization_condition
from core.robust.bounds import (
    RobustAccBounds,
    RobustAccBoundsCalculator,
    is_robust_viable,
    robust_acc_bounds,
    robust_acc_bounds_with_info,
)
from core.robust.errors import ErrorBounds
from core.robust.invariant_set import in_robust_invariant_set
from core.robust.viability import satisfies_robust_discretization_condition
from core.velocity.bounds import (
    VelocityBounds,
    VelocityBoundsCalculator,
    velocity_bounds,
    velocity_bounds_with_info,
)
from core.velocity.viability import is_velocity_viable, satisfies_velocity_discretization_condition


def __getattr__(name: str) -> object:
    if name == "acc_bounds_from_torque":
        from core.torque import acc_bounds_from_torque

        return acc_bounds_from_torque
    raise AttributeError(f"module 'core' has no attribute {name!r}")


# Shared by every model: the limits, the result type, Algorithm 4 (bounds from torques).
__all__ = ["AccBounds", "JointLimits", "VelocityEnvelope", "acc_bounds_from_torque"]
# The nominal model: Algorithm 3, eq. (10), condition (11), and the heuristics it replaces.
__all__ += [
    "AccBoundsCalculator",
    "Constraint",
    "acc_bounds",
    "acc_bounds_with_info",
    "braking_distance_acc_bounds",
    "is_viable",
    "naive_acc_bounds",
    "resolve_empty_intervals",
    "satisfies_discretization_condition",
]
# The robust bounds (acceleration and estimation errors).
__all__ += [
    "ErrorBounds",
    "RobustAccBounds",
    "RobustAccBoundsCalculator",
    "in_robust_invariant_set",
    "is_robust_viable",
    "robust_acc_bounds",
    "robust_acc_bounds_with_info",
    "satisfies_robust_discretization_condition",
]
# The jerk-limited bounds (state ``q, dq, ddq_prev``).
__all__ += [
    "JerkAccBounds",
    "JerkAccBoundsCalculator",
    "JerkConstraint",
    "is_jerk_viable",
    "jerk_acc_bounds",
    "jerk_acc_bounds_with_info",
    "satisfies_jerk_discretization_condition",
]
# The velocity bounds (state ``q, dq_prev``: the next velocity command of a joint integrated
# as ``q + dt v``).
__all__ += [
    "VelocityBounds",
    "VelocityBoundsCalculator",
    "is_velocity_viable",
    "satisfies_velocity_discretization_condition",
    "velocity_bounds",
    "velocity_bounds_with_info",
]
# The errors and the warning.
__all__ += [
    "BoundsError",
    "ConditionWarning",
    "EmptyRobustKernelError",
    "InvalidErrorBoundsError",
    "InvalidLimitsError",
    "InvalidOutputError",
    "InvalidStateError",
    "InvalidTimeStepError",
]
