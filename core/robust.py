"""Robust acceleration bounds: problem (12) for every error allowed by :class:`ErrorBounds`.

The command ``a`` must be safe for every true state in the estimation box around
``(q_hat, dq_hat)`` and every acceleration error ``|e(t)| <= E`` over the step. Every
constraint of (12) that comes from ``q_max`` (the positions over the step (13), the next
velocity (23), the next state's viability (24)) is monotone: it only gets harder when
``a``, ``e``, ``q`` or ``dq`` grow, and a constant ``e = +E`` maximises the position and the
velocity at every instant at once (both are integrals of ``e`` with non-negative
weights). So the worst case of the upper side is the single corner ``(q_hat + eq,
dq_hat + edq)`` driven by ``a + E``, the lower side is its mirror, and the next state must
lie in the robust kernel ``K_E`` (:mod:`core.robust_viability`), whose braking is
``|ddq_min| - E`` toward ``q_max``. In the side frame of :mod:`core.kernel`:

    bound = min(Alg. 1 (19)-(20), eq. (23), Alg. 2 with brake - E)(d - eq, v + edq) - E,

then ``min(bound, acc)``: the command itself respects ``[ddq_min, ddq_max]``. With all
errors zero this is Algorithm 3, bit for bit. The arithmetic is the compiled kernel of
:mod:`core.robust_sides`, built on the one-side functions of Algorithm 3. Empty
intervals follow the policy of :func:`core.resolve_empty_intervals`; where only one side is
violated the policy is full braking away from that limit, which keeps the true state in
``K_E``; :class:`RobustAccBounds` tells the repairs where both sides bind (``conflict``),
the only ones without that guarantee.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .acceleration_bounds import AccBounds
from .inputs import flat, kernel_state, output_pair, reject_output
from .limits import JointLimits, check_finite, check_time_step
from .robust_model import ErrorBounds
from .robust_viability import check_robust_kernel


@dataclass(frozen=True)
class RobustAccBounds(AccBounds):
    """The robust bounds with their intermediate results (layout of :class:`AccBounds`).

    Attributes:
        conflict: Where the interval was repaired with both sides binding (the lower bound
            above ``ddq_min`` and the upper one below ``ddq_max``): the only repairs that
            are not full braking away from one limit, where safety is not guaranteed.
    """

    conflict: np.ndarray


class RobustAccBoundsCalculator:
    """Robust bounds for fixed limits, time step and errors: the controller's entry point.

    ``RobustAccBoundsCalculator(limits, dt, errors)(q_hat, dq_hat)`` equals
    ``robust_acc_bounds(q_hat, dq_hat, limits, dt, errors)``. Building it checks that the
    robust kernel is not empty and prepares the table of the compiled kernel
    (:mod:`core.robust_sides`); ``calculator(q_hat, dq_hat, out=(lb, ub))`` writes into
    preallocated arrays, like :class:`core.AccBoundsCalculator`.

    Raises:
        EmptyRobustKernelError: where no measured state admits a robust interval
            (:func:`core.robust_viability.empty_kernel_reasons`).
    """

    def __init__(self, limits: JointLimits, dt: float, errors: ErrorBounds) -> None:
        from . import robust_sides

        self.limits = limits
        self.dt = check_time_step(dt)
        self.errors = errors
        check_robust_kernel(limits, self.dt, errors)
        self._fill = robust_sides.fill_robust_bounds
        self._fill_terms = robust_sides.fill_robust_terms
        self._table = robust_sides.robust_table(limits, *errors.per_joint(limits.n_joints))
        self._n = limits.n_joints

    def __call__(self, q_hat, dq_hat, *, out=None) -> tuple[np.ndarray, np.ndarray]:
        """Robust ``(lb, ub)``, each of shape ``broadcast(q_hat, dq_hat)``."""
        q, dq, shape = kernel_state(q_hat, dq_hat, self._n)
        if out is None:
            lb, ub = np.empty(shape), np.empty(shape)
        else:
            lb, ub = output_pair(out, shape)
        try:
            # One state, the controller's case, is flat already.
            flat_lb, flat_ub = (lb, ub) if len(shape) == 1 else (flat(lb), flat(ub))
            failure = self._fill(q, dq, self._table, self.dt, flat_lb, flat_ub)
        except TypeError as error:
            raise reject_output(error) from None
        if failure >= 0:
            check_finite(q.reshape(shape), dq.reshape(shape))
        return lb, ub

    def with_info(self, q_hat, dq_hat) -> RobustAccBounds:
        """The robust bounds with per-constraint bounds, repairs and conflicts."""
        q, dq, shape = kernel_state(q_hat, dq_hat, self._n)
        lb, ub = np.empty(shape), np.empty(shape)
        lower, upper = np.empty((4, *shape)), np.empty((4, *shape))
        repaired, conflict = np.empty(shape, dtype=bool), np.empty(shape, dtype=bool)
        failure = self._fill_terms(
            q,
            dq,
            self._table,
            self.dt,
            flat(lb),
            flat(ub),
            lower.reshape(4, -1),
            upper.reshape(4, -1),
            flat(repaired),
            flat(conflict),
        )
        if failure >= 0:
            check_finite(q.reshape(shape), dq.reshape(shape))
        return RobustAccBounds(lb, ub, lower, upper, repaired, conflict)


@lru_cache(maxsize=32)
def _calculator(limits: JointLimits, dt: float, errors: ErrorBounds) -> RobustAccBoundsCalculator:
    return RobustAccBoundsCalculator(limits, dt, errors)


def robust_acc_bounds(
    q_hat, dq_hat, limits: JointLimits, dt, errors: ErrorBounds
) -> tuple[np.ndarray, np.ndarray]:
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
            state admits a robust interval.
    """
    return _calculator(limits, check_time_step(dt), errors)(q_hat, dq_hat)


def robust_acc_bounds_with_info(q_hat, dq_hat, limits: JointLimits, dt, errors) -> RobustAccBounds:
    """:func:`robust_acc_bounds` with per-constraint bounds, repairs and conflicts."""
    return _calculator(limits, check_time_step(dt), errors).with_info(q_hat, dq_hat)
