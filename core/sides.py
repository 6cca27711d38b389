"""The mirror that turns every two-sided bound into two one-sided ones.

Each constraint of problem (12) bounds the acceleration from above because of the upper
limit and from below because of the lower one. The lower bound is the upper bound of the
mirrored joint ``q -> -q`` (eqs. (8)-(9), (13), (23) and Algorithms 1-2 are symmetric this
way), so each kernel of this package is written once, for the upper side, in terms of

* ``d``: distance to the limit (``q_max - q``, or ``q - q_min`` when mirrored),
* ``v``: velocity toward the limit (``dq``, or ``-dq`` when mirrored),
* ``brake``: the largest deceleration available away from the limit
  (``-ddq_min`` toward ``q_max``, ``ddq_max`` toward ``q_min``),
* ``acc``: the acceleration limit toward the limit (``ddq_max``, or ``-ddq_min``).

Both sides are stacked on a leading axis of length 2, so that one pass of vectorised numpy
computes both bounds: side 0 is the upper side, side 1 the mirrored lower side, and
``lb = -bound[LOWER]``, ``ub = bound[UPPER]``. Everything that depends only on the limits
and the time step is precomputed in :class:`StepConstants`, as arrays of the full side
shape: numpy operations between equal-shape arrays are the cheapest for small inputs.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .limits import JointLimits

UPPER, LOWER = 0, 1

_SIGN = np.array([1.0, -1.0])


class StepConstants(NamedTuple):
    """Limit- and step-only terms, each of shape ``(2, 1, ..., 1, n)`` (side axis first)."""

    limit: np.ndarray  # q_max and -q_min
    brake: np.ndarray  # -ddq_min and ddq_max
    acc: np.ndarray  # ddq_max and -ddq_min
    sign: np.ndarray  # +1 and -1
    dt: np.ndarray
    inv_dt: np.ndarray
    half_inv_dt: np.ndarray
    two_over_dt2: np.ndarray  # 2 / dt^2, eq. (20)
    dq_max_over_dt: np.ndarray  # eq. (23)
    brake_dt: np.ndarray  # B dt, Algorithm 2
    brake_dt_sq: np.ndarray  # (B dt)^2
    four_brake: np.ndarray  # 4 B
    zero: np.ndarray

    @classmethod
    def build(
        cls, limits: JointLimits, dt: float, batch_ndim: int = 0, joint_axis: int = -1
    ) -> StepConstants:
        """Constants for ``limits`` and ``dt``, shaped to broadcast over ``batch_ndim`` axes.

        ``joint_axis`` is where the joint axis sits among the state axes: last by default,
        ``1`` (first state axis, after the side axis) for blocks laid out ``(joint, state)``.
        """
        n = limits.n_joints
        brake = np.stack([-limits.ddq_min, limits.ddq_max])
        full = np.ones((2, n))
        values = {
            "limit": np.stack([limits.q_max, -limits.q_min]),
            "brake": brake,
            "acc": np.stack([limits.ddq_max, -limits.ddq_min]),
            "sign": _SIGN[:, None] * full,
            "dt": dt * full,
            "inv_dt": full / dt,
            "half_inv_dt": full * (0.5 / dt),
            "two_over_dt2": full * (2.0 / (dt * dt)),
            "dq_max_over_dt": np.stack([limits.dq_max, limits.dq_max]) / dt,
            "brake_dt": brake * dt,
            "brake_dt_sq": (brake * dt) ** 2,
            "four_brake": 4.0 * brake,
            "zero": 0.0 * full,
        }
        shape = [2] + [1] * (batch_ndim + 1)
        shape[joint_axis] = n
        return cls(**{name: value.reshape(shape) for name, value in values.items()})


class SideState(NamedTuple):
    """A joint state seen from both limits, side axis first (shape ``(2, *batch, n)``).

    Attributes:
        d: Distance to the limit.
        v: Velocity toward the limit.
        dtv: ``dt v``, the distance covered in one step at constant velocity.
        two_d: ``2 d``; the position apex lies inside the step iff ``2 d < dt v``.
        v_over_dt: ``v / dt``.
    """

    d: np.ndarray
    v: np.ndarray
    dtv: np.ndarray
    two_d: np.ndarray
    v_over_dt: np.ndarray

    @classmethod
    def from_state(cls, q: np.ndarray, dq: np.ndarray, k: StepConstants) -> SideState:
        """Mirror ``(q, dq)`` toward each limit."""
        v = k.sign * dq
        d = k.limit - k.sign * q
        return cls(d, v, k.dt * v, d + d, k.inv_dt * v)
