"""The bounds models of the package, and what each one provides: one registry.

A bounds model is an interval of admissible accelerations for a state of each joint under
some limits and time step: Algorithm 3 (``nominal``), the robust bounds (``robust``,
docs/robust_bounds.md), the jerk-limited bounds (``jerk``, docs/jerk_bounds.md) and, one
derivative lower, the interval of velocity commands of a velocity-commanded joint
(``velocity``, docs/velocity_bounds.md). Every model has the same shape, which
:class:`BoundsModel` names:

* the state, the arrays each call takes first (``q, dq``; the jerk-limited bounds add the
  previous command ``ddq_prev``; the velocity bounds take ``q, dq_prev``, the last command),
  and the model's parameters, which follow ``limits, dt`` (the robust bounds' ``errors``);
* the fields of :class:`~core.JointLimits` it honours: given a finite limit it does not
  honour (a jerk limit to Algorithm 3), it raises :class:`~core.InvalidLimitsError` naming
  the field;
* the trio ``bounds(*state, limits, dt, *parameters) -> (lb, ub)``, ``bounds_with_info``
  (same arguments, an :class:`~core.AccBounds` of the model's ``result`` type, its rows the
  model's ``constraint``) and the calculator ``calculator(limits, dt, *parameters)``, a
  :class:`core.calculator.BoundsCalculator` called with the state (``out=``, ``repaired=``,
  ``.with_info``);
* the viability predicate ``is_viable(*state, limits, dt, *parameters)`` and the
  discretization condition ``satisfies_condition(limits, dt, *parameters)`` (per joint)
  under which the bounds are exact;
* whether the trio takes ``settle=`` (the settling bounds, docs/settling_bounds.md);
* the command the bounds bound: the acceleration, or the velocity (the velocity model's
  names drop the ``acc_``: ``velocity_bounds``, ``VelocityBoundsCalculator``).

:data:`MODELS` lists them; tests/core/test_model_contract.py runs one contract suite over
every model it lists and checks that each provides all of the above. A new model adds its
modules and one entry here (docs/adding_a_model.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

from core.calculator import AccBounds, BoundsCalculator
from core.jerk.bounds import (
    JerkAccBounds,
    JerkAccBoundsCalculator,
    JerkConstraint,
    is_jerk_viable,
    jerk_acc_bounds,
    jerk_acc_bounds_with_info,
    satisfies_jerk_discretization_condition,
)
from core.nominal.acceleration_bounds import (
    AccBoundsCalculator,
    Constraint,
    acc_bounds,
    acc_bounds_with_info,
)
from core.nominal.viability import is_viable, satisfies_discretization_condition
from core.robust.bounds import (
    RobustAccBounds,
    RobustAccBoundsCalculator,
    is_robust_viable,
    robust_acc_bounds,
    robust_acc_bounds_with_info,
)
from core.robust.viability import satisfies_robust_discretization_condition
from core.velocity.bounds import (
    VelocityBounds,
    VelocityBoundsCalculator,
    velocity_bounds,
    velocity_bounds_with_info,
)
from core.velocity.viability import (
    is_velocity_viable,
    satisfies_velocity_discretization_condition,
)

#: The fields of :class:`~core.JointLimits` every model honours.
KINEMATIC_LIMITS = ("q_min", "q_max", "dq_max", "ddq_max", "ddq_min")


@dataclass(frozen=True)
class BoundsModel:
    """What a bounds model provides (module docstring).

    Attributes:
        name: The model's name in the registry.
        state: The names of the state arrays, in the order of the calls (the calculator's
            ``STATE``, as its errors name them).
        parameters: The names of the model's parameters, after ``limits, dt``.
        honours: The fields of :class:`~core.JointLimits` the bounds honour; a finite value
            of another field is refused.
        calculator: The calculator class, ``calculator(limits, dt, *parameters)``.
        bounds: ``bounds(*state, limits, dt, *parameters) -> (lb, ub)``.
        bounds_with_info: The same arguments, the model's ``result``.
        result: The type ``bounds_with_info`` and ``calculator.with_info`` return.
        constraint: The rows of the result's ``lower`` and ``upper``.
        is_viable: ``is_viable(*state, limits, dt, *parameters)``, per joint.
        satisfies_condition: ``satisfies_condition(limits, dt, *parameters)``, per joint.
        settle: Whether the trio takes ``settle=`` (the settling bounds).
        command: What the bounds bound: ``"acceleration"`` or ``"velocity"``.
    """

    name: str
    state: tuple[str, ...]
    parameters: tuple[str, ...]
    honours: tuple[str, ...]
    calculator: type[BoundsCalculator[Any]]
    bounds: Callable[..., tuple[Any, Any]]
    bounds_with_info: Callable[..., AccBounds]
    result: type[AccBounds]
    constraint: type[IntEnum]
    is_viable: Callable[..., Any]
    satisfies_condition: Callable[..., Any]
    settle: bool
    command: str = "acceleration"


NOMINAL = BoundsModel(
    name="nominal",
    state=("q", "dq"),
    parameters=(),
    honours=KINEMATIC_LIMITS,
    calculator=AccBoundsCalculator,
    bounds=acc_bounds,
    bounds_with_info=acc_bounds_with_info,
    result=AccBounds,
    constraint=Constraint,
    is_viable=is_viable,
    satisfies_condition=satisfies_discretization_condition,
    settle=True,
)

ROBUST = BoundsModel(
    name="robust",
    state=("q", "dq"),  # the measured state (q_hat, dq_hat)
    parameters=("errors",),
    honours=KINEMATIC_LIMITS,
    calculator=RobustAccBoundsCalculator,
    bounds=robust_acc_bounds,
    bounds_with_info=robust_acc_bounds_with_info,
    result=RobustAccBounds,
    constraint=Constraint,
    is_viable=is_robust_viable,
    satisfies_condition=satisfies_robust_discretization_condition,
    settle=False,
)

JERK = BoundsModel(
    name="jerk",
    state=("q", "dq", "ddq_prev"),
    parameters=(),
    honours=(*KINEMATIC_LIMITS, "dddq_max", "velocity_envelope"),
    calculator=JerkAccBoundsCalculator,
    bounds=jerk_acc_bounds,
    bounds_with_info=jerk_acc_bounds_with_info,
    result=JerkAccBounds,
    constraint=JerkConstraint,
    is_viable=is_jerk_viable,
    satisfies_condition=satisfies_jerk_discretization_condition,
    settle=True,
)

VELOCITY = BoundsModel(
    name="velocity",
    state=("q", "dq_prev"),
    parameters=(),
    honours=KINEMATIC_LIMITS,
    calculator=VelocityBoundsCalculator,
    bounds=velocity_bounds,
    bounds_with_info=velocity_bounds_with_info,
    result=VelocityBounds,
    constraint=Constraint,
    is_viable=is_velocity_viable,
    satisfies_condition=satisfies_velocity_discretization_condition,
    settle=False,
    command="velocity",
)

#: Every bounds model, by name.
MODELS: Mapping[str, BoundsModel] = {
    model.name: model for model in (NOMINAL, ROBUST, JERK, VELOCITY)
}
