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
O(1) per joint and side (:mod:`core.kernel.jerk_sides`). Under
:func:`satisfies_jerk_discretization_condition` the intersection of the two sides is the
exact interval (docs/jerk_bounds.md says what is proved).

With ``dddq_max = inf`` the bounds are those of :func:`core.acc_bounds`, bit for bit.

Empty intervals
---------------
Where the interval is empty (no jerk-feasible continuation exists, or rounding on its
boundary) it becomes the point ``(clip(lb) + clip(ub)) / 2``, ``clip`` the projection onto
the jerk window within the acceleration limits: the command always respects the jerk and
acceleration limits, and where one side binds it is the strongest braking the jerk limit
allows (the end of the window). ``ddq_prev`` beyond an acceleration limit by more than ``s``
leaves no command in both; that limit is then returned. ``JerkAccBounds.repaired`` flags
these states, and :func:`is_jerk_viable` is its negation.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from .exceptions import BoundsError, InvalidStateError
from .jerk_condition import satisfies_jerk_discretization_condition
from .jerk_units import jerk_kernel_table
from .limits import FloatArray, JointLimits, check_finite, check_time_step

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
class JerkAccBounds:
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
    """

    lb: FloatArray
    ub: FloatArray
    lower: FloatArray
    upper: FloatArray
    repaired: npt.NDArray[np.bool_]

    @property
    def active_lower(self) -> npt.NDArray[np.intp]:
        """Index (:class:`JerkConstraint`) of the constraint that sets ``lb``."""
        return np.argmax(self.lower, axis=0)

    @property
    def active_upper(self) -> npt.NDArray[np.intp]:
        """Index (:class:`JerkConstraint`) of the constraint that sets ``ub``."""
        return np.argmin(self.upper, axis=0)


def _kernel_arrays(
    q: npt.ArrayLike, dq: npt.ArrayLike, ddq_prev: npt.ArrayLike, n_joints: int
) -> tuple[FloatArray, FloatArray, FloatArray, tuple[int, ...]]:
    """The state as flat contiguous float64 arrays of the broadcast shape, and that shape."""
    arrays = [np.asarray(x, dtype=np.float64) for x in (q, dq, ddq_prev)]
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays), (n_joints,))
    except ValueError:
        names = ("q", "dq", "ddq_prev")
        shapes = ", ".join(f"{name} {a.shape}" for name, a in zip(names, arrays, strict=True))
        raise InvalidStateError(f"{shapes} do not broadcast with {n_joints} joints") from None
    flat = []
    for a in arrays:
        if a.shape != shape or not (a.flags.carray and a.flags.writeable):
            a = np.array(np.broadcast_to(a, shape), dtype=np.float64, order="C")
        flat.append(a.reshape(-1))
    return flat[0], flat[1], flat[2], shape


def _raise_non_finite(
    q: FloatArray, dq: FloatArray, ddq: FloatArray, shape: tuple[int, ...]
) -> None:
    """The :class:`InvalidStateError` naming the field and joint of a non-finite value."""
    check_finite(q.reshape(shape), dq.reshape(shape))
    index = np.argwhere(~np.isfinite(ddq.reshape(shape)))[0]
    joint = int(index[-1]) if index.size else 0
    raise InvalidStateError(
        f"ddq_prev is not finite at joint {joint} (index {tuple(index.tolist())})"
    )


class JerkAccBoundsCalculator:
    """The jerk-limited bounds for fixed limits and time step: the controller's entry point.

    ``JerkAccBoundsCalculator(limits, dt).calc(q, dq, ddq_prev)`` equals
    ``jerk_acc_bounds(q, dq, ddq_prev, limits, dt)``; ``calc(..., out=(lb, ub))`` writes into
    preallocated writable C-contiguous float64 arrays of the state's shape. Batches run on
    one thread.
    """

    def __init__(self, limits: JointLimits, dt: float) -> None:
        from .kernel import jerk_joints

        self.limits = limits
        self.dt = check_time_step(dt)
        self._table = jerk_kernel_table(limits, self.dt)
        self._fill = jerk_joints.fill_jerk_bounds
        self._fill_terms = jerk_joints.fill_jerk_terms
        self._n = limits.n_joints

    def calc(
        self,
        q: npt.ArrayLike,
        dq: npt.ArrayLike,
        ddq_prev: npt.ArrayLike,
        *,
        out: tuple[FloatArray, FloatArray] | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """``(lb, ub)``, each of shape ``broadcast(q, dq, ddq_prev)`` (joint axis last).

        The controller's case, three float64 arrays of shape ``(n,)``, goes to the kernel as
        is; anything else is broadcast and copied first.
        """
        single = (self._n,)
        if (
            isinstance(q, np.ndarray)
            and isinstance(dq, np.ndarray)
            and isinstance(ddq_prev, np.ndarray)
            and q.shape == dq.shape == ddq_prev.shape == single
        ):
            if out is None:
                lb, ub = np.empty(single), np.empty(single)
            else:  # the kernel's signature checks the arrays' type, here their shape
                lb, ub = out if _is_output_pair(out, single) else _output_pair(out, single)
            try:
                failure = self._fill(q, dq, ddq_prev, self._table, lb, ub)
            except TypeError:  # not contiguous float64 arrays: the general path
                pass
            else:
                if failure >= 0:
                    _raise_non_finite(q, dq, ddq_prev, single)
                return lb, ub
        flat_q, flat_dq, flat_ddq, shape = _kernel_arrays(q, dq, ddq_prev, self._n)
        if out is None:
            lb, ub = np.empty(shape), np.empty(shape)
        else:
            lb, ub = _output_pair(out, shape)
        try:
            failure = self._fill(
                flat_q, flat_dq, flat_ddq, self._table, lb.reshape(-1), ub.reshape(-1)
            )
        except TypeError as error:
            raise BoundsError(
                f"out arrays must be writable C-contiguous float64 arrays ({error})"
            ) from None
        if failure >= 0:
            _raise_non_finite(flat_q, flat_dq, flat_ddq, shape)
        return lb, ub

    __call__ = calc

    def with_info(
        self, q: npt.ArrayLike, dq: npt.ArrayLike, ddq_prev: npt.ArrayLike
    ) -> JerkAccBounds:
        """The bounds with per-constraint bounds and the repair mask, see :class:`JerkAccBounds`."""
        q, dq, ddq, shape = _kernel_arrays(q, dq, ddq_prev, self._n)
        lb, ub = np.empty(shape), np.empty(shape)
        rows = len(JerkConstraint)
        lower, upper = np.empty((rows, *shape)), np.empty((rows, *shape))
        repaired = np.empty(shape, dtype=bool)
        failure = self._fill_terms(
            q,
            dq,
            ddq,
            self._table,
            lb.reshape(-1),
            ub.reshape(-1),
            lower.reshape(rows, -1),
            upper.reshape(rows, -1),
            repaired.reshape(-1),
        )
        if failure >= 0:
            _raise_non_finite(q, dq, ddq, shape)
        return JerkAccBounds(lb, ub, lower, upper, repaired)


def _is_output_pair(out: object, shape: tuple[int, ...]) -> bool:
    """Whether ``out`` is a tuple of two arrays of ``shape`` (the short path's check)."""
    return (
        type(out) is tuple
        and len(out) == 2
        and type(out[0]) is np.ndarray
        and type(out[1]) is np.ndarray
        and out[0].shape == out[1].shape == shape
    )


def _output_pair(out: object, shape: tuple[int, ...]) -> tuple[FloatArray, FloatArray]:
    if isinstance(out, tuple | list) and len(out) == 2:
        lb, ub = out
        arrays = isinstance(lb, np.ndarray) and isinstance(ub, np.ndarray)
        if arrays and lb.shape == ub.shape == shape and lb.flags.carray and ub.flags.carray:
            return lb, ub
    raise BoundsError(f"out must be a pair (lb, ub) of C-contiguous arrays of shape {shape}")


@lru_cache(maxsize=32)
def _calculator(limits: JointLimits, dt: float) -> JerkAccBoundsCalculator:
    return JerkAccBoundsCalculator(limits, dt)


def jerk_acc_bounds(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    ddq_prev: npt.ArrayLike,
    limits: JointLimits,
    dt: float,
) -> tuple[FloatArray, FloatArray]:
    """The exact interval of commands under position, velocity, acceleration and jerk limits.

    Args:
        q, dq: Joint positions and velocities, shape ``(*batch, n)`` or broadcastable.
        ddq_prev: The previous command (the acceleration held over the last step).
        limits: The joint limits, with ``dddq_max`` (``inf``: Algorithm 3).
        dt: Control time step.

    Returns:
        ``(lb, ub)``: finite, ``lb <= ub``, inside the jerk window and the acceleration
        limits; empty intervals follow the module's policy.

    Raises:
        ValueError: non-finite state, shapes that do not broadcast, ``dt <= 0``, or limits
            outside the kernel's domain (:mod:`core.jerk_units`).
    """
    return _calculator(limits, check_time_step(dt)).calc(q, dq, ddq_prev)


def jerk_acc_bounds_with_info(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    ddq_prev: npt.ArrayLike,
    limits: JointLimits,
    dt: float,
) -> JerkAccBounds:
    """:func:`jerk_acc_bounds` with the per-constraint bounds and the repair mask."""
    return _calculator(limits, check_time_step(dt)).with_info(q, dq, ddq_prev)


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
