"""The jerk-limited settling bound, one side, in ramp units (docs/settling_bounds_jerk.md).

The state and units are those of :mod:`core.jerk.kernel.sides` (distance ``d``, velocity
``v`` toward the limit, braking capability ``b``, accelerations in ``s = dddq_max dt``). A
command ``a`` settles toward the limit iff a continuation ends *at rest at a sample without
reversing*: ``v_n = 0``, ``a_{n-1}`` in ``[-1, 0]`` (so the command 0 is jerk-admissible
next and the joint stays at rest), the sampled velocities never negative once positive, and
the position below the limit.

The lowest such stops are the one-parameter family (``c >= |a|`` real, ``K = floor(c)``)

    a_k = max(a - k, -b, k - c),   k = 0 .. K

(ramp down, hold ``-b``, ramp up to ``k - c`` in ``(-1, 0]`` at ``k = K``): for a fixed
length their velocities are pointwise the lowest, so their displacement is the smallest,
and the velocity is unimodal, so they never reverse. Their final velocity
``v + S(a, c)`` is continuous and non-increasing in ``c``, and the stop from ``a`` is the
``c`` where it is 0; its displacement is ``X(a) = -sum (k + 1/2) a_k``. ``S`` and ``X`` are
closed forms in ``(a, c)`` (:func:`stop_sums`). Where ``v + S(a, |a|) < 0`` no stop of the
family exists (the velocity never becomes positive under the lowest continuation, or it
must reverse): the side then imposes only the exact constraints of
:mod:`core.jerk.kernel.sides`.

The stop of a command is in closed form once it holds ``-b`` (:func:`held_length`), and by
a bracketed root search on ``c`` for shorter ones; the bound is a bracketed root search on
``a``. Each search has a fixed maximum number of steps: the work per side is bounded
independently of the length of the stop. The two searching functions are compiled once and
called (:func:`core.kernel.jit.shared`), not inlined into every entry point of the jerk loop,
which keeps the compilation of a cold first call short.
"""

from __future__ import annotations

import math

import numpy as np

from core.jerk.kernel.sides import peak_velocity_bound
from core.kernel.jit import kernel, shared

#: Iterations of a root search: every third one halves the bracket, so the bracket is
#: within :data:`WIDTH` of its first width before this count.
ITERATIONS = 150

#: A root search stops when its bracket is this fraction of its first width.
WIDTH = 2.0**-46


@kernel
def ramp_sum(x):
    """``P(x) = sum_{k >= 0} max(x - k, 0)``: with ``x = p + theta``, ``(p + 1)(p / 2 + theta)``."""
    if not x > 0.0:
        return 0.0
    p = np.floor(x)
    return (p + 1.0) * (0.5 * p + (x - p))


@kernel
def ramp_moment(x):
    """``Q(x) = sum_{k >= 0} (k + 1/2) max(x - k, 0)``.

    With ``x = p + theta``: ``theta (p + 1)^2 / 2 + p (p + 1)(2 p + 1) / 12``.
    """
    if not x > 0.0:
        return 0.0
    p = np.floor(x)
    return 0.5 * (x - p) * (p + 1.0) * (p + 1.0) + p * (p + 1.0) * (2.0 * p + 1.0) / 12.0


@kernel
def linear_moment(m, c):
    """``sum_{k=0}^{m} (k + 1/2)(k - c)`` (0 for ``m < 0``)."""
    if m < 0.0:
        return 0.0
    return (m + 1.0) * (m * (2.0 * m + 1.0) / 6.0 + 0.25 * m - 0.5 * c * (m + 1.0))


