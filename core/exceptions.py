"""Exceptions raised by the core package: the message for people, the fields for programs.

Every error is a :class:`ValueError` subclass so that callers following the ``core``
contract (``ValueError`` on bad input) can catch it without importing this module. Each
carries, as attributes, what its message says: the input ``field`` at fault (the name of
the argument or attribute, e.g. ``"q_max"``, ``"dq"``, ``"dt"``), the ``joint`` index
(``None`` when the error is not about one joint) and the offending ``value`` (``None``
when there is no single number to show, e.g. a shape). Callers branch on the type and
read the fields; the message is not an interface.

The errors pickle with their fields (they cross process boundaries in batch runs).
"""

from __future__ import annotations

from typing import Any


def _restore(cls: type[BoundsError], args: tuple[Any, ...], state: dict[str, Any]) -> BoundsError:
    """Rebuild a pickled error without calling its keyword-only constructor."""
    error = cls.__new__(cls, *args)
    error.args = args
    error.__dict__.update(state)
    return error


class BoundsError(ValueError):
    """Base class of every error raised by :mod:`core`."""

    def __reduce__(self) -> tuple[Any, ...]:
        return _restore, (type(self), self.args, self.__dict__)


class InputFieldError(BoundsError):
    """An input value the bounds cannot be computed for.

    Attributes:
        field: The argument or attribute at fault, e.g. ``"ddq_max"``, ``"q"``, ``"dt"``.
        joint: Its joint index, or ``None`` when the error is not about one joint.
        value: The offending number, or ``None`` (non-numeric input, a shape, ...).
    """

    def __init__(
        self, message: str, *, field: str, joint: int | None = None, value: float | None = None
    ) -> None:
        super().__init__(message)
        self.field = field
        self.joint = None if joint is None else int(joint)
        self.value = None if value is None else float(value)


class InvalidLimitsError(InputFieldError):
    """Joint limits are non-finite, inconsistent or outside the kernel's domain
    (:mod:`core.units`); ``field`` is the :class:`~core.JointLimits` attribute at fault."""


class InvalidStateError(InputFieldError):
    """A joint state (``field`` ``"q"``, ``"dq"``, ...) is not a real number (``None``, a
    string, a complex value), non-finite, or of a shape whose last axis is not the joint
    axis; or the time step is invalid (:class:`InvalidTimeStepError`)."""


class InvalidTimeStepError(InvalidStateError):
    """The time step (``field`` ``"dt"``) is not a finite positive real scalar. A subclass
    of :class:`InvalidStateError`, so that code catching a bad state catches it too."""


class InvalidErrorBoundsError(InputFieldError):
    """Error magnitudes are negative, non-finite or of the wrong shape; ``field`` is the
    :class:`~core.ErrorBounds` attribute at fault (``"ddq"``, ``"q"`` or ``"dq"``)."""


class InvalidOutputError(InputFieldError):
    """``out=`` arrays the bounds cannot be written into as given: not a pair of writable
    C-contiguous float64 arrays of the result's shape, or sharing memory with each other or
    with the state. ``field`` is ``"out"`` for the pair, ``"lb"`` or ``"ub"`` for one array."""


class ConditionWarning(UserWarning):
    """Limits built into a calculator fail the condition under which its bounds are exact
    (condition (11), its robust analogue or the jerk condition): the bounds may then admit
    commands with no feasible continuation. Emitted once per calculator built (the function
    forms cache their calculators: once per limits); the message names the joints."""


class EmptyRobustKernelError(BoundsError):
    """No measured state of a joint admits a robust acceleration (the robust kernel
    ``K_E`` of :mod:`core.robust.viability` leaves no room for the errors).

    Attributes:
        joint: The first joint refused.
        reason: Why, one key of :func:`core.robust.viability.empty_kernel_reasons`.
        ddq: The joint's acceleration error bound ``E`` (named as in
            :class:`~core.ErrorBounds`).
        q: Its position estimation error bound ``eq``.
        dq: Its velocity estimation error bound ``edq``.
    """

    def __init__(
        self, message: str, *, joint: int, reason: str, ddq: float, q: float, dq: float
    ) -> None:
        super().__init__(message)
        self.joint = int(joint)
        self.reason = reason
        self.ddq, self.q, self.dq = float(ddq), float(q), float(dq)
