"""Velocity bounds: the exact interval of velocity commands of a joint integrated as
``q_{k+1} = q_k + dt v_k`` (docs/velocity_bounds.md).

The command ``v_k`` is held over step ``k`` (the position is linear within the step, so the
samples suffice), ``|v_k| <= dq_max``, ``ddq_min dt <= v_k - v_{k-1} <= ddq_max dt`` with
``v_{-1} = dq_prev`` the last command, and ``q_min <= q_k <= q_max`` for every ``k >= 1``. The
state of a joint is ``(q, dq_prev)``; the limits are a :class:`~core.JointLimits` as for
Algorithm 3 (``ddq_min``, ``ddq_max`` bound the change of the command per step divided by
``dt``; a finite ``dddq_max`` is refused). The bounds are, eq. (V6),

    ub = min(R_up, dq_max, S^-1(R_up), dq_prev + h_u),
    lb = max(-R_lo, -dq_max, -S_u^-1(R_lo), dq_prev - h_d),

with ``R_up = (q_max - q) / dt``, ``R_lo = (q - q_min) / dt``, ``h_d = -ddq_min dt``,
``h_u = ddq_max dt`` and ``S^-1`` the largest first command whose braking ramp stays inside
the limit, eq. (V3), evaluated with one square root, eq. (V4). The rows of
:class:`VelocityBounds` are :class:`core.Constraint`'s, one derivative lower: ``POSITION`` the
one-step box ``R``, ``VELOCITY`` ``+-dq_max``, ``VIABILITY`` the braking ramp ``S^-1(R)``,
``ACCELERATION`` the command-change window.

The interval is exact without a discretization condition (docs/velocity_bounds.md,
"Exactness"): every command in it is saved by braking to rest, on its own side, and rest is
invariant. A controller saturating ``ub`` follows the braking ramp and comes to rest at
``q_max`` in finitely many steps: no chattering, so the model has no settling variant. With
``ddq_max, -ddq_min -> inf`` the bounds are the one-step position and velocity boxes.

Empty intervals
---------------
Where the interval is empty (the state is outside the viability set: no continuation meets
every limit, or rounding on its boundary) it becomes the point ``(clip(lb) + clip(ub)) / 2``,
``clip`` the projection onto the command-change window ``[dq_prev - h_d, dq_prev + h_u]``: the
command change always holds, and in the usual case (one side pushed beyond the window) the
point is full braking, ``dq_prev - h_d`` toward ``q_max``. ``VelocityBounds.repaired`` flags
these states (``conflict`` those where both sides bind inside the window). The output is
finite for every finite input.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy.typing as npt

from core.calculator import AccBounds, BoundsCalculator, KernelEntries, calculator_cache
from core.kernel.layout import VELOCITY
from core.limits import FloatArray, JointLimits, check_time_step, refuse_jerk_limits
from core.units import kernel_table

__all__ = [
    "VelocityBounds",
    "VelocityBoundsCalculator",
    "velocity_bounds",
    "velocity_bounds_with_info",
]


@dataclass(frozen=True)
class VelocityBounds(AccBounds):
    """The velocity bounds with their intermediate results.

    Attributes:
        lb: Final lower bounds on the next velocity command, shape ``(*batch, n)``; finite,
            ``lb <= ub``, inside the command-change window.
        ub: Final upper bounds.
        lower: Per-constraint lower bounds, shape ``(4, *batch, n)``, indexed by
            :class:`core.Constraint` (module docstring: the rows one derivative lower).
        upper: Per-constraint upper bounds, same layout.
        repaired: Where the interval was empty and the module's policy applied.
        conflict: Where it was repaired with both sides binding inside the window.
    """


def velocity_entries() -> KernelEntries:
    """The entries of :mod:`core.velocity.kernel`, imported (with numba) on first use."""
    from core.velocity import kernel

    return KernelEntries(
        kernel.fill_velocity_state,
        kernel.fill_velocity_bounds,
        kernel.fill_velocity_terms,
        kernel.fill_velocity_flagged_state,
    )


class VelocityBoundsCalculator(BoundsCalculator[VelocityBounds]):
    """The velocity bounds for fixed limits and time step: the controller's entry point.

    ``VelocityBoundsCalculator(limits, dt)(q, dq_prev)`` equals ``velocity_bounds(q, dq_prev,
    limits, dt)`` and ``with_info(q, dq_prev)`` equals ``velocity_bounds_with_info`` (a
    :class:`VelocityBounds`). It is a calculator of :mod:`core.calculator` with the state
    ``(q, dq_prev)``: one state of float64 arrays takes the short path, ``out=(lb, ub)`` writes
    into the caller's arrays or raises :class:`~core.exceptions.InvalidOutputError`,
    ``repaired=mask`` writes the repairs; batches run on one thread. No limits warn: the
    bounds are exact for every limits and time step.

    Raises:
        InvalidLimitsError: ``field="dddq_max"`` for limits with a finite jerk limit
            (:func:`core.limits.refuse_jerk_limits`), and limits outside the kernel's domain
            (:mod:`core.units`).
    """

    STATE = ("q", "dq_prev")
    RESULT = VelocityBounds

    def __init__(self, limits: JointLimits, dt: float) -> None:
        dt = check_time_step(dt)
        refuse_jerk_limits(
            limits, "the velocity bounds (core.velocity_bounds, core.VelocityBoundsCalculator)"
        )
        super().__init__(limits, dt, kernel_table(limits, dt), VELOCITY, velocity_entries())


_calculator = calculator_cache(VelocityBoundsCalculator)


def velocity_bounds(
    q: npt.ArrayLike, dq_prev: npt.ArrayLike, limits: JointLimits, dt: float
) -> tuple[FloatArray, FloatArray]:
    """The exact interval of the next velocity command, eq. (V6).

    Args:
        q: Joint positions, shape ``(*batch, n)`` or broadcastable to it.
        dq_prev: The last velocity command (held over the last step), broadcastable with ``q``.
        limits: The joint limits; ``ddq_min``, ``ddq_max`` bound the change of the command per
            step divided by ``dt``.
        dt: Control time step.

    Returns:
        ``(lb, ub)``: finite, ``lb <= ub``, inside ``[dq_prev + ddq_min dt, dq_prev + ddq_max
        dt]``; empty intervals follow the module's policy.

    Raises:
        ValueError: non-finite state, shapes that do not broadcast, ``dt <= 0``, limits with a
            finite ``dddq_max`` or outside the kernel's domain
            (:class:`~core.exceptions.InvalidLimitsError`).
    """
    return _calculator(limits, check_time_step(dt))(q, dq_prev)


def velocity_bounds_with_info(
    q: npt.ArrayLike, dq_prev: npt.ArrayLike, limits: JointLimits, dt: float
) -> VelocityBounds:
    """:func:`velocity_bounds` with the per-constraint bounds, the repairs and the conflicts
    (:class:`VelocityBounds`, rows indexed by :class:`core.Constraint`)."""
    return _calculator(limits, check_time_step(dt)).with_info(q, dq_prev)
