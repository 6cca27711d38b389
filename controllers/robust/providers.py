"""The raw bounds of the robust methods: problem (12) against bounded errors.

Each factory takes ``(limits, dt, errors)`` and returns the raw bounds ``(q, dq) -> (lb,
ub)`` of :data:`controllers.bounds.RawBounds`; the registry (:mod:`controllers.registry`)
names them:

* ``"robust_viability"``: the robust bounds (:func:`core.robust_acc_bounds`,
  :class:`RobustViability`) for an error model: acceleration errors ``|e(t)| <= E`` within
  the step and state errors, fixed (:class:`core.ErrorBounds`) or evaluated at every state
  (a callable ``(q, dq) -> ErrorBounds``, e.g. the held-torque drift of
  :class:`controllers.robust.torque_drift.HeldTorqueDrift`). With zero errors it is
  ``"viability"``;
* ``"tightened_viability"``: Algorithm 3 with each bound moved inward by the acceleration
  error, ``[lb + E, ub - E]``, the usual shortcut instead of robust bounds
  (:class:`TightenedViability`; same error models).

Joints without a robust kernel
------------------------------
The robust kernel of a joint is empty when its error is too large for its limits (e.g.
``E`` at least the braking capability ``|ddq_min|`` or ``ddq_max``): the core refuses such
errors, naming the joint and the reason (:class:`core.EmptyRobustKernelError`). For such
a joint the robust provider lowers the acceleration error to the largest the core accepts
(:func:`admissible_errors`; if even zero is refused, e.g. for a position error wider than
the range, all its errors become zero and it gets the nominal bounds of Algorithm 3) and
flags it in :attr:`controllers.bounds.AccelerationBounds.lowered`. Only that refusal is
handled so: a bad state, bad limits or bad errors raise as they do in the core. The
guarantee then holds only for errors up to the lowered value, not up to ``E``; but the
joint is still protected against as much error as any robust bound can be, rather than
against none, and the flag shows where the guarantee was reduced. Which joints lack a
kernel is decided by the core itself, joint by joint, only when the call for all joints is
refused; the other joints keep their errors.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import core
from core import EmptyRobustKernelError, JointLimits
from core.limits import check_state
from core.robust.viability import check_robust_kernel

from ..bounds import AccelerationBounds, RawBounds
from ..nominal.providers import Viability


def _joint(limits: JointLimits, j: int) -> JointLimits:
    """The limits of joint ``j`` alone."""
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