@kernel
def stop_sums(a, c, b):
    """``(S, X)`` of the stop ``a_k = max(a - k, -b, k - c)``, ``k = 0 .. floor(c)`` (``c >= |a|``).

    ``S = sum a_k`` (the change of velocity) and ``M = sum (k + 1/2) a_k``; with ``v_n = 0``
    the displacement is ``x_n = n v + sum (n - k - 1/2) a_k = -M``. The ``k1`` first terms
    (``k <= c - b``) are ``-b + max(0, a + b - k)``, the others ``(k - c) + max(0, a + c - 2 k)``
    (zero beyond ``floor(c)`` since ``a <= c``): sums of :func:`ramp_sum` and
    :func:`ramp_moment` shifted by ``k1``.
    """
    big_k = np.floor(c)
    k1 = min(max(np.floor(c - b) + 1.0, 0.0), big_k + 1.0)
    alpha = a + b
    tail = alpha - k1
    sum1 = -b * k1 + ramp_sum(alpha) - ramp_sum(tail)
    mom1 = -0.5 * b * k1 * k1 + ramp_moment(alpha) - ramp_moment(tail) - k1 * ramp_sum(tail)
    count = big_k - k1 + 1.0
    y = 0.5 * (a + c) - k1
    sum2 = count * (0.5 * (k1 + big_k) - c) + 2.0 * ramp_sum(y)
    mom2 = linear_moment(big_k, c) - linear_moment(k1 - 1.0, c)
    mom2 += 2.0 * (ramp_moment(y) + k1 * ramp_sum(y))
    return sum1 + sum2, -(mom1 + mom2)


@kernel
def next_point(lo, hi, f_lo, f_hi, halve):
    """The next point of a bracketed root search (``f_lo >= 0 > f_hi``): the secant's root,
    or the midpoint if ``halve``, or where the secant is not usable (an infinite value)."""
    if not halve:
        x = lo + (hi - lo) * (f_lo / (f_lo - f_hi))
        if lo < x < hi:
            return x
    return 0.5 * (lo + hi)


@kernel
def narrowed(lo, hi, f_lo, f_hi, side, x, f_x):
    """The bracket after evaluating ``f(x) = f_x``: ``(lo, hi, f_lo, f_hi, side)``.

    The Illinois rule: an end kept twice in a row has its value halved, so that both ends
    converge (not the secant's one alone). ``side`` is the end moved last (``-1``: ``lo``).
    """
    if f_x >= 0.0:
        if side < 0:
            f_hi *= 0.5
        return x, hi, f_x, f_hi, -1
    if side > 0:
        f_lo *= 0.5
    return lo, x, f_lo, f_x, 1


@kernel
def held_sum(c, b):
    """``w(c) = sum_{k=0}^{floor(c)} min(b, c - k) = P(c) - P(c - b)``: the velocity a stop
    that holds ``-b`` and ramps up to ``k - c`` absorbs."""
    return ramp_sum(c) - ramp_sum(c - b)


@kernel
def held_length(w, b):
    """The ``c`` with ``w(c) = w`` (``w > 0``; the smallest where ``w`` is flat).

    For ``c <= b``, ``w = P(c)``: :func:`core.jerk.kernel.sides.peak_velocity_bound`
    inverts it. Beyond, with ``c = b + m + t`` (``m`` an integer, ``t`` in ``[0, 1)``),
    ``w = b (m + 1) + P(b - 1 + t)``: ``m + 1 = floor((w - P(b - 1)) / b)``, corrected by a
    move at most each way, then ``b - 1 + t`` inverts ``P`` at the remainder.
    """
    if w <= ramp_sum(b):
        return peak_velocity_bound(w)
    base = ramp_sum(b - 1.0)
    m = max(np.floor((w - base) / b) - 1.0, 0.0)
    if m > 0.0 and w < b * (m + 1.0) + base:
        m -= 1.0
    if w >= b * (m + 2.0) + base:
        m += 1.0
    rest = w - b * (m + 1.0)
    t = min(max(peak_velocity_bound(rest) - (b - 1.0), 0.0), 1.0)
    return b + m + t


