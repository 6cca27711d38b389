"""Robust acceleration bounds: problem (12) for every error allowed by :class:`ErrorBounds`.

The command ``a`` must be safe for every true state in the estimation box around
``(q_hat, dq_hat)`` and every acceleration error ``|e(t)| <= E`` over the step. Every
constraint of (12) that comes from ``q_max`` (the positions over the step (13), the next
velocity (23), the next state's viability (24)) is monotone: it only gets harder when
``a``, ``e``, ``q`` or ``dq`` grow, and a constant ``e = +E`` maximises the position and the
velocity at every instant at once (both are integrals of ``e`` with non-negative
weights). So the worst case of the upper side is the single corner ``(q_hat + eq,
dq_hat + edq)`` driven by ``a + E``, the lower side is its mirror, and the next state must
lie in the robust kernel ``K_E`` (:mod:`core.robust_kernel`), whose braking is
``|ddq_min| - E`` toward ``q_max``. In the side frame of :mod:`core.sides`:

    bound = min(Alg. 1 (19)-(20), eq. (23), Alg. 2 with brake - E)(d - eq, v + edq) - E,

then ``min(bound, acc)``: the command itself respects ``[ddq_min, ddq_max]``. With all
errors zero this is Algorithm 3, bit for bit. Empty intervals follow the policy of
:func:`core.resolve_empty_intervals`; where only one side is violated the policy is full
braking away from that limit, which keeps the true state in ``K_E``.
:class:`RobustAccBounds` tells the repairs where both sides bind (``conflict``), the only
ones without that guarantee.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .acceleration_bounds import AccBounds, resolve_empty_intervals
from .limits import JointLimits, check_state, check_time_step
from .position_bounds import upper_acc_bound_from_position
from .robust_kernel import check_robust_kernel
from .robust_model import ErrorBounds
from .sides import LOWER, UPPER, SideState, StepConstants
from .velocity_bounds import upper_acc_bound_from_velocity
from .viability_bounds import upper_acc_bound_from_viability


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
    """Robust bounds for fixed limits, time step and errors, built once, called every step.

    ``RobustAccBoundsCalculator(limits, dt, errors)(q_hat, dq_hat)`` equals
    ``robust_acc_bounds(q_hat, dq_hat, limits, dt, errors)``.

    Raises:
        EmptyRobustKernelError: where no measured state admits a robust interval
            (:func:`core.robust_kernel.empty_kernel_reasons`).
    """

    def __init__(self, limits: JointLimits, dt: float, errors: ErrorBounds) -> None:
        self.limits = limits
        self.dt = check_time_step(dt)
        self.errors = errors
        check_robust_kernel(limits, self.dt, errors)
        acc_error, eq, edq = errors.per_joint(limits.n_joints)
        self._braking_limits = limits.with_acc_limits(
            limits.ddq_max - acc_error, limits.ddq_min + acc_error
        )
        # Adding -0.0 is the exact identity (adding +0.0 would turn -0.0 into +0.0), so that
        # zero errors reproduce Algorithm 3 bit for bit.
        self._offsets = np.stack([eq, np.where(edq > 0.0, edq, -0.0), acc_error])
        self._constants: dict[int, tuple] = {}

    def _constants_for(self, ndim: int):
        constants = self._constants.get(ndim)
        if constants is None:
            k = StepConstants.build(self.limits, self.dt, ndim - 1)
            braking = StepConstants.build(self._braking_limits, self.dt, ndim - 1)
            n = self.limits.n_joints
            column = self._offsets.reshape((3, 1) + (1,) * (ndim - 1) + (n,))
            offsets = np.broadcast_to(column, (3, 2, *column.shape[2:])).copy()
            constants = self._constants[ndim] = (k, braking, *offsets)
        return constants

    def _terms(self, q: np.ndarray, dq: np.ndarray):
        """Per-side robust position, velocity and viability bounds and the acceleration limit."""
        k, braking, eq, edq, acc_error = self._constants_for(q.ndim)
        nominal = SideState.from_state(q, dq, k)
        d = nominal.d - eq
        v = nominal.v + edq
        corner = SideState(d, v, k.dt * v, d + d, k.inv_dt * v)
        position = upper_acc_bound_from_position(corner, k) - acc_error
        velocity = upper_acc_bound_from_velocity(corner, k) - acc_error
        viability = upper_acc_bound_from_viability(corner, braking) - acc_error
        return position, velocity, viability, k.acc

    def _combine(self, position, velocity, viability, acc):
        bound = np.minimum(np.minimum(np.minimum(position, velocity), viability), acc)
        return -bound[LOWER], bound[UPPER]

    def __call__(self, q_hat, dq_hat) -> tuple[np.ndarray, np.ndarray]:
        """Robust ``(lb, ub)``, each of shape ``broadcast(q_hat, dq_hat)``."""
        q, dq = check_state(q_hat, dq_hat, self.limits)
        lb, ub = self._combine(*self._terms(q, dq))
        lb, ub, _ = resolve_empty_intervals(lb, ub, self.limits.ddq_min, self.limits.ddq_max)
        return lb, ub

    def with_info(self, q_hat, dq_hat) -> RobustAccBounds:
        """The robust bounds with per-constraint bounds, repairs and conflicts."""
        q, dq = check_state(q_hat, dq_hat, self.limits)
        terms = self._terms(q, dq)
        lb, ub = self._combine(*terms)
        ddq_min, ddq_max = self.limits.ddq_min, self.limits.ddq_max
        conflict = ~(lb <= ub) & (lb > ddq_min) & (ub < ddq_max)
        lb, ub, repaired = resolve_empty_intervals(lb, ub, ddq_min, ddq_max)
        stacked = np.stack(np.broadcast_arrays(*terms))
        return RobustAccBounds(lb, ub, -stacked[:, LOWER], stacked[:, UPPER], repaired, conflict)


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
