"""Robust acceleration bounds: problem (12) for every error allowed by :class:`ErrorBounds`.

The command ``a`` must be safe for every true state in the estimation box around
``(q_hat, dq_hat)`` and every acceleration error ``|e(t)| <= E`` over the step. Every
constraint of (12) that comes from ``q_max`` (the positions over the step (13), the next
velocity (23), the next state's viability (24)) is monotone: it only gets harder when
``a``, ``e``, ``q`` or ``dq`` grow, and a constant ``e = +E`` maximises the position and the
velocity at every instant at once (both are integrals of ``e`` with non-negative
weights). So the worst case of the upper side is the single corner ``(q_hat + eq,
dq_hat + edq)`` driven by ``a + E``, the lower side is its mirror, and the next state must
lie in the robust kernel ``K_E`` (:mod:`core.robust.viability`), whose braking is
``|ddq_min| - E`` toward ``q_max``. In the side frame of :mod:`core.kernel`:

    bound = min(Alg. 1 (19)-(20), eq. (23), Alg. 2 with brake - E)(d - eq, v + edq) - E,

then ``min(bound, acc)``: the command itself respects ``[ddq_min, ddq_max]``. With all
errors zero this is Algorithm 3, bit for bit. The arithmetic is the compiled kernel of
the joint loop of Algorithm 3 with the one-side bounds of :mod:`core.robust.kernel`. Empty
intervals follow the policy of :func:`core.resolve_empty_intervals`; where only one side is
violated the policy is full braking away from that limit, which keeps the true state in
``K_E``; the result of ``with_info`` tells the repairs where both sides bind
(``conflict``), the only ones without that guarantee.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core.calculator import AccBounds, BoundsCalculator, calculator_cache
from core.kernel.layout import ACC_ERROR, DQ_ERROR, ROBUST
from core.limits import FloatArray, JointLimits, check_time_step, refuse_jerk_limits
from core.robust.errors import ErrorBounds
from core.robust.viability import check_robust_kernel, satisfies_robust_discretization_condition
from core.units import FROM_ACCELERATION, TO_POSITION, TO_VELOCITY, kernel_table


@dataclass(frozen=True)
class RobustAccBounds(AccBounds):
    """The robust bounds with their intermediate results: the fields of :class:`AccBounds`,
    rows indexed by :class:`core.Constraint`. ``conflict`` marks the repairs where safety is
    not guaranteed (both sides bind)."""


def _to_kernel_units(error: FloatArray, factor: FloatArray) -> FloatArray:
    """``error * factor`` (a power of two, exact), with a positive error that would underflow
    kept as the smallest positive float: an error is never rounded away."""
    scaled = error * factor
    return np.where((scaled == 0.0) & (error > 0.0), 5e-324, scaled)


def robust_table(table: FloatArray, errors: ErrorBounds) -> FloatArray:
    """``table`` (of :func:`core.units.kernel_table`, ``(9, n)``) with the three error rows.

    The rows ``ACC_ERROR``, ``Q_ERROR``, ``DQ_ERROR`` of :mod:`core.kernel.layout` hold ``E``,
    ``eq`` and ``edq`` in the kernel's units. A zero velocity error is stored as ``-0.0``:
    adding it is the exact identity (adding ``+0.0`` would turn a velocity of ``-0.0`` into
    ``+0.0``), so zero errors reproduce Algorithm 3 bit for bit.
    """
    acc_error, q_error, dq_error = errors.per_joint(table.shape[1])
    with np.errstate(under="ignore"):
        rows = [
            _to_kernel_units(acc_error, 1.0 / table[FROM_ACCELERATION]),
            _to_kernel_units(q_error, table[TO_POSITION]),
            _to_kernel_units(dq_error, table[TO_VELOCITY]),
        ]
    dq_row = DQ_ERROR - ACC_ERROR
    rows[dq_row] = np.where(rows[dq_row] > 0.0, rows[dq_row], -0.0)
    return np.ascontiguousarray(np.concatenate([table, np.stack(rows)]), dtype=np.float64)


class RobustAccBoundsCalculator(BoundsCalculator[RobustAccBounds]):
    """Robust bounds for fixed limits, time step and errors: the controller's entry point.

    ``RobustAccBoundsCalculator(limits, dt, errors)(q_hat, dq_hat)`` equals
    ``robust_acc_bounds(q_hat, dq_hat, limits, dt, errors)`` and ``with_info(q_hat, dq_hat)``
    equals ``robust_acc_bounds_with_info`` (a :class:`RobustAccBounds`). Building it checks that the
    robust kernel is not empty and prepares the table of the compiled kernel
    (:func:`robust_table`); the call, ``out=(lb, ub)`` and the threads for large batches
    are those of every calculator (:mod:`core.calculator`), as for
    :class:`core.AccBoundsCalculator`.

    Limits and errors that fail the robust condition
    (:func:`core.satisfies_robust_discretization_condition`) give a
    :class:`~core.exceptions.ConditionWarning` naming the joints (:meth:`with_errors`, made for
    every step, checks the robust kernel but does not warn).

    Raises:
        EmptyRobustKernelError: where no measured state admits a robust interval
            (:func:`core.robust.viability.empty_kernel_reasons`).
        InvalidLimitsError: ``field="dddq_max"`` for limits with a finite jerk limit, which
            the robust bounds would ignore (:func:`core.limits.refuse_jerk_limits`).
    """

    RESULT = RobustAccBounds

    def __init__(self, limits: JointLimits, dt: float, errors: ErrorBounds) -> None:
        dt = check_time_step(dt)
        model = "the robust bounds (core.robust_acc_bounds, core.RobustAccBoundsCalculator)"
        refuse_jerk_limits(limits, model)
        # The kernel's domain first (InvalidLimitsError), then the robust kernel.
        nominal = kernel_table(limits, dt)
        super().__init__(limits, dt, robust_table(nominal, errors), ROBUST)
        check_robust_kernel(limits, dt, errors)
        self.errors = errors
        condition = "the robust condition (satisfies_robust_discretization_condition)"
        satisfies = satisfies_robust_discretization_condition
        self.warn_outside_condition(condition, satisfies, limits, dt, errors)

    def with_errors(self, errors: ErrorBounds) -> RobustAccBoundsCalculator:
        """This calculator for other errors, the same limits and time step.

        For an error model evaluated at every step (a controller's ``E(q, dq)``): only what
        depends on the errors is computed (the error rows of the table and the check of the
        robust kernel, which raises as the constructor does); ``self`` is returned for
        errors equal to its own.
        """
        if errors == self.errors:
            return self
        table = robust_table(self._table[:ACC_ERROR], errors)
        check_robust_kernel(self.limits, self.dt, errors)
        other = copy.copy(self)
        other._table, other.errors = table, errors
        return other


_calculator = calculator_cache(RobustAccBoundsCalculator)


def robust_acc_bounds(
    q_hat: npt.ArrayLike, dq_hat: npt.ArrayLike, limits: JointLimits, dt: float, errors: ErrorBounds
) -> tuple[FloatArray, FloatArray]:
    """Robust problem (12): the accelerations safe for every error within ``errors``.

    Args:
        q_hat, dq_hat: Measured joint positions and velocities, broadcast like
            :func:`core.acc_bounds` (leading batch axes, joint axis last).
        limits: The joint limits.
        dt: Control time step.
        errors: Bounds on the acceleration error over the step and on the estimation error.

    Returns:
        ``(lb, ub)``, finite, ``lb <= ub``, with the empty-interval policy of
        :func:`core.resolve_empty_intervals`; all errors zero gives ``acc_bounds`` exactly.

    Raises:
        ValueError: bad state or ``dt``; :class:`EmptyRobustKernelError` where no measured
            state admits a robust interval; :class:`~core.exceptions.InvalidLimitsError`
            (``field="dddq_max"``) for limits with a finite jerk limit.
    """
    return _calculator(limits, check_time_step(dt), errors)(q_hat, dq_hat)


def robust_acc_bounds_with_info(
    q_hat: npt.ArrayLike, dq_hat: npt.ArrayLike, limits: JointLimits, dt: float, errors: ErrorBounds
) -> RobustAccBounds:
    """:func:`robust_acc_bounds` with per-constraint bounds, repairs and conflicts."""
    return _calculator(limits, check_time_step(dt), errors).with_info(q_hat, dq_hat)


def is_robust_viable(
    q_hat: npt.ArrayLike, dq_hat: npt.ArrayLike, limits: JointLimits, dt: float, errors: ErrorBounds
) -> npt.NDArray[np.bool_]:
    """Whether the interval of :func:`robust_acc_bounds` is non-empty (no repair was needed):
    some command is safe for every error within ``errors``. The shape of
    :func:`core.is_viable` and :func:`core.is_jerk_viable`."""
    return ~robust_acc_bounds_with_info(q_hat, dq_hat, limits, dt, errors).repaired
