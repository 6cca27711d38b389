"""The velocity envelope's bound on the command, one side, compiled (docs/velocity_envelope.md).

Seen from ``q_upper`` (distance ``d = q_upper - q``, velocity ``v`` toward it), a command ``a``
is admissible for the envelope iff greedy braking from it (``g_0 = a``,
``g_i = max(a - i s, -b)``) keeps ``v_k <= upper(q_k)`` at every sample ``k >= 1``. With
``c = offset + margin`` and ``x_k`` the displacement toward ``q_upper``, a sample violates it
iff ``v_k > -margin`` and

    psi_k = (v_k + c)^2 - 2 decel (d - x_k) > 0

(the envelope's ``min(V, .)`` is a constant velocity limit, in the table's ``dq_max``).
:func:`scan` checks the samples along greedy braking: the ramp (``m`` samples, at most
``(ddq_max - ddq_min) / s + 1``), then, at constant ``-b``, the candidates where ``psi`` (a
quadratic in the sample index) is largest. For a fixed ramp length ``m`` every ``v_k`` and
``x_k`` is affine in ``a``, so a violating sample's ``psi_k`` is a convex quadratic in ``a``,
increasing where ``v_k > -margin``: the commands of the ramp piece that the sample admits
end at a closed-form root. :func:`envelope_upper` starts at the top of the window and jumps
to the lowest such root among the violating candidates (or to the start of the ramp piece,
at most three pieces in the window), until the command is admissible: the sequence
decreases and every jump stays above the bound. Where rounding stalls it a short search
down from the last inadmissible command ends it. A window whose strongest braking leaves the
envelope by rounding only (admitted ``ROUNDING`` closer to ``q_upper``: a state on the
boundary, where that command is the one admissible) gives that command, as the peak position
does (:func:`core.jerk.kernel.sides.peak_position_bound`). docs/velocity_envelope.md, §3,
derives it.
"""

from __future__ import annotations

import math

import numpy as np

from core.jerk.table import ENV_C, ENV_DECEL, ENV_MARGIN, ENV_Q_LOWER, ENV_Q_UPPER
from core.kernel.jit import kernel, shared
from core.kernel.joints import clamp, to_kernel_units
from core.kernel.sides import ROUNDING
from core.units import TO_POSITION

#: Root jumps before the search of :func:`search_down` takes over (measured: two or three
#: on states near the envelope, docs/velocity_envelope.md).
ITERATIONS = 16
#: Rounds of that search's bisection: the bracket halves to adjacent floats well before.
ROUNDS = 80


@kernel
def _psi(v, x, d, c, decel):
    """``(v + c)^2 - 2 decel (d - x)``: positive where the sample is above the square root."""
    return (v + c) * (v + c) - 2.0 * decel * (d - x)


@kernel
def _threshold(a, v, x, alpha, gamma, d, c, decel, margin):
    """The smallest command of the ramp piece of ``a`` above which the violating sample
    ``(v, x)`` (slopes ``alpha = dv/da``, ``gamma = dx/da``) still violates.

    In ``delta = a' - a``: ``psi = alpha^2 delta^2 + 2 B delta + psi(a)`` with
    ``B = alpha (v + c) + decel gamma > 0``; its larger root is
    ``-psi(a) / (B + sqrt(B^2 - alpha^2 psi(a)))`` (no cancellation), and ``v`` falls to
    ``-margin`` at ``-(v + margin) / alpha``; the sample violates above the larger of the two.
    """
    psi = _psi(v, x, d, c, decel)
    delta_v = -(v + margin) / alpha
    big_b = alpha * (v + c) + decel * gamma
    disc = big_b * big_b - alpha * alpha * psi
    if disc < 0.0:
        return a + delta_v
    return a + max(-psi / (big_b + math.sqrt(disc)), delta_v)


@kernel
def ramp_count(a, s, b):
    """``m = max(ceil((a + b) / s), 1)``: the samples of greedy braking's ramp from ``a``."""
    return max(math.ceil((a + b) / s), 1.0)


@kernel
def piece_start(m, s, b):
    """The command below which the ramp has fewer than ``m`` samples: ``(m - 1) s - b``."""
    if m <= 1.0:
        return -b
    return (m - 1.0) * s - b


@shared
def scan(d, v, a, m, s, b, dt, c, decel, margin):
    """The lowest :func:`_threshold` of the samples that violate along greedy braking from
    ``a`` with a ramp of ``m`` samples; ``inf`` if none violates.

    The ramp's samples are checked one by one (``k <= m``: ``dv_k/da = k dt``,
    ``dx_k/da = k^2 dt^2 / 2``). At constant ``-b`` from the last of them ``(x_m, v_m)`` the
    ``j``-th later sample has ``v = v_m - j b dt``, ``x = x_m + j v_m dt - b (j dt)^2 / 2``
    (slopes ``m dt`` and ``m dt^2 (j + m / 2)``): ``psi`` is a quadratic in ``j`` with
    ``j^2`` coefficient ``b dt^2 (b - decel)``, so its largest value over the samples with
    ``v > -margin`` (``1 <= j <= ceil((v_m + margin) / (b dt)) - 1``) is at an end or, where
    it is concave, at one of the two samples around its vertex: those are checked.
    """
    x = 0.0
    k = 0.0
    low = math.inf
    while k < m:
        g = a if k == 0.0 else max(a - k * s, -b)
        x = x + v * dt + 0.5 * g * dt * dt
        v = v + g * dt
        k += 1.0
        if v > -margin and _psi(v, x, d, c, decel) > 0.0:
            low = min(low, _threshold(a, v, x, k * dt, 0.5 * k * k * dt * dt, d, c, decel, margin))
    beta = b * dt
    if v <= -margin:
        return low
    last = math.ceil((v + margin) / beta) - 1.0
    if last < 1.0:
        return low
    below = 1.0
    above = 1.0
    curvature = beta * beta - decel * b * dt * dt
    if curvature < 0.0:
        slope = -2.0 * beta * (v + c) + 2.0 * decel * v * dt
        vertex = min(max(-slope / (2.0 * curvature), 1.0), last)
        below = math.floor(vertex)
        above = math.ceil(vertex)
    alpha = m * dt
    for j in (1.0, last, below, above):
        vj = v - j * beta
        xj = x + j * v * dt - 0.5 * b * (j * dt) * (j * dt)
        if _psi(vj, xj, d, c, decel) > 0.0:
            gamma = m * dt * dt * (j + 0.5 * m)
            low = min(low, _threshold(a, vj, xj, alpha, gamma, d, c, decel, margin))
    return low