@shared
def stop_displacement_of(a, v, b):
    """``X(a)``, the displacement of the settling stop from command ``a``; ``-inf`` if none.

    The shortest stop (``c = |a|``) has the largest final velocity ``v + S(a, |a|)``
    (``v + P(a)`` for ``a >= 0``, ``v - P(-a)`` otherwise); if it is negative the family has
    no stop. Once ``c >= ceil(a + b) - 1 + b`` the ramp down has reached ``-b`` before the
    ramp up starts and ``S = P(a + b) - w(c)`` (:func:`held_sum`): ``c`` in closed form
    (:func:`held_length`). Shorter stops (``c`` within about ``a + 2 b`` of 0) take a
    bracketed search on ``c`` (secant and Illinois rule, halving every third step), where
    ``S`` is piecewise linear.
    """
    c_lo = abs(a)
    top = v + stop_sums(a, c_lo, b)[0]
    if top < 0.0:
        return -math.inf
    if top == 0.0:
        return stop_sums(a, c_lo, b)[1]
    c_hi = max(np.ceil(a + b) - 1.0 + b, c_lo)
    held = v + ramp_sum(a + b)
    if held >= held_sum(c_hi, b):
        return stop_sums(a, max(held_length(held, b), c_hi), b)[1]
    f_lo, f_hi, side = top, v + stop_sums(a, c_hi, b)[0], 0
    if f_hi == 0.0:
        return stop_sums(a, c_hi, b)[1]
    width = WIDTH * (c_hi - c_lo)
    for i in range(ITERATIONS):
        if c_hi - c_lo <= width or f_lo == 0.0:
            break
        x = next_point(c_lo, c_hi, f_lo, f_hi, i % 3 == 2)
        c_lo, c_hi, f_lo, f_hi, side = narrowed(
            c_lo, c_hi, f_lo, f_hi, side, x, v + stop_sums(a, x, b)[0]
        )
    return stop_sums(a, c_lo if f_lo == 0.0 else c_hi, b)[1]


@kernel
def first_stopping_command(v):
    """The ``a`` where the family starts to have a stop: ``v + P(a) = 0`` (``a >= 0``, for
    ``v <= 0``) or ``v - P(-a) = 0`` (``a < 0``), ``P`` inverted as in
    :func:`held_length`."""
    if v > 0.0:
        return -peak_velocity_bound(v)
    return peak_velocity_bound(-v) if v < 0.0 else 0.0


@shared
def settling_ramp_bound(lo, hi, v, d, b, slack):
    """The largest ``a`` in ``[lo, hi]`` (``-b <= lo <= hi``) that settles: no stop, or
    ``X(a) <= d``.

    ``+inf`` if all of ``[lo, hi]`` settles, ``-inf`` if none of it does, even at the
    distance ``d + slack``. ``X`` is non-decreasing in ``a`` (docs/settling_bounds_jerk.md),
    so the settling commands of the window are an interval from ``lo``: a bracketed search
    on ``d - X(a)`` (as in :func:`stop_displacement_of`) to :data:`WIDTH` of the window.
    ``lo`` is the continuation of the boundary stop while it brakes (ramp
    down or hold), so a state that rounding left beyond that stop by at most ``slack`` keeps
    ``lo``: its stop goes on at the same small excess, which does not grow.

    The commands below :func:`first_stopping_command` have no stop: the search starts there
    when it is inside the window and its (shortest) stop fits, so that both ends of the
    bracket have finite values.
    """
    f_hi = d - stop_displacement_of(hi, v, b)
    if f_hi >= 0.0:
        return math.inf
    f_lo = d - stop_displacement_of(lo, v, b)
    if not f_lo >= 0.0:
        return lo if f_lo + slack >= 0.0 else -math.inf
    first = first_stopping_command(v)
    if lo < first < hi:
        f_first = d - stop_displacement_of(first, v, b)
        if f_first >= 0.0:
            lo, f_lo = first, f_first
    width, side = WIDTH * (hi - lo), 0
    for i in range(ITERATIONS):
        if hi - lo <= width or f_lo == 0.0:
            break
        x = next_point(lo, hi, f_lo, f_hi, i % 3 == 2)
        f_x = d - stop_displacement_of(x, v, b)
        lo, hi, f_lo, f_hi, side = narrowed(lo, hi, f_lo, f_hi, side, x, f_x)
    return lo
