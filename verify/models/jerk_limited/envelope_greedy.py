"""Reference for the jerk-limited bounds with a velocity envelope: greedy braking simulated
step by step over the whole stop, and bisection on ``a_0`` (docs/velocity_envelope.md).

Independent of :mod:`core`'s kernels: it shares with them only the argument that greedy
braking ``a_k = max(a_{k-1} - J dt, ddq_min)`` is the lowest continuation of ``a_0`` (which
carries to the envelope because ``upper`` falls as ``q`` rises), not the closed forms, the
reduction of the envelope to candidate samples or the narrowed velocity limit. Per step it
checks, along greedy braking, the position in continuous time (the apex of the step's
parabola), the sampled velocity against ``dq_max`` and against libfranka's ``upper(q)``
written out literally (``upper = -margin`` where the square root has no real value), for
:func:`horizon_steps` steps, after which the velocity is below ``-margin`` for good and no
upper-side constraint can fail. The lower side is the mirror.

Plain numpy over a batch of items (one joint each); parameters are per item.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: Bisection rounds on ``a_0`` (a window of width up to ``2 ddq_max`` shrinks below 1e-13).
ROUNDS = 60


@dataclass(frozen=True)
class EnvelopeJoint:
    """One joint's limits and envelope, per item (arrays of one shape)."""

    q_min: np.ndarray
    q_max: np.ndarray
    dq_max: np.ndarray
    ddq_max: np.ndarray
    ddq_min: np.ndarray
    jerk: np.ndarray
    v_max: np.ndarray
    offset: np.ndarray
    decel: np.ndarray
    q_upper: np.ndarray
    q_lower: np.ndarray
    margin: np.ndarray

    def mirrored(self) -> EnvelopeJoint:
        """The joint seen through ``q -> -q``."""
        return EnvelopeJoint(
            -self.q_max,
            -self.q_min,
            self.dq_max,
            -self.ddq_min,
            -self.ddq_max,
            self.jerk,
            self.v_max,
            self.offset,
            self.decel,
            -self.q_lower,
            -self.q_upper,
            self.margin,
        )


def libfranka_upper(q: np.ndarray, joint: EnvelopeJoint) -> np.ndarray:
    """``min(V, max(0, -offset + sqrt(2 decel (q_upper - q)))) - margin``, 0 inside the
    ``max`` where the root is not real."""
    room = joint.q_upper - q
    root = np.sqrt(np.maximum(2.0 * joint.decel * room, 0.0))
    inner = np.where(room >= 0.0, -joint.offset + root, 0.0)
    return np.minimum(joint.v_max, np.maximum(0.0, inner)) - joint.margin


def horizon_steps(joint: EnvelopeJoint, dq: np.ndarray, dt: float) -> int:
    """Steps after which greedy braking from any command of the window has velocity below
    ``-margin`` and a command at ``ddq_min``: the ramp from ``ddq_max`` down, then full
    braking from the largest velocity it can reach."""
    s = joint.jerk * dt
    ramp = np.ceil((joint.ddq_max - joint.ddq_min) / s) + 1.0
    top = np.abs(dq) + joint.ddq_max * dt * ramp
    brake = np.ceil((top + joint.margin) / (-joint.ddq_min * dt)) + 1.0
    return math.ceil(float(np.max(ramp + brake))) + 2


def upper_side_holds(
    q: np.ndarray, dq: np.ndarray, a0: np.ndarray, joint: EnvelopeJoint, dt: float, steps: int
) -> np.ndarray:
    """Whether greedy braking from ``a0`` keeps every upper-side constraint."""
    s = joint.jerk * dt
    p, v, g = q.copy(), dq.copy(), a0.copy()
    ok = np.ones(q.shape, dtype=bool)
    for _ in range(steps):
        p1 = p + v * dt + 0.5 * g * dt * dt
        v1 = v + g * dt
        turning = (v > 0.0) & (v1 < 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            apex = np.where(turning, p + v * v / (-2.0 * g), p)
        peak = np.maximum(np.maximum(p, p1), apex)
        ok &= peak <= joint.q_max
        ok &= v1 <= joint.dq_max
        ok &= v1 <= libfranka_upper(p1, joint)
        p, v, g = p1, v1, np.maximum(g - s, joint.ddq_min)
    return ok


def upper_bound(
    q: np.ndarray, dq: np.ndarray, lo: np.ndarray, hi: np.ndarray, joint: EnvelopeJoint, dt: float
) -> np.ndarray:
    """The largest ``a_0`` in ``[lo, hi]`` whose greedy braking holds (``-inf``: none)."""
    steps = horizon_steps(joint, dq, dt)
    all_ok = upper_side_holds(q, dq, hi, joint, dt, steps)
    none_ok = ~upper_side_holds(q, dq, lo, joint, dt, steps)
    a, b = lo.copy(), hi.copy()
    for _ in range(ROUNDS):
        mid = 0.5 * (a + b)
        holds = upper_side_holds(q, dq, mid, joint, dt, steps)
        a = np.where(holds, mid, a)
        b = np.where(holds, b, mid)
    return np.where(all_ok, hi, np.where(none_ok, -np.inf, a))


def greedy_envelope_interval(
    q: np.ndarray,
    dq: np.ndarray,
    a_prev: np.ndarray,
    joint: EnvelopeJoint,
    dt: float,
    side: Callable[..., np.ndarray] = upper_bound,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(L, U, saveable)``: the two sides' bounds inside the jerk window and the acceleration
    limits, and whether ``L <= U`` (a non-empty window in which both sides hold). ``side``
    finds one side's bound, with the signature of :func:`upper_bound` (the default)."""
    s = joint.jerk * dt
    lo = np.maximum(a_prev - s, joint.ddq_min)
    hi = np.minimum(a_prev + s, joint.ddq_max)
    window = lo <= hi
    lo_w, hi_w = np.where(window, lo, 0.0), np.where(window, hi, 0.0)
    upper = side(q, dq, lo_w, hi_w, joint, dt)
    lower = -side(-q, -dq, -hi_w, -lo_w, joint.mirrored(), dt)
    return lower, upper, window & (lower <= upper)
