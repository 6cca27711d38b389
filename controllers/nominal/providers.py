"""The raw bounds of the nominal methods: Algorithm 3 and the heuristics it replaces.

Each factory takes ``(limits, dt, errors)`` (``errors`` unused: these methods take no error
model) and returns the raw bounds ``(q, dq) -> (lb, ub)`` of
:data:`controllers.bounds.RawBounds`; the registry (:mod:`controllers.registry`) names them:

* ``"naive"``: eq. (2) (:func:`naive`, :func:`core.naive_acc_bounds`);
* ``"viability"``: Algorithm 3 (:class:`Viability`, :class:`core.AccBoundsCalculator`), the
  exact solution of problem (12);
* ``"viability_settle"``: the settling bounds (``AccBoundsCalculator(limits, dt,
  settle=True)``, docs/settling_bounds.md): Algorithm 3 with Algorithm 2 replaced by the
  states that can stop at rest at a sample, so that a saturated joint comes to rest at its
  limit instead of chattering there (:class:`Viability` with ``settle=True``);
* ``"braking"``: eq. (2) plus a braking-distance velocity limit (:func:`braking`,
  :func:`core.braking_distance_acc_bounds`), the heuristic of IK libraries.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from core import AccBoundsCalculator, JointLimits, braking_distance_acc_bounds, naive_acc_bounds

from ..bounds import AccelerationBounds, RawBounds


@dataclass(frozen=True)
class Viability:
    """Raw bounds of ``"viability"``: Algorithm 3 before its empty-interval policy, the
    tightest of the four constraints of problem (12); with ``settle``, those of
    ``"viability_settle"`` (the settling bounds).

    Attributes:
        limits: Joint limits.
        dt: Time step of the bounds.
        errors: Always ``None``: the method takes no error model (every factory of the
            registry is called with ``(limits, dt, errors)``).
        settle: The settling bounds instead of Algorithm 3 (:class:`core.AccBoundsCalculator`).
    """

    limits: JointLimits
    dt: float
    errors: None = None
    settle: bool = False
    _calculator: AccBoundsCalculator = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        calculator = AccBoundsCalculator(self.limits, self.dt, settle=self.settle)
        object.__setattr__(self, "_calculator", calculator)

    def __call__(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        terms = self._calculator.terms(q, dq)
        return terms.lower.max(axis=0), terms.upper.min(axis=0)

    def resolved(self, q, dq) -> AccelerationBounds:
        """The bounds after the policy, as the kernel applies it (the rule of
        :func:`controllers.bounds.resolve_empty_intervals`, in one pass)."""
        terms = self._calculator.terms(q, dq)
        return AccelerationBounds(terms.lb, terms.ub, terms.repaired)


def _from_function(function) -> Callable[..., RawBounds]:
    """The factory of a core function ``f(q, dq, limits, dt)``: ``f`` with the limits and
    ``dt`` bound."""
    return lambda limits, dt, errors=None: partial(function, limits=limits, dt=dt)


#: Eq. (2).
naive = _from_function(naive_acc_bounds)
#: Eq. (2) with the braking-distance velocity limit.
braking = _from_function(braking_distance_acc_bounds)
#: Algorithm 3 with the settling layer.
settling_viability = partial(Viability, settle=True)
