"""The error model of the robust bounds: bounded acceleration and state-estimation errors.

Per joint, the acceleration applied over a step is the command plus ``e(t)`` with
``|e(t)| <= ddq`` at every instant (tracking or model error, or the drift of the forward
dynamics while a torque is held), and the measured state ``(q_hat, dq_hat)`` is within
``q`` and ``dq`` of the true one. :class:`ErrorBounds` holds these three magnitudes;
:mod:`core.robust` turns them into acceleration bounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .exceptions import BoundsError


class InvalidErrorBoundsError(BoundsError):
    """Error magnitudes are negative, non-finite or of the wrong shape; names field and joint."""


class EmptyRobustKernelError(BoundsError):
    """No measured state admits a robust acceleration: the message names the joint and why."""


def _as_error_vector(name: str, value) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise InvalidErrorBoundsError(f"{name} must be numeric: {error}") from None
    if array.ndim > 1:
        raise InvalidErrorBoundsError(
            f"{name} must be a scalar or a 1-D array, got shape {array.shape}"
        )
    array = np.atleast_1d(array)
    bad = np.flatnonzero(~(np.isfinite(array) & (array >= 0.0)))
    if bad.size:
        j = bad[0]
        raise InvalidErrorBoundsError(
            f"{name}[{j}] must be finite and non-negative, got {array[j]}"
        )
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class ErrorBounds:
    """Bounds on the errors of one step, per joint (scalars apply to every joint).

    Attributes:
        ddq: ``E``, bound on the acceleration error ``|e(t)|`` over the step [rad/s^2].
        q: ``eq``, bound on the position estimation error ``|q - q_hat|`` [rad].
        dq: ``edq``, bound on the velocity estimation error ``|dq - dq_hat|`` [rad/s].

    All zero (the default) gives the nominal bounds of Algorithm 3 exactly.
    """

    ddq: np.ndarray = 0.0
    q: np.ndarray = 0.0
    dq: np.ndarray = 0.0

    def __post_init__(self) -> None:
        for name in ("ddq", "q", "dq"):
            object.__setattr__(self, name, _as_error_vector(name, getattr(self, name)))

    def per_joint(self, n_joints: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(E, eq, edq)``, each of shape ``(n_joints,)``; raises if a length does not match."""
        out = []
        for name in ("ddq", "q", "dq"):
            array = getattr(self, name)
            if array.size not in (1, n_joints):
                raise InvalidErrorBoundsError(
                    f"{name} has {array.size} entries for {n_joints} joints"
                )
            out.append(np.broadcast_to(array, (n_joints,)))
        return tuple(out)
