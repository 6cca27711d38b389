"""The error model of the robust bounds: bounded acceleration and state-estimation errors.

Per joint, the acceleration applied over a step is the command plus ``e(t)`` with
``|e(t)| <= ddq`` at every instant (tracking or model error, or the drift of the forward
dynamics while a torque is held), and the measured state ``(q_hat, dq_hat)`` is within
``q`` and ``dq`` of the true one. :class:`ErrorBounds` holds these three magnitudes;
:mod:`core.robust.bounds` turns them into acceleration bounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core.exceptions import InvalidErrorBoundsError
from core.vectors import FloatArray, ValueEquality, joint_vector


def _non_negative(array: FloatArray) -> npt.NDArray[np.bool_]:
    """An error bound is finite and non-negative."""
    return np.isfinite(array) & (array >= 0.0)


@dataclass(frozen=True, eq=False, init=False)
class ErrorBounds(ValueEquality):
    """Bounds on the errors of one step, per joint (scalars apply to every joint).

    Attributes:
        ddq: ``E``, bound on the acceleration error ``|e(t)|`` over the step [rad/s^2].
        q: ``eq``, bound on the position estimation error ``|q - q_hat|`` [rad].
        dq: ``edq``, bound on the velocity estimation error ``|dq - dq_hat|`` [rad/s].

    All zero (the default) gives the nominal bounds of Algorithm 3 exactly. The constructor
    takes scalars or sequences; the attributes are read-only float64 arrays.
    """

    ddq: FloatArray
    q: FloatArray
    dq: FloatArray

    def __init__(
        self, ddq: npt.ArrayLike = 0.0, q: npt.ArrayLike = 0.0, dq: npt.ArrayLike = 0.0
    ) -> None:
        for name, value in (("ddq", ddq), ("q", q), ("dq", dq)):
            error = joint_vector(
                name,
                value,
                InvalidErrorBoundsError,
                admits=_non_negative,
                refusal="must be finite and non-negative, got {value}",
            )
            object.__setattr__(self, name, error)

    def per_joint(self, n_joints: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(E, eq, edq)``, each of shape ``(n_joints,)``; raises if a length does not match."""

        def one(name: str, array: FloatArray) -> FloatArray:
            if array.size not in (1, n_joints):
                raise InvalidErrorBoundsError(
                    f"{name} has {array.size} entries for {n_joints} joints", field=name
                )
            return np.broadcast_to(array, (n_joints,))

        return one("ddq", self.ddq), one("q", self.q), one("dq", self.dq)