@kernel
def admits(d, v, a, s, b, dt, c, decel, margin):
    """Whether greedy braking from ``a`` keeps ``v_k <= upper(q_k)`` at every sample."""
    return scan(d, v, a, ramp_count(a, s, b), s, b, dt, c, decel, margin) == math.inf


@shared
def search_down(d, v, lo, a, s, b, dt, c, decel, margin):
    """The largest command of ``[lo, a)`` that :func:`admits`, ``lo`` admitted and ``a`` not:
    steps down from ``a`` growing fourfold from one ulp until one is admitted, then bisects
    the last step to adjacent floats."""
    step = a - np.nextafter(a, -math.inf)
    low = lo
    while True:
        candidate = max(a - step, lo)
        if candidate == lo or admits(d, v, candidate, s, b, dt, c, decel, margin):
            low = candidate
            break
        a = candidate
        step *= 4.0
    for _ in range(ROUNDS):
        mid = 0.5 * (low + a)
        if mid <= low or mid >= a:
            break
        if admits(d, v, mid, s, b, dt, c, decel, margin):
            low = mid
        else:
            a = mid
    return low


@shared
def envelope_upper(d, v, lo, hi, s, b, dt, c, decel, margin):
    """The largest command of ``[lo, hi]`` that :func:`admits`: ``+inf`` if all of it,
    ``-inf`` if none of it (``lo`` if it is admitted at the distance ``d + ROUNDING``).

    From ``a = hi``: the commands of ``a``'s ramp piece above the lowest threshold ``t`` of
    the violating samples (:func:`scan`) all violate, so the bound is at most
    ``max(t, piece start)``; the next command is that (below the piece start, the previous
    piece: its samples are evaluated with ``m - 1``), and the first admitted one is the
    bound. A jump that does not lower ``a`` (rounding), ``ITERATIONS`` jumps, or an end the
    check does not admit leave the rest to :func:`search_down`.
    """
    m = ramp_count(hi, s, b)
    top = scan(d, v, hi, m, s, b, dt, c, decel, margin)
    if top == math.inf:
        return math.inf
    if not admits(d, v, lo, s, b, dt, c, decel, margin):
        return lo if admits(d + ROUNDING, v, lo, s, b, dt, c, decel, margin) else -math.inf
    a = hi
    for _ in range(ITERATIONS):
        start = piece_start(m, s, b)
        if top > start:
            candidate = max(top, lo)
        else:
            candidate = max(start, lo)
            m -= 1.0
        if candidate >= a:
            break
        if candidate == lo:
            return lo
        top = scan(d, v, candidate, m, s, b, dt, c, decel, margin)
        a = candidate
        if top == math.inf:
            if admits(d, v, a, s, b, dt, c, decel, margin):
                return a
            break
    return search_down(d, v, lo, a, s, b, dt, c, decel, margin)


@kernel
def envelope_sides(q, v_up, v_lo, up, lo, acc_up, acc_lo, brake_up, brake_lo, dt, s, table, j):
    """The two sides of :func:`core.jerk.kernel.joints.jerk_joint_sides` with the envelope's
    bounds joined to their peak-velocity bounds (kernel units; ``q`` in the caller's).

    The commands are those of the jerk window within the acceleration limits; a window
    outside them (``ddq_prev`` beyond a limit by more than ``s``) is left to the interval's
    policy. The lower side is the mirror: distance ``q - q_lower``, the window negated.
    """
    w_hi = min(acc_up, up[0])
    w_lo = -min(acc_lo, lo[0])
    if w_lo > w_hi:
        return up, lo
    position = to_kernel_units(q, table[TO_POSITION, j])
    c, decel, margin = table[ENV_C, j], table[ENV_DECEL, j], table[ENV_MARGIN, j]
    d_up = clamp(table[ENV_Q_UPPER, j] - position)
    d_lo = clamp(position - table[ENV_Q_LOWER, j])
    ub = envelope_upper(d_up, v_up, w_lo, w_hi, s, brake_up, dt, c, decel, margin)
    lb = envelope_upper(d_lo, v_lo, -w_hi, -w_lo, s, brake_lo, dt, c, decel, margin)
    return (up[0], up[1], min(up[2], ub), up[3]), (lo[0], lo[1], min(lo[2], lb), lo[3])
