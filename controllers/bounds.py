"""The interface of every acceleration-bound provider, and the one rule for empty intervals.

A controller asks a :class:`BoundsProvider` for ``(lb, ub)`` at the current state ``(q, dq)``
and never branches on the method. A provider wraps the raw bounds of one method
(:data:`RawBounds`, possibly an empty interval) for fixed limits and time step; the methods
are built by name by :func:`controllers.registry.bounds_provider`, their raw bounds are in
the folder of their bounds model (:mod:`controllers.nominal.providers`,
:mod:`controllers.robust.providers`).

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

import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

import core
from core import JointLimits

#: The raw bounds of one method: ``(q, dq) -> (lb, ub)``, ``lb > ub`` allowed.
RawBounds = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


@contextmanager
def time_step_multiple(multiple: int) -> Iterator[None]:
    """Build bounds with ``multiple`` times the control step: for ``multiple > 1`` (the paper's
    larger-``dt`` variants of its references [1], [2], Fig. 4b, 4d) a joint may violate its
    condition at that step, which is what the scenarios and the study outside (11) measure,
    so the core's :class:`core.ConditionWarning` is silenced."""
    with warnings.catch_warnings():
        if multiple > 1:
            warnings.simplefilter("ignore", core.ConditionWarning)
        yield


@dataclass(frozen=True)
class AccelerationBounds:
    """Compatible acceleration bounds of one state.

    Attributes:
        lb: Lower bounds, shape ``(*batch, n)``, finite, ``lb <= ub``.
        ub: Upper bounds.
        repaired: Where the provider's interval was empty (``lb > ub``) and
            :func:`resolve_empty_intervals` replaced it by one point.
        acc_error: Per joint, the acceleration error bound ``E`` the bounds protect against
            (robust provider; ``None`` for the others).
        lowered: Per joint, where the robust provider found no robust kernel for ``E`` and
            lowered the error (``None`` for the other providers).
    """

    lb: np.ndarray
    ub: np.ndarray
    repaired: np.ndarray
    acc_error: np.ndarray | None = None
    lowered: np.ndarray | None = None


def resolve_empty_intervals(lb, ub, limits: JointLimits) -> AccelerationBounds:
    """Compatible bounds: :func:`core.resolve_empty_intervals` with the joints' limits."""
    return AccelerationBounds(*core.resolve_empty_intervals(lb, ub, limits.ddq_min, limits.ddq_max))


@dataclass(frozen=True)
class BoundsProvider:
    """Acceleration bounds of one method for fixed limits and bound time step.

    Attributes:
        name: The method name it was built from, e.g. ``"naive_x20"``.
        method: Its family (:data:`controllers.registry.FAMILIES`), e.g. ``"viability"``.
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
        """The method's own bounds, possibly an empty interval (``lb > ub``)."""
        return self._raw(q, dq)

    def with_info(self, q, dq) -> AccelerationBounds:
        """Compatible bounds and where the incompatibility rule fired (and, for the robust
        provider, the error bounds used and the joints without a robust kernel). A method
        whose kernel applies the rule itself (``resolved``) is asked for its result."""
        resolved = getattr(self._raw, "resolved", None)
        if resolved is not None:
            return resolved(q, dq)
        return resolve_empty_intervals(*self._raw(q, dq), self.limits)

    def __call__(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        """Compatible bounds ``(lb, ub)``, each of the state's shape."""
        bounds = self.with_info(q, dq)
        return bounds.lb, bounds.ub
