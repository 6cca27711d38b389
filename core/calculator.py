"""One skeleton for every calculator of the package: limits and time step fixed, a table of
the compiled kernel, state arrays in, ``(lb, ub)`` out; and the one result type family.

A calculator (:class:`core.AccBoundsCalculator` for Algorithm 3,
:class:`core.RobustAccBoundsCalculator` for the robust bounds,
:class:`core.JerkAccBoundsCalculator` for the jerk-limited bounds,
:class:`core.VelocityBoundsCalculator` for the velocity bounds; the models are listed in
:mod:`core.models`) is built once, for fixed limits, time step and model parameters, and
called at every control step with the state: the arrays named by its ``STATE`` (``q, dq``;
the jerk-limited one adds the previous acceleration ``ddq_prev``; the velocity one takes
``q, dq_prev``, the last velocity command). Each model's function
forms (``x_acc_bounds(*state, limits, dt, ...)`` and ``x_acc_bounds_with_info``) call the
calculator :func:`calculator_cache` keeps for their arguments. :class:`BoundsCalculator`
holds what the calculators share:

* the kernel's table and method (:mod:`core.kernel.layout`) and its entry points
  (:class:`KernelEntries`), so a calculator is its table plus a docstring;
* the call. One state of ``n`` joints given as float64 C-contiguous arrays (the
  controller's case) takes the *short path*: the arrays go straight to the compiled
  single-state entry, which checks their sizes and that the outputs share no memory. Any
  other input takes the *general path*: conversion and broadcasting
  (:func:`core.inputs.kernel_states`), the full check of ``out=``
  (:func:`core.inputs.output_pair`), batches from ``PARALLEL_MIN_SIZE`` joint-states split
  over threads (:mod:`core.kernel.parallel`). Both paths compute the same bits, and every
  input the short path does not take (a list, a read-only or non-finite state, wrong
  ``out=`` arrays) falls through to the general path, which raises the documented errors;
* ``out=(lb, ub)``: the bounds are written into the caller's arrays, which must be writable
  C-contiguous float64 arrays of the result's shape, sharing memory neither with each other
  nor with the state; anything else raises :class:`~core.exceptions.InvalidOutputError`
  (never a silent copy). It is the cheapest form of the call: it allocates nothing. A call
  that raises has written nothing (the kernel checks every state before it writes);
* ``repaired=mask``: a writable C-contiguous boolean array of the result's shape (the same
  rules) into which the call writes where the empty-interval policy replaced the interval
  by one point (the state was outside the viability kernel, or on its boundary), at the
  cost of a flag per joint on the short path, instead of the per-constraint bounds of
  ``with_info``;
* ``with_info(*state)``: the bounds with the per-constraint bounds, the repairs and the
  conflicts (:meth:`BoundsCalculator.terms`), in the model's result type ``RESULT``, an
  :class:`AccBounds` (the same fields for every model; the rows of ``lower`` and ``upper``
  are indexed by the model's constraints);
* the warning of limits outside the condition of the calculator's model
  (:meth:`BoundsCalculator.warn_outside_condition`, :class:`~core.exceptions.ConditionWarning`),
  once per calculator built.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, ClassVar, Generic, NamedTuple, TypeVar

import numpy as np
import numpy.typing as npt

from core.exceptions import ConditionWarning
from core.inputs import drivers, flat, kernel_states, output_pair, raise_non_finite, repair_mask
from core.kernel.layout import DONE
from core.limits import FloatArray, JointLimits

Mask = npt.NDArray[np.bool_]
Outputs = tuple[FloatArray, FloatArray]
_empty = np.empty


@dataclass(frozen=True)
class AccBounds:
    """The bounds of a model with their intermediate results (what ``with_info`` returns).

    Attributes:
        lb: Final lower bounds, shape ``(*batch, n)``; always finite, ``lb <= ub``.
        ub: Final upper bounds.
        lower: Per-constraint lower bounds, shape ``(rows, *batch, n)``, one row per
            constraint of the model (:class:`core.Constraint` for Algorithm 3, the robust
            bounds and the velocity bounds, :class:`core.JerkConstraint` for the jerk-limited
            bounds); entries may be
            infinite for states outside ``F``.
        upper: Per-constraint upper bounds, same layout.
        repaired: Where the computed interval was empty and the model's empty-interval
            policy replaced it by one point.
        conflict: Where it was repaired with both sides binding (the lower bound above
            ``ddq_min`` and the upper one below ``ddq_max``; for the jerk-limited bounds,
            inside a non-empty jerk window): the only repairs that are not full braking
            away from one limit.
    """

    lb: FloatArray
    ub: FloatArray
    lower: FloatArray
    upper: FloatArray
    repaired: Mask
    conflict: Mask

    @property
    def active_lower(self) -> npt.NDArray[np.intp]:
        """Row (the model's constraint) that sets ``lb``."""
        return np.argmax(self.lower, axis=0)

    @property
    def active_upper(self) -> npt.NDArray[np.intp]:
        """Row (the model's constraint) that sets ``ub``."""
        return np.argmin(self.upper, axis=0)


#: The result type of a calculator.
ResultT = TypeVar("ResultT", bound=AccBounds)


@dataclass(frozen=True)
class KernelEntries:
    """The compiled entry points a calculator calls; ``method`` first, then the state arrays
    and the table, then the outputs; each returns the flat index of the first non-finite
    state or a code of :mod:`core.kernel.layout`.

    Attributes:
        one_state: ``(method, *state, table, lb, ub)`` for one state of ``n`` joints; checks
            the sizes and the memory of its arrays first (:mod:`core.kernel.outputs`).
        bounds: The same for flat batches of any size (threads from ``PARALLEL_MIN_SIZE``).
        terms: ``(method, *state, table, lb, ub, lower, upper, repaired, conflict)``, the
            per-constraint bounds ``(TERM_ROWS, size)``, the repairs and the conflicts.
        flagged_state: ``one_state`` with the repairs: ``(method, *state, table, lb, ub,
            repaired)``, compiled on its first call.
    """

    one_state: Callable[..., int]
    bounds: Callable[..., int]
    terms: Callable[..., int]
    flagged_state: Callable[..., int] | None = None


def joint_loop_entries() -> KernelEntries:
    """The entries of :mod:`core.kernel.batch`: the joint loop of Algorithm 3 and its kin."""
    batch = drivers()
    return KernelEntries(
        batch.fill_state, batch.bounds, batch.bounds_with_terms, batch.fill_flagged_state
    )


class KernelTerms(NamedTuple):
    """The outputs of :attr:`KernelEntries.terms`, shaped like the state (a named tuple,
    cheaper to build than a dataclass on the controller's path).

    Attributes:
        lb, ub: The bounds, as the call returns them.
        lower, upper: Per-constraint bounds, shape ``(TERM_ROWS, *batch, n)``.
        repaired: Where the empty-interval policy replaced the interval by one point.
        conflict: Where it did so with both sides binding.
    """

    lb: FloatArray
    ub: FloatArray
    lower: FloatArray
    upper: FloatArray
    repaired: Mask
    conflict: Mask


class BoundsCalculator(Generic[ResultT]):
    """The shared part of the calculators (module docstring).

    Args:
        limits: The joint limits.
        dt: The time step, checked (:func:`core.limits.check_time_step`).
        table: The kernel's table for them (a column per joint).
        method: The kernel's method (:mod:`core.kernel.layout`).
        entries: Its entry points; the joint loop's by default.
    """

    #: Names of the state arrays, in the order of the call.
    STATE: ClassVar[tuple[str, ...]] = ("q", "dq")
    #: Rows of the per-constraint bounds (one per constraint) the terms entry writes.
    TERM_ROWS: ClassVar[int] = 4
    #: The type :meth:`with_info` returns.
    RESULT: type[ResultT]

    def __init__(
        self,
        limits: JointLimits,
        dt: float,
        table: FloatArray,
        method: int,
        entries: KernelEntries | None = None,
    ) -> None:
        entries = joint_loop_entries() if entries is None else entries
        self.limits = limits
        self.dt = dt
        self._table = table
        self._method = method
        self._n = limits.n_joints
        # The controller's path calls the compiled single-state entry itself (compiled, or
        # loaded from the cache, when the first calculator is built).
        self._one_state = getattr(entries.one_state, "dispatcher", entries.one_state)
        self._bounds = entries.bounds
        self._terms = entries.terms
        self._flagged_state = entries.flagged_state

    def __call__(
        self,
        q: npt.ArrayLike,
        dq: npt.ArrayLike,
        *more: npt.ArrayLike,
        out: Outputs | None = None,
        repaired: Mask | None = None,
    ) -> Outputs:
        """The bounds ``(lb, ub)``, each of the broadcast shape of the state arrays.

        ``more`` holds the state arrays after ``dq`` (the jerk-limited calculator's
        ``ddq_prev``). With ``out=(lb, ub)`` the bounds are written there and ``out`` is
        returned; with ``repaired=mask`` the repairs of the empty-interval policy are
        written into ``mask``. ``q`` and ``dq`` are named rather than taken as ``*state`` so
        that the single-state call packs no tuple.
        """
        if out is None:
            lb, ub = _empty(self._n), _empty(self._n)
        elif type(out) is tuple and len(out) == 2:
            lb, ub = out
        else:
            return self._general((q, dq, *more), out, repaired)
        try:
            if repaired is not None:  # compiled on first use; without one, the general path
                entry: Any = getattr(self._flagged_state, "dispatcher", self._flagged_state)
                code = entry(self._method, q, dq, *more, self._table, lb, ub, repaired)
            elif more:
                code = self._one_state(self._method, q, dq, *more, self._table, lb, ub)
            else:
                code = self._one_state(self._method, q, dq, self._table, lb, ub)
            if code == DONE:
                return lb, ub
        except TypeError:  # not float64 C-contiguous writable arrays: the general path says why
            pass
        return self._general((q, dq, *more), out, repaired)

    def _general(
        self, state: tuple[npt.ArrayLike, ...], out: object, repaired: object = None
    ) -> tuple[FloatArray, FloatArray]:
        """The call for any input: converted, broadcast, ``out`` checked, threads for batches."""
        self._check_state_count(state)
        arrays, shape = kernel_states(state, self.STATE, self._n)
        named: dict[str, object] = dict(zip(self.STATE, state, strict=True))
        if out is None:
            lb, ub = np.empty(shape), np.empty(shape)
        else:
            lb, ub = output_pair(out, shape, named)
        if repaired is None:
            failure = self._bounds(self._method, *arrays, self._table, flat(lb), flat(ub))
        else:
            mask = repair_mask(repaired, shape, {**named, "lb": lb, "ub": ub})
            rows = self.TERM_ROWS
            lower, upper = np.empty((rows, mask.size)), np.empty((rows, mask.size))
            conflict = np.empty(mask.size, dtype=bool)
            outputs = (flat(lb), flat(ub), lower, upper, flat(mask), conflict)
            failure = self._terms(self._method, *arrays, self._table, *outputs)
        if failure >= 0:
            raise_non_finite(arrays, self.STATE, shape)
        return lb, ub

    def warn_outside_condition(
        self, condition: str, satisfies: Callable[..., Mask], *args: object
    ) -> None:
        """Warn (:class:`~core.exceptions.ConditionWarning`) if some joint fails ``condition``
        (its name; ``satisfies(*args)`` decides it per joint): outside it the bounds are not
        proved exact and may admit commands with no feasible continuation. Limits far out in
        the kernel's domain may overflow the condition's arithmetic: no RuntimeWarning."""
        with np.errstate(all="ignore"):
            failing = np.flatnonzero(~satisfies(*args))
        if failing.size:
            warnings.warn(
                ConditionWarning(
                    f"{type(self).__name__}: joints {failing.tolist()} fail {condition} at "
                    f"dt={self.dt}: bounds may admit commands with no feasible continuation"
                ),
                stacklevel=3,
            )

    def with_info(self, q: npt.ArrayLike, dq: npt.ArrayLike, *more: npt.ArrayLike) -> ResultT:
        """The bounds with the per-constraint bounds, repairs and conflicts, as ``RESULT``."""
        return self.RESULT(*self.terms(q, dq, *more))

    def terms(self, *state: npt.ArrayLike) -> KernelTerms:
        """The bounds with the per-constraint bounds, repairs and conflicts."""
        self._check_state_count(state)
        arrays, shape = kernel_states(state, self.STATE, self._n)
        lb, ub = np.empty(shape), np.empty(shape)
        rows = self.TERM_ROWS
        lower, upper = np.empty((rows, *shape)), np.empty((rows, *shape))
        repaired, conflict = np.empty(shape, dtype=bool), np.empty(shape, dtype=bool)
        outputs: tuple[npt.NDArray[np.generic], ...] = (lb, ub, lower, upper, repaired, conflict)
        if len(shape) > 1:  # flat views for the kernel; one state is flat already
            outputs = (flat(lb), flat(ub), lower.reshape(rows, -1), upper.reshape(rows, -1))
            outputs += (flat(repaired), flat(conflict))
        failure = self._terms(self._method, *arrays, self._table, *outputs)
        if failure >= 0:
            raise_non_finite(arrays, self.STATE, shape)
        return KernelTerms(lb, ub, lower, upper, repaired, conflict)

    def _check_state_count(self, state: tuple[object, ...]) -> None:
        if len(state) != len(self.STATE):
            names = ", ".join(self.STATE)
            raise TypeError(
                f"{type(self).__name__} takes the state ({names}), got {len(state)} arrays"
            )


CalculatorT = TypeVar("CalculatorT", bound=BoundsCalculator[Any])


def calculator_cache(calculator: type[CalculatorT]) -> Callable[..., CalculatorT]:
    """``calculator(limits, dt, *parameters, **options)``, built once for each distinct
    arguments (limits and errors compare by value) among the last 32: the calculators of a
    model's function forms."""
    return lru_cache(maxsize=32)(calculator)
