"""The velocity envelope's bound on the command, one side, compiled (docs/velocity_envelope.md).

Toward ``q_upper`` a command ``a`` is admissible for the envelope iff greedy braking from it
(``g_0 = a``, ``g_k = max(g_{k-1} - s, -b)``) keeps ``v_k <= upper(q_k)`` at every sample
``k >= 1``. With ``c = offset + margin`` a sample violates it iff ``v_k > -margin`` and

    psi_k = (v_k + c)^2 - 2 decel (q_upper - q_k) > 0

(the envelope's ``min(V, .)`` is a constant velocity limit, handled by the caller). The check
is one pass over the ramp (at most ``(ddq_max - ddq_min) / s + 1`` samples, a constant of the
limits), then, at constant ``-b``, ``psi`` is a quadratic in the sample index ``j``
(coefficient of ``j^2``: ``b dt^2 (b - decel)``): its maximum over the samples with
``v > -margin`` is at an end of that range or, where it is concave, at one of the two
samples around its vertex. :func:`envelope_upper` bisects the admissible commands (a
down-set: every ``v_k`` and ``q_k`` rise with ``a``, ``upper`` falls with ``q``) to the
last representable step: a fixed number of checks, independent of the horizon.
"""

from __future__ import annotations

import math

import numpy as np

from core.kernel.jit import entry, kernel, shared

#: Bisection rounds: the window's width halves to below one ulp well before.
ROUNDS = 80


@kernel
def _psi(v, q, c, decel, q_upper):
    return (v + c) * (v + c) - 2.0 * decel * (q_upper - q)


@kernel
def _violates_at(j, q, v, beta, b, dt, c, decel, q_upper):
    """``psi > 0`` at the ``j``-th sample of full braking from ``(q, v)``."""
    vj = v - j * beta
    qj = q + j * v * dt - 0.5 * b * (j * dt) * (j * dt)
    return _psi(vj, qj, c, decel, q_upper) > 0.0


@shared
def violates(q, v, a, s, b, dt, c, decel, q_upper, margin):
    """Whether greedy braking from command ``a`` breaks ``v_k <= upper(q_k)`` at a sample."""
    g = a
    while True:
        q = q + v * dt + 0.5 * g * dt * dt
        v = v + g * dt
        if v > -margin and _psi(v, q, c, decel, q_upper) > 0.0:
            return True
        g = max(g - s, -b)
        if g == -b:
            break
    beta = b * dt
    if v <= -margin:
        return False
    last = math.ceil((v + margin) / beta) - 1.0
    if last < 1.0:
        return False
    if _violates_at(1.0, q, v, beta, b, dt, c, decel, q_upper):
        return True
    if _violates_at(last, q, v, beta, b, dt, c, decel, q_upper):
        return True
    curvature = beta * beta - decel * b * dt * dt
    if curvature < 0.0:
        slope = -2.0 * beta * (v + c) + 2.0 * decel * v * dt
        vertex = min(max(-slope / (2.0 * curvature), 1.0), last)
        for j in (math.floor(vertex), math.ceil(vertex)):
            if _violates_at(j, q, v, beta, b, dt, c, decel, q_upper):
                return True
    return False


@shared
def envelope_upper(q, v, lo, hi, s, b, dt, c, decel, q_upper, margin):
    """The largest command of ``[lo, hi]`` that :func:`violates` admits: ``+inf`` if all of
    it, ``-inf`` if none of it."""
    if not violates(q, v, hi, s, b, dt, c, decel, q_upper, margin):
        return np.inf
    if violates(q, v, lo, s, b, dt, c, decel, q_upper, margin):
        return -np.inf
    for _ in range(ROUNDS):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if violates(q, v, mid, s, b, dt, c, decel, q_upper, margin):
            hi = mid
        else:
            lo = mid
    return lo


@entry("void(f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8, f8[:, ::1], f8[::1])")
def fill_envelope_upper(q, v, lo, hi, s, b, dt, envelope, out):
    """:func:`envelope_upper` per item; ``envelope`` rows ``(c, decel, q_upper, margin)``."""
    for i in range(q.size):
        out[i] = envelope_upper(
            q[i],
            v[i],
            lo[i],
            hi[i],
            s[i],
            b[i],
            dt,
            envelope[0, i],
            envelope[1, i],
            envelope[2, i],
            envelope[3, i],
        )
