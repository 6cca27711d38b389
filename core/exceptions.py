"""Exceptions raised by the core package.

Every error is a :class:`ValueError` subclass so that callers following the
``core`` contract (``ValueError`` on bad input) can catch it without importing
this module.
"""


class BoundsError(ValueError):
    """Base class of every error raised by :mod:`core`."""


class InvalidLimitsError(BoundsError):
    """Joint limits are non-finite or inconsistent; the message names field and joint."""


class InvalidStateError(BoundsError):
    """A joint state or time step is non-finite, non-positive or of the wrong shape."""


class InvalidErrorBoundsError(BoundsError):
    """Error magnitudes are negative, non-finite or of the wrong shape; names field and joint."""


class EmptyRobustKernelError(BoundsError):
    """No measured state admits a robust acceleration: the message names the joint and why."""


class InvalidOutputError(BoundsError):
    """``out=`` arrays the bounds cannot be written into as given: not a pair of writable
    C-contiguous float64 arrays of the result's shape, or sharing memory with each other or
    with the state."""
