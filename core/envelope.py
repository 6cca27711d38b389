"""A position-dependent velocity limit: the velocity envelope of libfranka's form.

Per joint, the velocity at every sample must lie in ``[lower(q), upper(q)]`` with

    upper(q) = min(V, max(0, -offset + sqrt(2 decel (q_upper - q)))) - margin
    lower(q) = max(-V, min(0, offset - sqrt(2 decel (q - q_lower)))) + margin

(libfranka's ``getUpperJointVelocityLimits`` / ``getLowerJointVelocityLimits``; beyond
``q_upper`` the square root has no real value and ``upper`` is ``-margin``, as libfranka's
``max(0, NaN)`` gives, mirrored beyond ``q_lower``). ``upper`` is non-increasing in ``q`` and
``lower`` non-decreasing, the property the jerk-limited bounds rely on
(docs/velocity_envelope.md). The envelope is carried by :class:`core.JointLimits`
(``velocity_envelope=``); only the jerk-limited bounds honour it, every other model refuses
it (:func:`core.limits.refuse_velocity_envelope`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core.exceptions import InvalidLimitsError
from core.vectors import FloatArray, ValueEquality, joint_vector

__all__ = ["VelocityEnvelope"]

#: libfranka's distance of the commanded velocity from the envelope [rad/s].
LIBFRANKA_MARGIN = 1e-3


@dataclass(frozen=True, eq=False, init=False)
class VelocityEnvelope(ValueEquality):
    """The velocity envelope of ``n`` joints (see the module).

    Attributes:
        v_max: Constant velocity limit ``V`` [rad/s], ``> margin``.
        offset: Velocity offset [rad/s], ``>= 0``.
        decel: Deceleration of the square-root branch [rad/s^2], ``> 0``.
        q_upper: Position where the upper branch reaches ``-offset`` [rad].
        q_lower: Position where the lower branch reaches ``offset`` [rad], ``< q_upper``.
        margin: Subtracted from ``upper`` and added to ``lower`` [rad/s], ``>= 0``.

    Scalars broadcast like :class:`core.JointLimits`; invalid values raise
    :class:`~core.exceptions.InvalidLimitsError` naming the field and the joint.
    """

    v_max: FloatArray
    offset: FloatArray
    decel: FloatArray
    q_upper: FloatArray
    q_lower: FloatArray
    margin: FloatArray

    def __init__(
        self,
        v_max: npt.ArrayLike,
        offset: npt.ArrayLike,
        decel: npt.ArrayLike,
        q_upper: npt.ArrayLike,
        q_lower: npt.ArrayLike,
        margin: npt.ArrayLike = LIBFRANKA_MARGIN,
    ) -> None:
        raw = {
            "v_max": v_max,
            "offset": offset,
            "decel": decel,
            "q_upper": q_upper,
            "q_lower": q_lower,
            "margin": margin,
        }
        arrays = {name: joint_vector(name, value) for name, value in raw.items()}
        n = max(array.size for array in arrays.values())
        for name, array in arrays.items():
            if array.size not in (1, n):
                raise InvalidLimitsError(
                    f"velocity envelope fields do not broadcast to one joint count: {name}",
                    field=name,
                )
            array = np.broadcast_to(array, (n,)).copy()
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        checks = {
            "margin": self.margin >= 0.0,
            "v_max": self.v_max > self.margin,
            "offset": self.offset >= 0.0,
            "decel": self.decel > 0.0,
            "q_upper": self.q_upper > self.q_lower,
        }
        for name, ok in checks.items():
            bad = np.flatnonzero(~ok)
            if bad.size:
                j = int(bad[0])
                raise InvalidLimitsError(
                    f"velocity envelope {name}[{j}]={getattr(self, name)[j]!r} is invalid "
                    "(v_max > margin >= 0, offset >= 0, decel > 0, q_upper > q_lower)",
                    field=name,
                    joint=j,
                    value=float(getattr(self, name)[j]),
                )

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return self.v_max.size

    def upper(self, q: npt.ArrayLike) -> FloatArray:
        """``upper(q)``, broadcasting over leading axes (``-margin`` beyond ``q_upper``)."""
        room = self.q_upper - np.asarray(q, dtype=np.float64)
        with np.errstate(invalid="ignore"):
            branch = np.where(room >= 0.0, np.sqrt(2.0 * self.decel * room) - self.offset, 0.0)
        return np.minimum(self.v_max, np.maximum(0.0, branch)) - self.margin

    def lower(self, q: npt.ArrayLike) -> FloatArray:
        """``lower(q)``, the mirror of :meth:`upper`."""
        return -self.mirrored().upper(-np.asarray(q, dtype=np.float64))

    def mirrored(self) -> VelocityEnvelope:
        """The envelope of the mirrored joint ``q -> -q`` (``lower`` and ``upper`` swap)."""
        return VelocityEnvelope(
            self.v_max, self.offset, self.decel, -self.q_lower, -self.q_upper, self.margin
        )

    def as_dict(self) -> dict[str, list[float]]:
        """Plain-Python view, for JSON and TOML output."""
        return {
            "v_max": self.v_max.tolist(),
            "offset": self.offset.tolist(),
            "decel": self.decel.tolist(),
            "q_upper": self.q_upper.tolist(),
            "q_lower": self.q_lower.tolist(),
            "margin": self.margin.tolist(),
        }
