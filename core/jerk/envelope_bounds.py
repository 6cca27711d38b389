"""The jerk-limited bounds with a velocity envelope (docs/velocity_envelope.md).

The envelope (:class:`core.envelope.VelocityEnvelope`) asks ``lower(q_k) <= v_k <=
upper(q_k)`` at every sample. Its ``min(V, .)`` layer is a constant velocity limit: the
bounds of :mod:`core.jerk.bounds` are computed for ``dq_max' = min(dq_max, V - margin)``.
Its position-dependent layer is one more upper-side constraint along greedy braking (which
stays the lowest continuation, and the constraint a down-set of ``a_0``), whose bound
:mod:`core.jerk.kernel.envelope` finds; the lower side is the mirror. Both join the
``PEAK_VELOCITY`` rows of :class:`~core.jerk.bounds.JerkAccBounds` (the sampled velocity's
constraints). Empty intervals follow :mod:`core.jerk.bounds`' policy.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import numpy.typing as npt

from core.envelope import VelocityEnvelope
from core.jerk.bounds import JerkAccBounds, JerkConstraint, jerk_acc_bounds_with_info
from core.limits import FloatArray, JointLimits

__all__ = ["constant_velocity_limits", "envelope_jerk_bounds_with_info"]


def constant_velocity_limits(limits: JointLimits) -> JointLimits:
    """``limits`` without their envelope, ``dq_max`` narrowed to ``V - margin``."""
    envelope = limits.velocity_envelope
    assert envelope is not None
    dq_max = np.minimum(limits.dq_max, envelope.v_max - envelope.margin)
    return JointLimits(
        limits.q_min, limits.q_max, dq_max, limits.ddq_max, limits.ddq_min, limits.dddq_max
    )


def _side(
    q: FloatArray,
    dq: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    jerk_step: FloatArray,
    braking: FloatArray,
    dt: float,
    envelope: VelocityEnvelope,
    q_upper: FloatArray,
) -> FloatArray:
    """The envelope's upper bound on the command toward ``q_upper``, per item."""
    from core.jerk.kernel.envelope import fill_envelope_upper

    shape = q.shape
    rows = np.stack(
        [
            np.broadcast_to(row, shape).ravel()
            for row in (envelope.offset + envelope.margin, envelope.decel, q_upper, envelope.margin)
        ]
    )

    def flat(array: npt.ArrayLike) -> FloatArray:
        return np.array(np.broadcast_to(array, shape), dtype=np.float64).ravel()

    out = np.empty(q.size)
    fill_envelope_upper(
        flat(q), flat(dq), flat(lo), flat(hi), flat(jerk_step), flat(braking), dt, rows, out
    )
    return out.reshape(shape)


def envelope_jerk_bounds_with_info(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    ddq_prev: npt.ArrayLike,
    limits: JointLimits,
    dt: float,
) -> JerkAccBounds:
    """:func:`core.jerk_acc_bounds_with_info` for limits with a velocity envelope."""
    envelope = limits.velocity_envelope
    assert envelope is not None
    base = jerk_acc_bounds_with_info(q, dq, ddq_prev, constant_velocity_limits(limits), dt)
    shape = base.lb.shape
    q_arr = np.broadcast_to(np.asarray(q, dtype=np.float64), shape)
    dq_arr = np.broadcast_to(np.asarray(dq, dtype=np.float64), shape)
    window, acceleration = JerkConstraint.WINDOW, JerkConstraint.ACCELERATION
    lo = np.maximum(base.lower[window], base.lower[acceleration])
    hi = np.minimum(base.upper[window], base.upper[acceleration])
    open_window = lo <= hi
    lo_safe = np.where(open_window, lo, base.lb)
    hi_safe = np.where(open_window, hi, base.lb)
    jerk_step = limits.dddq_max * dt
    ub_env = _side(
        q_arr, dq_arr, lo_safe, hi_safe, jerk_step, -limits.ddq_min, dt, envelope, envelope.q_upper
    )
    lb_env = -_side(
        -q_arr,
        -dq_arr,
        -hi_safe,
        -lo_safe,
        jerk_step,
        limits.ddq_max,
        dt,
        envelope,
        -envelope.q_lower,
    )
    upper = base.upper.copy()
    lower = base.lower.copy()
    velocity = JerkConstraint.PEAK_VELOCITY
    upper[velocity] = np.where(open_window, np.minimum(upper[velocity], ub_env), upper[velocity])
    lower[velocity] = np.where(open_window, np.maximum(lower[velocity], lb_env), lower[velocity])
    raw_lb = lower.max(axis=0)
    raw_ub = upper.min(axis=0)
    empty = open_window & ~base.repaired & (raw_lb > raw_ub)
    point = 0.5 * (np.clip(raw_lb, lo_safe, hi_safe) + np.clip(raw_ub, lo_safe, hi_safe))
    keep = base.repaired | ~open_window
    lb = np.where(keep, base.lb, np.where(empty, point, raw_lb))
    ub = np.where(keep, base.ub, np.where(empty, point, raw_ub))
    conflict = base.conflict | (empty & (raw_lb > lo) & (raw_ub < hi))
    return replace(
        base,
        lb=lb,
        ub=ub,
        lower=lower,
        upper=upper,
        repaired=base.repaired | empty,
        conflict=conflict,
    )
