"""Jerk-limited acceleration bounds: the exact interval of commands under a jerk limit.

The model is the paper's plus one limit (docs/jerk_bounds.md): the command ``a_k`` is held
over step ``k`` (positions in continuous time, velocities at the samples) and its change per
step is bounded, ``|a_k - a_{k-1}| <= s = dddq_max dt``. The state of a joint is
``(q, dq, ddq_prev)``. A command ``a_0`` is admissible toward ``q_max`` iff *greedy braking*
``a_k = max(a_{k-1} - s, ddq_min)`` keeps

* ``q(t) <= q_max`` on step 0 (Algorithm 1, ``POSITION``),
* every sampled velocity ``<= dq_max`` (``PEAK_VELOCITY``; eq. (23) for one step),
* the peak position, in continuous time, ``<= q_max`` (``PEAK_POSITION``; Algorithm 2 when
  the ramp to ``ddq_min`` takes one step),

and it lies in the jerk window ``[ddq_prev - s, ddq_prev + s]`` (``WINDOW``) and the
acceleration limits (``ACCELERATION``). The lower side is the mirror. Each bound is found in
O(1) per joint and side (:mod:`core.jerk.kernel.sides`). Under
:func:`satisfies_jerk_discretization_condition` the intersection of the two sides is the
exact interval (docs/jerk_bounds.md says what is proved).

With ``dddq_max = inf`` the bounds are those of :func:`core.acc_bounds`, bit for bit.

A velocity envelope (``JointLimits(..., velocity_envelope=)``, :mod:`core.envelope`) adds one
constraint at the samples, ``lower(q_k) <= v_k <= upper(q_k)`` (docs/velocity_envelope.md):
its ``min(V, .)`` layer narrows ``dq_max`` to ``V - margin`` and its square-root layer bounds
the command on each side (:mod:`core.jerk.kernel.envelope`), in the ``PEAK_VELOCITY`` rows.
The settling bounds refuse an envelope.

``settle=True`` gives the settling bounds (docs/settling_bounds_jerk.md): the commands from
which the joint can still come to rest inside its limits with a stop that ends *at rest at
a sample without reversing* (``dq = 0`` and ``|ddq| <= dddq_max dt``, so that the command 0
is jerk-admissible next). Saturating them brings a joint to rest at its limit with zero
acceleration, where the exact bounds' boundary stop ends braking at ``ddq_min`` and a
controller pushing toward the limit oscillates. The interval lies inside the exact one; the
``PEAK_POSITION`` row holds the settling bound. With ``dddq_max = inf`` they are
``acc_bounds(..., settle=True)``'s bit for bit; ``settle=False`` is the exact bounds.

Empty intervals
---------------
Where the interval is empty (no jerk-feasible continuation exists, or rounding on its
boundary) it becomes the point ``(clip(lb) + clip(ub)) / 2``, ``clip`` the projection onto
the jerk window within the acceleration limits: the command always respects the jerk and
acceleration limits, and where one side binds it is the strongest braking the jerk limit
allows (the end of the window). ``ddq_prev`` beyond an acceleration limit by more than ``s``
leaves no command in both; that limit is then returned. ``JerkAccBounds.repaired`` flags
these states (``conflict`` those where both sides bind inside a non-empty window), and
:func:`is_jerk_viable` is its negation.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
import numpy.typing as npt

from core.calculator import AccBounds, BoundsCalculator, KernelEntries, calculator_cache
from core.jerk.condition import satisfies_jerk_discretization_condition
from core.jerk.table import constant_velocity_limits, jerk_kernel_table
from core.kernel.layout import JERK_ENVELOPE, JERK_LIMITED, JERK_SETTLE
from core.limits import (
    FloatArray,
    JointLimits,
    check_settle,
    check_time_step,
    refuse_velocity_envelope,
)

__all__ = [
    "JerkAccBounds",
    "JerkAccBoundsCalculator",
    "JerkConstraint",
    "is_jerk_viable",
    "jerk_acc_bounds",
    "jerk_acc_bounds_with_info",
    "satisfies_jerk_discretization_condition",
]


class JerkConstraint(IntEnum):
    """The constraints of the jerk-limited bounds, the rows of :class:`JerkAccBounds`."""

    WINDOW = 0
    ACCELERATION = 1
    POSITION = 2
    PEAK_VELOCITY = 3
    PEAK_POSITION = 4


@dataclass(frozen=True)
class JerkAccBounds(AccBounds):
    """The jerk-limited bounds with their intermediate results.

    Attributes:
        lb: Final lower bounds, shape ``(*batch, n)``; finite, ``lb <= ub``, inside the jerk
            window and the acceleration limits.
        ub: Final upper bounds.
        lower: Per-constraint lower bounds, shape ``(5, *batch, n)``, indexed by
            :class:`JerkConstraint`. ``PEAK_POSITION`` is computed inside the jerk window:
            in ``upper``, ``+inf`` where it admits the whole window and ``-inf`` where it
            admits none of it (mirrored in ``lower``). Infinite jerk limits give an
            infinite window.
        upper: Per-constraint upper bounds, same layout.
        repaired: Where the interval was empty and the module's policy applied.
        conflict: Where it was repaired with both sides binding inside a non-empty jerk
            window (each side's kinematic bound tighter than the window within the
            acceleration limits).

    :class:`~core.AccBounds` with five rows instead of four; ``active_lower`` and
    ``active_upper`` index :class:`JerkConstraint`.
    """


def jerk_entries() -> KernelEntries:
    """The entries of :mod:`core.jerk.kernel.batch`, imported (with numba) on first use."""
    from core.jerk.kernel import batch as jerk_batch

    return KernelEntries(
        jerk_batch.fill_jerk_state,
        jerk_batch.fill_jerk_bounds,
        jerk_batch.fill_jerk_terms,
        jerk_batch.fill_jerk_flagged_state,
    )


class JerkAccBoundsCalculator(BoundsCalculator[JerkAccBounds]):
    """The jerk-limited bounds for fixed limits and time step: the controller's entry point.

    ``JerkAccBoundsCalculator(limits, dt)(q, dq, ddq_prev)`` equals
    ``jerk_acc_bounds(q, dq, ddq_prev, limits, dt)`` and ``with_info(q, dq, ddq_prev)``
    equals ``jerk_acc_bounds_with_info`` (a :class:`JerkAccBounds`). It is a
    calculator of :mod:`core.calculator` with the state ``(q, dq, ddq_prev)``: one state of
    float64 arrays takes the short path, ``out=(lb, ub)`` writes into the caller's arrays or
    raises :class:`~core.exceptions.InvalidOutputError` (they must not share memory with
    ``q``, ``dq``, ``ddq_prev`` or each other), ``repaired=mask`` writes the repairs; batches
    run on one thread (:mod:`core.jerk.kernel.batch`). Limits that fail the jerk condition
    (:func:`satisfies_jerk_discretization_condition`) give a
    :class:`~core.exceptions.ConditionWarning` naming the joints (for limits with a velocity
    envelope, those of :func:`~core.jerk.table.constant_velocity_limits`). ``settle=True``
    gives the settling bounds (see :mod:`core.jerk.bounds`), which refuse a velocity envelope
    (:class:`~core.exceptions.InvalidLimitsError`).
    """

    STATE = ("q", "dq", "ddq_prev")
    TERM_ROWS = len(JerkConstraint)
    RESULT = JerkAccBounds

    def __init__(self, limits: JointLimits, dt: float, *, settle: bool = False) -> None:
        dt = check_time_step(dt)
        self.settle = check_settle(settle)
        envelope = limits.velocity_envelope is not None
        if self.settle:
            refuse_velocity_envelope(
                limits, "the settling jerk bounds (settle=True)", "the exact ones (settle=False)"
            )
        table = jerk_kernel_table(limits, dt)
        method = JERK_SETTLE if self.settle else JERK_ENVELOPE if envelope else JERK_LIMITED
        super().__init__(limits, dt, table, method, jerk_entries())
        condition = "the jerk condition (satisfies_jerk_discretization_condition)"
        satisfies = satisfies_jerk_discretization_condition
        constant = constant_velocity_limits(limits) if envelope else limits
        self.warn_outside_condition(condition, satisfies, constant, dt)


_calculator = calculator_cache(JerkAccBoundsCalculator)


def jerk_acc_bounds(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    ddq_prev: npt.ArrayLike,
    limits: JointLimits,
    dt: float,
    *,
    settle: bool = False,
) -> tuple[FloatArray, FloatArray]:
    """The exact interval of commands under position, velocity, acceleration and jerk limits.

    Args:
        q, dq: Joint positions and velocities, shape ``(*batch, n)`` or broadcastable.
        ddq_prev: The previous command (the acceleration held over the last step).
        limits: The joint limits, with ``dddq_max`` (``inf``: Algorithm 3) and an optional
            velocity envelope (refused with ``settle``).
        dt: Control time step.
        settle: The settling bounds (see :mod:`core.jerk.bounds`) instead of the exact ones.

    Returns:
        ``(lb, ub)``: finite, ``lb <= ub``, inside the jerk window and the acceleration
        limits; empty intervals follow the module's policy.

    Raises:
        ValueError: non-finite state, shapes that do not broadcast, ``dt <= 0``, limits
            outside the kernel's domain (:mod:`core.jerk.table`), or a velocity envelope with
            ``settle`` (:class:`~core.exceptions.InvalidLimitsError`).
        TypeError: ``settle`` not a boolean.
    """
    return _calculator(limits, check_time_step(dt), settle=check_settle(settle))(q, dq, ddq_prev)


def jerk_acc_bounds_with_info(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    ddq_prev: npt.ArrayLike,
    limits: JointLimits,
    dt: float,
    *,
    settle: bool = False,
) -> JerkAccBounds:
    """:func:`jerk_acc_bounds` with the per-constraint bounds, the repairs and the conflicts
    (:class:`JerkAccBounds`).

    With ``settle=True`` the ``PEAK_POSITION`` row holds the settling bound; with a velocity
    envelope the ``PEAK_VELOCITY`` rows hold its bounds too.
    """
    calculator = _calculator(limits, check_time_step(dt), settle=check_settle(settle))
    return calculator.with_info(q, dq, ddq_prev)


def is_jerk_viable(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    ddq_prev: npt.ArrayLike,
    limits: JointLimits,
    dt: float,
) -> npt.NDArray[np.bool_]:
    """Whether the interval of :func:`jerk_acc_bounds` is non-empty (no repair was needed).

    Under :func:`satisfies_jerk_discretization_condition` this is membership of the jerk
    viability kernel: some command sequence meets every limit forever.
    """
    return ~jerk_acc_bounds_with_info(q, dq, ddq_prev, limits, dt).repaired
