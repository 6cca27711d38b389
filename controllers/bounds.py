"""Acceleration-bound providers: one interface for Algorithm 3 and the heuristics it replaces.

A controller asks a :class:`BoundsProvider` for ``(lb, ub)`` at the current state and never
branches on the method. Providers are built from a method name by :func:`bounds_provider`:

* ``"naive"``: eq. (2) (:func:`core.naive_acc_bounds`);
* ``"viability"``: Algorithm 3 (:class:`core.AccBoundsCalculator`), the exact solution of
  problem (12);
* ``"braking"``: eq. (2) plus a braking-distance velocity limit
  (:func:`core.braking_distance_acc_bounds`), the heuristic of IK libraries;

and ``"<method>_x<k>"`` computes the same bounds with ``k`` times the control time step,
the larger-``dt`` variant of the paper's references [1], [2] (Fig. 4b, 4d).

Incompatible bounds (one rule for every method)
-----------------------------------------------
Eq. (2) and the braking heuristic can return ``lb > ub``: the QP (31) is then infeasible.
Every provider resolves such intervals with the core's own empty-interval policy,
:func:`core.resolve_empty_intervals`: the single acceleration

    a* = (clip(lb) + clip(ub)) / 2,     clip = projection onto [ddq_min, ddq_max].

The acceleration limit always holds, as an actuator saturates. In the case that arises in
practice, one bound pushed beyond the acceleration limit by the position (or velocity)
term that protects the limit the joint is heading to (e.g. eq. (2) with
``q_max - q < dt dq``: ``ub < ddq_min <= lb``), both projections are the same acceleration
limit and ``a*`` is full braking away from that limit, i.e. the position-related bound wins
within the acceleration box. The rule needs only ``(lb, ub)`` and the acceleration limits,
so it applies unchanged to any provider; for Algorithm 3 it is what :func:`core.acc_bounds`
already does, and every method counts the states where the rule fired the same way.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from core import (
    AccBoundsCalculator,
    JointLimits,
    braking_distance_acc_bounds,
    naive_acc_bounds,
    resolve_empty_intervals,
)
from core.limits import check_time_step

RawBounds = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def _viability(limits: JointLimits, dt: float) -> RawBounds:
    """Algorithm 3 before its empty-interval policy: tightest of the four constraints."""
    calculator = AccBoundsCalculator(limits, dt)

    def raw(q, dq):
        info = calculator.with_info(q, dq)
        return info.lower.max(axis=0), info.upper.min(axis=0)

    return raw


def _from_function(function) -> Callable[[JointLimits, float], RawBounds]:
    return lambda limits, dt: partial(function, limits=limits, dt=dt)


#: method -> factory ``(limits, dt) -> raw bounds (q, dq) -> (lb, ub)``; ``lb > ub`` allowed.
METHODS: dict[str, Callable[[JointLimits, float], RawBounds]] = {
    "naive": _from_function(naive_acc_bounds),
    "viability": _viability,
    "braking": _from_function(braking_distance_acc_bounds),
}

_NAME = re.compile(r"(?P<method>[a-z]+)(?:_x(?P<multiple>[0-9]+))?")


def parse_method(name: str) -> tuple[str, int]:
    """Split ``"<method>[_x<k>]"`` into the method and the time-step multiple ``k >= 1``.

    Raises:
        ValueError: unknown method, malformed name or ``k < 1``.
    """
    match = _NAME.fullmatch(name) if isinstance(name, str) else None
    if match is None or match["method"] not in METHODS:
        raise ValueError(
            f"unknown bounds method {name!r}: expected one of {sorted(METHODS)}, "
            "optionally suffixed with _x<k> (k a positive integer), e.g. 'viability_x5'"
        )
    multiple = int(match["multiple"] or 1)
    if multiple < 1:
        raise ValueError(f"time-step multiple of {name!r} must be at least 1, got {multiple}")
    return match["method"], multiple


@dataclass(frozen=True)
class AccelerationBounds:
    """Compatible acceleration bounds of one state.

    Attributes:
        lb: Lower bounds, shape ``(*batch, n)``, finite, ``lb <= ub``.
        ub: Upper bounds.
        incompatible: Where the provider's interval was empty (``lb > ub``) and
            :func:`resolve_incompatible` replaced it by one point.
    """

    lb: np.ndarray
    ub: np.ndarray
    incompatible: np.ndarray


def resolve_incompatible(lb, ub, limits: JointLimits) -> AccelerationBounds:
    """Compatible bounds: :func:`core.resolve_empty_intervals` with the joints' limits."""
    return AccelerationBounds(*resolve_empty_intervals(lb, ub, limits.ddq_min, limits.ddq_max))


@dataclass(frozen=True)
class BoundsProvider:
    """Acceleration bounds of one method for fixed limits and bound time step.

    Attributes:
        name: The method name it was built from, e.g. ``"naive_x20"``.
        method: ``"naive"``, ``"viability"`` or ``"braking"``.
        multiple: ``k`` in ``_x<k>`` (1 without suffix).
        limits: Joint limits (any number of joints).
        dt: Time step the bounds are computed with: ``multiple`` times the control step.
    """

    name: str
    method: str
    multiple: int
    limits: JointLimits
    dt: float
    _raw: RawBounds = field(repr=False, compare=False)

    def raw(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        """The method's own bounds, possibly incompatible (``lb > ub``)."""
        return self._raw(q, dq)

    def with_info(self, q, dq) -> AccelerationBounds:
        """Compatible bounds and where the incompatibility rule fired."""
        return resolve_incompatible(*self._raw(q, dq), self.limits)

    def __call__(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        """Compatible bounds ``(lb, ub)``, each of the state's shape."""
        bounds = self.with_info(q, dq)
        return bounds.lb, bounds.ub


def bounds_provider(name: str, limits: JointLimits, dt) -> BoundsProvider:
    """Provider for ``name`` (``"naive"``, ``"viability_x5"``, ...) at control time step ``dt``.

    Raises:
        ValueError: unknown method name or ``dt`` not finite and positive.
    """
    method, multiple = parse_method(name)
    bound_dt = multiple * check_time_step(dt)
    return BoundsProvider(
        name, method, multiple, limits, bound_dt, METHODS[method](limits, bound_dt)
    )
