"""Algorithm 3 (Compute Joint Acceleration Bounds): the exact solution of problem (12).

The bounds are the tightest of four constraints, in the paper's order:
``POSITION`` (Algorithm 1), ``VELOCITY`` (eq. (23)), ``VIABILITY`` (Algorithm 2) and
``ACCELERATION`` (``ddq_min <= a <= ddq_max``). Under condition (11), (12) equals the
infinite-horizon problem (4). The arithmetic is the compiled kernel of :mod:`core.kernel`;
its calculator is the skeleton of :mod:`core.calculator`, which normalises the
inputs, checks or allocates the outputs and raises the errors.

Empty intervals
---------------
For states inside ``V`` the interval is never empty in exact arithmetic, but it shrinks to
one point on the boundary of ``Vc`` (where rounding can make it empty by an ulp), and a
state outside ``V`` (a disturbance, a model error, or a limit violated already) has no
feasible acceleration at all. A QP cannot take ``lb > ub``, so wherever the computed
interval is empty :func:`resolve_empty_intervals` replaces it by the single point

    a* = (clip(lb) + clip(ub)) / 2,

where ``clip`` projects onto ``[ddq_min, ddq_max]``. The acceleration limit always holds
(an actuator saturates); in the usual case, one kinematic bound pushed beyond the
acceleration limit by the limit the joint is heading to, both projections are the same
acceleration limit and ``a*`` is full braking away from that limit; on the boundary of
``Vc`` it is the exact one-point interval. :func:`acc_bounds_with_info` reports per joint
where the policy was applied (``AccBounds.repaired``, and ``AccBounds.conflict`` where both
sides bind). The output is finite for every
finite input. The rule needs nothing but ``(lb, ub)``, so controllers apply the same one to
heuristics that return incompatible bounds.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
import numpy.typing as npt

from core.calculator import AccBounds, BoundsCalculator, calculator_cache
from core.inputs import drivers, flat
from core.kernel.layout import ALGORITHM_3, SETTLE
from core.limits import FloatArray, JointLimits, check_settle, check_time_step, refuse_jerk_limits
from core.nominal.viability import satisfies_discretization_condition
from core.units import kernel_table


class Constraint(IntEnum):
    """The constraints of problem (12), indexed as in Algorithm 3."""

    POSITION = 0
    VELOCITY = 1
    VIABILITY = 2
    ACCELERATION = 3


def resolve_empty_intervals(
    lb: npt.ArrayLike, ub: npt.ArrayLike, ddq_min: npt.ArrayLike, ddq_max: npt.ArrayLike
) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """The module's policy: replace each empty interval by ``(clip(lb) + clip(ub)) / 2``.

    Args:
        lb, ub: Bounds, possibly with ``lb > ub``.
        ddq_min, ddq_max: The acceleration limits ``clip`` projects onto (broadcastable).

    Returns:
        ``(lb, ub, empty)`` with ``lb <= ub`` everywhere and ``empty`` the mask of the
        intervals that were replaced; non-empty intervals are returned unchanged.
    """
    arrays = np.broadcast_arrays(
        *(np.asarray(x, dtype=np.float64) for x in (lb, ub, ddq_min, ddq_max))
    )
    shape = arrays[0].shape
    inputs = [np.array(x, dtype=np.float64, order="C").reshape(-1) for x in arrays]
    out_lb, out_ub = np.empty(shape), np.empty(shape)
    empty = np.empty(shape, dtype=bool)
    drivers().fill_resolved(*inputs, flat(out_lb), flat(out_ub), flat(empty))
    return out_lb, out_ub, empty


class AccBoundsCalculator(BoundsCalculator[AccBounds]):
    """Algorithm 3 for fixed limits and time step: the controller's entry point.

    ``AccBoundsCalculator(limits, dt)(q, dq)`` equals ``acc_bounds(q, dq, limits, dt)`` and
    ``with_info(q, dq)`` equals ``acc_bounds_with_info`` (an :class:`AccBounds`, rows indexed
    by :class:`Constraint`). Building it prepares the limit table of the compiled kernel (and
    compiles the kernel, or loads it from the disk cache, on the first use in a process).
    ``calculator(q, dq, out=(lb, ub))`` writes into
    preallocated arrays and allocates nothing. Batches of at least ``PARALLEL_MIN_SIZE``
    joint-states (:mod:`core.kernel.batch`) are split over threads; results do not depend
    on the number of threads. The call and its ``out=`` and ``repaired=`` rules are those of
    every calculator (:mod:`core.calculator`). Limits that fail condition (11) for ``dt``
    give a :class:`~core.exceptions.ConditionWarning` naming the joints.

    ``settle=True`` gives the settling bounds instead (docs/settling_bounds.md): Algorithm 2
    replaced by the states that can stop at rest *at a sample* without reversing, so that a
    controller saturating the interval comes to rest at the limit instead of chattering
    around it. The interval lies inside Algorithm 3's and differs from it only in a layer of
    about ``|ddq_min| dt^2 / 8`` in position at the boundary of the viability kernel.
    ``settle=False`` is Algorithm 3 bit for bit.

    Raises:
        InvalidLimitsError: ``field="dddq_max"`` for limits with a finite jerk limit, which
            Algorithm 3 would ignore (:func:`core.limits.refuse_jerk_limits`): use
            :class:`core.JerkAccBoundsCalculator`, or ``limits.without_jerk_limits()`` to
            ignore the jerk limit on purpose. The function forms raise the same.
    """

    RESULT = AccBounds

    def __init__(self, limits: JointLimits, dt: float, *, settle: bool = False) -> None:
        dt = check_time_step(dt)
        refuse_jerk_limits(limits, "Algorithm 3 (core.acc_bounds, core.AccBoundsCalculator)")
        self.settle = check_settle(settle)
        method = SETTLE if self.settle else ALGORITHM_3
        super().__init__(limits, dt, kernel_table(limits, dt), method)
        condition = "condition (11) (satisfies_discretization_condition)"
        self.warn_outside_condition(condition, satisfies_discretization_condition, limits, dt)


_calculator = calculator_cache(AccBoundsCalculator)


def acc_bounds(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    limits: JointLimits,
    dt: float,
    *,
    settle: bool = False,
) -> tuple[FloatArray, FloatArray]:
    """Algorithm 3: the exact interval of accelerations solving problem (12) (and (4) under (11)).

    Args:
        q: Joint positions, shape ``(*batch, n)`` or broadcastable to it.
        dq: Joint velocities, broadcastable with ``q``.
        limits: The joint limits (``n`` joints).
        dt: Control time step (a larger multiple gives the paper's smoother variant).
        settle: The settling bounds (see :class:`AccBoundsCalculator`) instead of the
            exact ones.

    Returns:
        ``(lb, ub)``, finite, ``lb <= ub``; empty intervals follow the module's policy.

    Raises:
        ValueError: non-finite state, shapes that do not broadcast, or ``dt <= 0``;
            :class:`~core.exceptions.InvalidLimitsError` (``field="dddq_max"``) for limits
            with a finite jerk limit (see :class:`AccBoundsCalculator`).
    """
    return _calculator(limits, check_time_step(dt), settle=check_settle(settle))(q, dq)


def acc_bounds_with_info(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    limits: JointLimits,
    dt: float,
    *,
    settle: bool = False,
) -> AccBounds:
    """:func:`acc_bounds` with the per-constraint bounds, the repairs and the conflicts
    (:class:`AccBounds`, rows indexed by :class:`Constraint`).

    With ``settle=True`` the ``VIABILITY`` row holds the settling bound.
    """
    calculator = _calculator(limits, check_time_step(dt), settle=check_settle(settle))
    return calculator.with_info(q, dq)
