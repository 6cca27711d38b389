"""Acceleration-bound providers: one interface for Algorithm 3 and the heuristics it replaces.

A controller asks a :class:`BoundsProvider` for ``(lb, ub)`` at the current state and never
branches on the method. Providers are built from a method name by :func:`bounds_provider`:

* ``"naive"``: eq. (2) (:func:`core.naive_acc_bounds`);
* ``"viability"``: Algorithm 3 (:class:`core.AccBoundsCalculator`), the exact solution of
  problem (12);
* ``"viability_settle"``: the settling bounds (``AccBoundsCalculator(limits, dt,
  settle=True)``, docs/settling_bounds.md): Algorithm 3 with Algorithm 2 replaced by the
  states that can stop at rest at a sample, so that a saturated joint comes to rest at its
  limit instead of chattering there (the same :class:`Viability` with ``settle=True``);
* ``"braking"``: eq. (2) plus a braking-distance velocity limit
  (:func:`core.braking_distance_acc_bounds`), the heuristic of IK libraries;
* ``"robust_viability"``: the robust bounds (:func:`core.robust_acc_bounds`) for an error
  model: acceleration errors ``|e(t)| <= E`` within the step and state errors, fixed
  (:class:`core.ErrorBounds`) or evaluated at every state (a callable
  ``(q, dq) -> ErrorBounds``, e.g. the held-torque drift of
  :class:`controllers.torque_drift.HeldTorqueDrift`). With zero errors it is ``"viability"``;
* ``"tightened_viability"``: Algorithm 3 with each bound moved inward by the acceleration
  error, ``[lb + E, ub - E]``, the usual shortcut instead of robust bounds
  (:class:`TightenedViability`; same error models);

and ``"<method>_x<k>"`` computes the same bounds with ``k`` times the control time step,
the larger-``dt`` variant of the paper's references [1], [2] (Fig. 4b, 4d).

None of these methods knows a jerk limit: like the core's functions they are built from,
:func:`bounds_provider` refuses limits with a finite ``dddq_max``
(:class:`core.InvalidLimitsError`, :func:`core.limits.refuse_jerk_limits`); give it
``limits.without_jerk_limits()`` to ignore the jerk limit on purpose, or use the jerk-limited
methods of :mod:`controllers.jerk.methods`.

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

Joints without a robust kernel
------------------------------
The robust kernel of a joint is empty when its error is too large for its limits (e.g.
``E`` at least the braking capability ``|ddq_min|`` or ``ddq_max``): the core refuses such
errors, naming the joint and the reason (:class:`core.EmptyRobustKernelError`). For such
a joint the robust provider lowers the acceleration error to the largest the core accepts
(:func:`admissible_errors`; if even zero is refused, e.g. for a position error wider than
the range, all its errors become zero and it gets the nominal bounds of Algorithm 3) and
flags it in :attr:`AccelerationBounds.lowered`. Only that refusal is handled so: a bad
state, bad limits or bad errors raise as they do in the core. The
guarantee then holds only for errors up to the lowered value, not up to ``E``; but the
joint is still protected against as much error as any robust bound can be, rather than
against none, and the flag shows where the guarantee was reduced. Which joints lack a
kernel is decided by the core itself, joint by joint, only when the call for all joints is
refused; the other joints keep their errors.
"""

from __future__ import annotations

import dataclasses
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np

import core
from core import (
    AccBoundsCalculator,
    EmptyRobustKernelError,
    JointLimits,
    braking_distance_acc_bounds,
    naive_acc_bounds,
)
from core.limits import check_state, check_time_step, refuse_jerk_limits
from core.robust_viability import check_robust_kernel

RawBounds = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Viability:
    """Raw bounds of ``"viability"``: Algorithm 3 before its empty-interval policy, the
    tightest of the four constraints of problem (12); with ``settle``, those of
    ``"viability_settle"`` (the settling bounds).

    Attributes:
        limits: Joint limits.
        dt: Time step of the bounds.
        errors: Always ``None``: the method takes no error model (every method of
            :data:`METHODS` is built from ``(limits, dt, errors)``).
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
        :func:`resolve_empty_intervals`, in one pass)."""
        terms = self._calculator.terms(q, dq)
        return AccelerationBounds(terms.lb, terms.ub, terms.repaired)


def _from_function(function) -> Callable[..., RawBounds]:
    return lambda limits, dt, errors=None: partial(function, limits=limits, dt=dt)


def _joint(limits: JointLimits, j: int) -> JointLimits:
    return JointLimits(
        limits.q_min[j],
        limits.q_max[j],
        limits.dq_max[j],
        limits.ddq_max[j],
        np.asarray(limits.ddq_min)[j],
    )


#: The fields of :class:`core.ErrorBounds` (``ddq``, ``q``, ``dq``): the errors' one vocabulary.
ERROR_NAMES = tuple(f.name for f in dataclasses.fields(core.ErrorBounds))


def _error_fields(errors, n: int) -> dict[str, np.ndarray]:
    return {
        name: np.broadcast_to(np.asarray(getattr(errors, name), dtype=float), (n,))
        for name in ERROR_NAMES
    }


