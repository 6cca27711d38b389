"""Algorithm 3 (Compute Joint Acceleration Bounds): the exact solution of problem (12).

The bounds are the tightest of four constraints, in the paper's order:
``POSITION`` (Algorithm 1), ``VELOCITY`` (eq. (23)), ``VIABILITY`` (Algorithm 2) and
``ACCELERATION`` (``ddq_min <= a <= ddq_max``). Under condition (11), (12) equals the
infinite-horizon problem (4).

Empty intervals (the policy of DESIGN §5)
-----------------------------------------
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
where the policy was applied (``AccBounds.repaired``). The output is finite for every
finite input. The rule needs nothing but ``(lb, ub)``, so controllers apply the same one to
heuristics that return incompatible bounds.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import lru_cache

import numpy as np

from .limits import JointLimits, check_state, check_time_step
from .position_bounds import upper_acc_bound_from_position
from .sides import LOWER, UPPER, SideState, StepConstants
from .velocity_bounds import upper_acc_bound_from_velocity
from .viability_bounds import upper_acc_bound_from_viability


class Constraint(IntEnum):
    """The constraints of problem (12), indexed as in Algorithm 3."""

    POSITION = 0
    VELOCITY = 1
    VIABILITY = 2
    ACCELERATION = 3


@dataclass(frozen=True)
class AccBounds:
    """Algorithm 3 with its intermediate results.

    Attributes:
        lb: Final lower bounds, shape ``(*batch, n)``; always finite, ``lb <= ub``.
        ub: Final upper bounds.
        lower: Per-constraint lower bounds, shape ``(4, *batch, n)``, indexed by
            :class:`Constraint`; entries may be infinite for states outside ``F``.
        upper: Per-constraint upper bounds, same layout.
        repaired: Where the computed interval was empty and the policy of this module
            replaced it by one point.
    """

    lb: np.ndarray
    ub: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    repaired: np.ndarray

    @property
    def active_lower(self) -> np.ndarray:
        """Index (:class:`Constraint`) of the constraint that sets ``lb``."""
        return np.argmax(self.lower, axis=0)

    @property
    def active_upper(self) -> np.ndarray:
        """Index (:class:`Constraint`) of the constraint that sets ``ub``."""
        return np.argmin(self.upper, axis=0)


def resolve_empty_intervals(lb, ub, ddq_min, ddq_max):
    """The module's policy: replace each empty interval by ``(clip(lb) + clip(ub)) / 2``.

    Args:
        lb, ub: Bounds, possibly with ``lb > ub``.
        ddq_min, ddq_max: The acceleration limits ``clip`` projects onto (broadcastable).

    Returns:
        ``(lb, ub, empty)`` with ``lb <= ub`` everywhere and ``empty`` the mask of the
        intervals that were replaced; non-empty intervals are returned unchanged.
    """
    lb = np.asarray(lb, dtype=float)
    ub = np.asarray(ub, dtype=float)
    empty = ~(lb <= ub)
    if np.count_nonzero(empty):
        point = 0.5 * (np.clip(lb, ddq_min, ddq_max) + np.clip(ub, ddq_min, ddq_max))
        lb = np.where(empty, point, lb)
        ub = np.where(empty, point, ub)
    return lb, ub, empty


class AccBoundsCalculator:
    """Algorithm 3 for fixed limits and time step, with the limit-only terms precomputed.

    ``AccBoundsCalculator(limits, dt)(q, dq)`` equals ``acc_bounds(q, dq, limits, dt)``; a
    controller that calls it every step saves the set-up. Large batches are processed in
    blocks of ``block_size`` states so that the temporaries stay in cache.
    """

    block_size = 8192

    def __init__(self, limits: JointLimits, dt: float) -> None:
        self.limits = limits
        self.dt = check_time_step(dt)
        self._constants = {ndim: StepConstants.build(limits, self.dt, ndim - 1) for ndim in (1, 2)}
        # Blocks are transposed to (joint, state) so that numpy's inner loops run over states.
        self._block_constants = StepConstants.build(limits, self.dt, 1, joint_axis=1)

    def _constants_for(self, ndim: int) -> StepConstants:
        k = self._constants.get(ndim)
        if k is None:
            k = self._constants[ndim] = StepConstants.build(self.limits, self.dt, ndim - 1)
        return k

    def _terms(self, q: np.ndarray, dq: np.ndarray, k: StepConstants | None = None):
        """Position, velocity and viability one-sided bounds and the acceleration limit."""
        k = k or self._constants_for(q.ndim)
        state = SideState.from_state(q, dq, k)
        position = upper_acc_bound_from_position(state, k)
        velocity = upper_acc_bound_from_velocity(state, k)
        viability = upper_acc_bound_from_viability(state, k)
        return position, velocity, viability, k.acc

    @staticmethod
    def _combine(kinematic: np.ndarray, acc: np.ndarray):
        """Final bounds and the mask of empty intervals repaired by the module's policy."""
        bound = np.minimum(kinematic, acc)
        return resolve_empty_intervals(-bound[LOWER], bound[UPPER], -acc[LOWER], acc[UPPER])

    def _bounds(self, q: np.ndarray, dq: np.ndarray, k=None) -> tuple[np.ndarray, np.ndarray]:
        position, velocity, viability, acc = self._terms(q, dq, k)
        kinematic = np.minimum(np.minimum(position, velocity), viability)
        lb, ub, _ = self._combine(kinematic, acc)
        return lb, ub

    def __call__(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        """Algorithm 3: ``(lb, ub)``, each of shape ``broadcast(q, dq)``."""
        q, dq = check_state(q, dq, self.limits)
        if q.size <= self.block_size * self.limits.n_joints:
            return self._bounds(q, dq)
        shape = q.shape
        q = q.reshape(-1, shape[-1])
        dq = dq.reshape(-1, shape[-1])
        lb = np.empty_like(q)
        ub = np.empty_like(q)
        k = self._block_constants
        for start in range(0, q.shape[0], self.block_size):
            block = slice(start, start + self.block_size)
            block_q = np.ascontiguousarray(q[block].T)
            block_dq = np.ascontiguousarray(dq[block].T)
            lb_t, ub_t = self._bounds(block_q, block_dq, k)
            lb[block] = lb_t.T
            ub[block] = ub_t.T
        return lb.reshape(shape), ub.reshape(shape)

    def with_info(self, q, dq) -> AccBounds:
        """Algorithm 3 with per-constraint bounds and the repair mask, see :class:`AccBounds`."""
        q, dq = check_state(q, dq, self.limits)
        position, velocity, viability, acc = self._terms(q, dq)
        kinematic = np.minimum(np.minimum(position, velocity), viability)
        lb, ub, repaired = self._combine(kinematic, acc)
        terms = np.stack(np.broadcast_arrays(position, velocity, viability, acc))
        return AccBounds(lb, ub, -terms[:, LOWER], terms[:, UPPER], repaired)


@lru_cache(maxsize=32)
def _calculator(limits: JointLimits, dt: float) -> AccBoundsCalculator:
    return AccBoundsCalculator(limits, dt)


def acc_bounds(q, dq, limits: JointLimits, dt) -> tuple[np.ndarray, np.ndarray]:
    """Algorithm 3: the exact interval of accelerations solving problem (12) (and (4) under (11)).

    Args:
        q: Joint positions, shape ``(*batch, n)`` or broadcastable to it.
        dq: Joint velocities, broadcastable with ``q``.
        limits: The joint limits (``n`` joints).
        dt: Control time step (a larger multiple gives the paper's smoother variant).

    Returns:
        ``(lb, ub)``, finite, ``lb <= ub``; empty intervals follow the module's policy.

    Raises:
        ValueError: non-finite state, shapes that do not broadcast, or ``dt <= 0``.
    """
    return _calculator(limits, check_time_step(dt))(q, dq)


def acc_bounds_with_info(q, dq, limits: JointLimits, dt) -> AccBounds:
    """:func:`acc_bounds` with the per-constraint bounds and where the empty-set policy fired."""
    return _calculator(limits, check_time_step(dt)).with_info(q, dq)