def _refusal(limits: JointLimits, dt: float, fields: dict) -> EmptyRobustKernelError | None:
    """Why the core refuses these errors (its first joint without a robust kernel), or
    ``None`` where every joint has one. Any other error (bad limits or errors) propagates."""
    try:
        check_robust_kernel(limits, dt, core.ErrorBounds(**fields))
    except EmptyRobustKernelError as refusal:
        return refusal
    return None


#: Bisection steps for the largest acceleration error a joint's robust kernel admits.
BISECTION_STEPS = 30

#: Per joint and state errors ``(j, eq, edq)``: a bracket ``(low, high)`` of the largest
#: admitted acceleration error (``low`` admitted, ``high`` refused).
Brackets = dict[tuple[int, float, float], tuple[float, float]]


def _largest_admitted(joint: JointLimits, dt: float, own: dict[str, float]) -> tuple[float, float]:
    """Bracket ``(low, high)`` of the largest acceleration error the core admits for one
    joint with its state errors ``own`` (refused at ``own["ddq"]``, admitted at zero)."""
    low, high = 0.0, own["ddq"]
    for _ in range(BISECTION_STEPS):
        middle = 0.5 * (low + high)
        admitted = _refusal(joint, dt, {**own, "ddq": middle}) is None
        low, high = (middle, high) if admitted else (low, middle)
    return low, high


def admissible_errors(limits: JointLimits, dt: float, errors, q, dq, brackets=None):
    """``errors`` with each joint's acceleration error lowered to what the core accepts.

    Returns the errors actually usable and, per joint, whether they were lowered. The core
    names the joints it refuses (:class:`core.EmptyRobustKernelError`, its ``joint``), one
    at a time; each keeps the largest acceleration error it accepts, found by bisection
    (``BISECTION_STEPS`` halvings of ``[0, E]``), and no error at all if it refuses even a
    zero acceleration error (then it gets the nominal bounds). Whether the core accepts
    does not depend on the state (its kernel conditions are on the parameters only) and
    grows with the error, so ``brackets`` (updated in place) lets later calls with the same
    joint and state errors skip the bisection when their error is at least the refused end.

    Raises:
        InvalidStateError: ``q`` or ``dq`` is not finite or does not broadcast: a bad state
            is the caller's error, never taken for a missing robust kernel.
    """
    n = limits.n_joints
    check_state(q, dq, limits)
    brackets = {} if brackets is None else brackets
    fields = _error_fields(errors, n)
    usable = {name: value.copy() for name, value in fields.items()}
    lowered = np.zeros(n, dtype=bool)
    for j in range(n):
        own = {name: float(value[j]) for name, value in fields.items()}
        bracket = brackets.get((j, own["q"], own["dq"]))
        if bracket is not None and own["ddq"] >= bracket[1]:
            lowered[j], usable["ddq"][j] = True, bracket[0]
    while (refusal := _refusal(limits, dt, usable)) is not None:
        j = refusal.joint
        joint = _joint(limits, j)
        own = {name: float(value[j]) for name, value in fields.items()}
        lowered[j] = True
        if _refusal(joint, dt, {**own, "ddq": 0.0}) is not None:
            for value in usable.values():
                value[j] = 0.0
            continue
        brackets[(j, own["q"], own["dq"])] = bracket = _largest_admitted(joint, dt, own)
        usable["ddq"][j] = bracket[0]
    return core.ErrorBounds(**usable), lowered


@dataclass(frozen=True)
class RobustViability:
    """Raw bounds of ``"robust_viability"`` (module docstring) for one limit set and ``dt``.

    Attributes:
        limits: Joint limits.
        dt: Time step of the bounds.
        errors: The error model: :class:`core.ErrorBounds`, or a callable
            ``(q, dq) -> ErrorBounds`` evaluated at every state; zero errors by default.
    """

    limits: JointLimits
    dt: float
    errors: core.ErrorBounds | Callable[[np.ndarray, np.ndarray], core.ErrorBounds] | None = None
    _brackets: Brackets = field(default_factory=dict, repr=False, compare=False)
    _calculator: core.RobustAccBoundsCalculator | None = field(
        default=None, init=False, repr=False, compare=False
    )

    def _robust_info(self, q, dq, errors: core.ErrorBounds) -> core.RobustAccBounds:
        """The robust bounds for ``errors`` by the calculator kept from the previous step:
        built once, then only its error-dependent part is redone when the errors change
        (:meth:`core.RobustAccBoundsCalculator.with_errors`)."""
        if self._calculator is None:
            calculator = core.RobustAccBoundsCalculator(self.limits, self.dt, errors)
        else:
            calculator = self._calculator.with_errors(errors)
        object.__setattr__(self, "_calculator", calculator)
        return calculator.with_info(q, dq)

    def _evaluate(self, q, dq) -> tuple[core.RobustAccBounds, np.ndarray, np.ndarray]:
        """The robust bounds, the acceleration error bound they protect against per joint,
        and where it had to be lowered for want of a robust kernel."""
        errors = self.errors if self.errors is not None else core.ErrorBounds()
        if callable(errors):
            errors = errors(q, dq)
        lowered = np.zeros(self.limits.n_joints, dtype=bool)
        try:
            info = self._robust_info(q, dq, errors)
        except EmptyRobustKernelError:
            errors, lowered = admissible_errors(self.limits, self.dt, errors, q, dq, self._brackets)
            info = self._robust_info(q, dq, errors)
        return info, _error_fields(errors, self.limits.n_joints)["ddq"].copy(), lowered

    def __call__(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        """The robust bounds before the empty-interval policy (the tightest constraints)."""
        info, _, _ = self._evaluate(q, dq)
        return info.lower.max(axis=0), info.upper.min(axis=0)

    def resolved(self, q, dq) -> AccelerationBounds:
        """The bounds after the policy, with the error bounds used and the lowered joints."""
        info, acc_error, lowered = self._evaluate(q, dq)
        return AccelerationBounds(info.lb, info.ub, info.repaired, acc_error, lowered)


@dataclass(frozen=True)
class TightenedViability:
    """Raw bounds of ``"tightened_viability"``: Algorithm 3's ``[lb + E, ub - E]``.

    The applied acceleration ``a + e`` then stays inside Algorithm 3's interval, so the next
    state is in ``Vc``; but the bounds of later steps assume full braking ``|ddq_min|``,
    while against ``e = +E`` only ``|ddq_min| - E`` is available: near the boundary of
    ``Vc`` the tightened interval is empty and the joint cannot be held (the robust kernel
    is ``Vc`` with the reduced braking, see :func:`core.robust_acc_bounds`). State errors of
    the error model are ignored.

    Attributes:
        limits: Joint limits.
        dt: Time step of the bounds.
        errors: The error model, as for :class:`RobustViability`.
    """

    limits: JointLimits
    dt: float
    errors: core.ErrorBounds | Callable[[np.ndarray, np.ndarray], core.ErrorBounds] | None = None

    _nominal: RawBounds = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_nominal", Viability(self.limits, self.dt))

    def __call__(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        errors = self.errors if self.errors is not None else core.ErrorBounds()
        if callable(errors):
            errors = errors(q, dq)
        lb, ub = self._nominal(q, dq)
        acc_error = _error_fields(errors, self.limits.n_joints)["ddq"]
        return lb + acc_error, ub - acc_error


#: method -> factory ``(limits, dt, errors) -> raw bounds (q, dq) -> (lb, ub)``; ``lb > ub``
#: allowed. Only the methods of :data:`ERROR_MODEL_METHODS` use ``errors``.
METHODS: dict[str, Callable[..., RawBounds]] = {
    "naive": _from_function(naive_acc_bounds),
    "viability": Viability,
    "viability_settle": partial(Viability, settle=True),
    "braking": _from_function(braking_distance_acc_bounds),
    "robust_viability": RobustViability,
    "tightened_viability": TightenedViability,
}
#: The methods that take an error model.
ERROR_MODEL_METHODS = ("robust_viability", "tightened_viability")

_NAME = re.compile(r"(?P<method>[a-z]+(?:_[a-z]+)*?)(?:_x(?P<multiple>[0-9]+))?")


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


def takes_error_model(name: str) -> bool:
    """Whether the bounds of ``name`` (``"robust_viability_x2"``, ...) protect against an error
    model: its method is one of :data:`ERROR_MODEL_METHODS` (the others ignore the errors)."""
    return parse_method(name)[0] in ERROR_MODEL_METHODS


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
        method: A key of :data:`METHODS`, e.g. ``"viability"``.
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


def bounds_provider(name: str, limits: JointLimits, dt, errors=None) -> BoundsProvider:
    """Provider for ``name`` (``"naive"``, ``"viability_x5"``, ...) at control time step ``dt``.

    ``errors`` is the error model of the robust method (see :class:`RobustViability`); the
    bounds of ``"robust_viability_x<k>"`` use ``k dt`` while the errors keep their meaning.

    Raises:
        ValueError: unknown method name, ``dt`` not finite and positive, or ``errors`` given
            to a method that does not use them; :class:`core.InvalidLimitsError`
            (``field="dddq_max"``) for limits with a finite jerk limit (module docstring).
    """
    method, multiple = parse_method(name)
    bound_dt = multiple * check_time_step(dt)
    refuse_jerk_limits(limits, f"the bounds provider {name!r} (controllers.bounds)")
    if errors is not None and not takes_error_model(name):
        raise ValueError(f"method {name!r} takes no error model")
    with warnings.catch_warnings():
        if multiple > 1:
            # The paper's larger-dt variants (Fig. 4b, 4d) are baselines: at k dt a joint may
            # violate its condition, which is what the scenarios and the study outside (11)
            # measure, not a mistake to warn about.
            warnings.simplefilter("ignore", core.ConditionWarning)
        bounds = METHODS[method](limits, bound_dt, errors)
    return BoundsProvider(name, method, multiple, limits, bound_dt, bounds)
