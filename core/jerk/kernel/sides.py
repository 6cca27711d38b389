"""One side of the jerk-limited problem: greedy braking toward one limit, in ramp units.

The state is seen from the limit as in :mod:`core.kernel.sides` (distance ``d``, velocity
``v`` toward it, braking capability ``b``), and the unknown is the command ``a`` held over
step 0. Greedy braking continues with ``a_k = max(a_{k-1} - s, -b)``, ``s = dddq_max dt``:
``a, a - s, a - 2 s, ...`` (the *ramp*) until it reaches ``-b`` after ``n = ceil((a + b) / s)``
steps, then ``-b``. It is pointwise the lowest continuation of all (docs/jerk_bounds.md), so
``a`` is admissible toward this limit iff greedy braking keeps the peak velocity below
``dq_max`` and the peak position (continuous time) below the limit.

Every function here works in *ramp units*: accelerations in units of ``s``, velocities in
``s dt`` and positions in ``s dt^2`` (the callers divide by these). Then the ramp is
``a, a - 1, a - 2, ...`` and, for ``k <= n``,

* ``v_k = v + k a - k (k - 1) / 2`` (sampled velocity),
* ``x_k = k v + a k^2 / 2 - k (k - 1) (2 k - 1) / 12`` (sampled displacement),

and every formula is a polynomial in small integers. The callers keep the arguments in
the ranges documented in :mod:`core.jerk.bounds` (ramp lengths below ``2^21``, velocities below
``2^62``), where nothing overflows.
"""

from __future__ import annotations

import math

import numpy as np

from core.kernel.jit import kernel


@kernel
def ramp_velocity(v, a, k):
    """``v_k`` of the ramp from ``a`` (valid for ``k <= n``)."""
    return v + k * a - 0.5 * k * (k - 1.0)


@kernel
def ramp_length(a, b):
    """``n = ceil(a + b)``: the first step of the greedy sequence that brakes at ``-b``."""
    return max(np.ceil(a + b), 0.0)


@kernel
def peak_velocity_bound(r):
    """The largest ``a`` whose greedy braking keeps every sampled velocity ``v_k <= dq_max``.

    ``r = dq_max - v``. The velocity rises while the ramp is positive, so its peak is
    ``v + a + sum_{i >= 1} max(a - i, 0)``, continuous and increasing in ``a``. With
    ``a = p + theta`` (``p`` an integer, ``theta`` in ``[0, 1)``) the sum has ``p`` terms and
    the peak is ``v + (p + 1)(p / 2 + theta)``; ``(p + 1)(p / 2 + theta) = r`` gives ``p``
    from one square root (``p (p + 1) / 2 <= r < (p + 1)(p + 2) / 2``) and ``theta`` from a
    division. ``r <= 0`` (no positive ramp term) is eq. (23): ``a = r``. The loops correct the
    rounding of the square root, one move at most in each direction.
    """
    if r <= 0.0:
        return r
    p = np.floor(0.5 * (math.sqrt(8.0 * r + 1.0) - 1.0))
    while p > 0.0 and 0.5 * p * (p + 1.0) > r:
        p -= 1.0
    while 0.5 * (p + 1.0) * (p + 2.0) <= r:
        p += 1.0
    return p + (r / (p + 1.0) - 0.5 * p)


@kernel
def stop_displacement(v, k):
    """``S_k``: the displacement of the ramp that stops exactly at sample ``k``.

    The ramp with ``v_k = 0`` starts at ``a = (k - 1) / 2 - v / k``; its displacement
    ``x_k`` is ``k v / 2 + (k^3 - k) / 12``.
    """
    return 0.5 * k * v + (k * k * k - k) / 12.0


@kernel
def first_overshooting_stop(v, d):
    """The smallest integer ``k >= 1`` with ``S_k >= d`` (``d >= 0``).

    ``S`` is convex on ``k >= 0`` with ``S_0 = 0 <= d``, so the set is ``k >= k+``, the
    largest real root of ``k^3 + p k - Q = 0`` (``p = 6 v - 1``, ``Q = 12 d``): Cardano's
    formula in the form without cancellation where the discriminant is non-negative, the
    trigonometric one otherwise. The loops correct the rounding of the root.
    """
    p = 6.0 * v - 1.0
    half_q = 6.0 * d
    third_p = p / 3.0
    delta = half_q * half_q + third_p * third_p * third_p
    if delta >= 0.0:
        t = (half_q + math.sqrt(delta)) ** (1.0 / 3.0)
        if p >= 0.0:
            w = third_p / t if t > 0.0 else 0.0
            root = 2.0 * half_q / (t * t + third_p + w * w) if half_q > 0.0 else 0.0
        else:
            root = t - third_p / t
    else:
        r = math.sqrt(-third_p)
        cosine = min(half_q / (r * r * r), 1.0)
        root = 2.0 * r * math.cos(math.acos(cosine) / 3.0)
    k = max(np.ceil(root), 1.0)
    while k > 1.0 and stop_displacement(v, k - 1.0) >= d:
        k -= 1.0
    while stop_displacement(v, k) < d:
        k += 1.0
    return k


@kernel
def peak_displacement(a, v, b):
    """The highest displacement toward the limit (continuous time) under greedy braking from ``a``.

    ``a >= -b``. The velocity is concave and piecewise linear in time (the accelerations
    decrease), so its positive part is one interval and the peak position is at its end,
    the falling zero of the velocity (or at ``t = 0``: the result is at least 0).

    * If the velocity is still positive when the ramp reaches ``-b`` (``v_n > 0``), the rest
      is one parabola: ``x_n + v_n^2 / (2 b)``.
    * Otherwise the zero lies in the ramp, in the step ``c`` of the last positive sample
      (from the larger root of the quadratic ``v_k = 0``, corrected by one move), where the
      acceleration is ``-u = a - c``: the apex is ``x_c + v_c^2 / (2 u)``, which simplifies
      to ``V_c^2 / (2 u) - c (c + 1)(2 c + 1) / 12`` with ``V_c = v + c (c + 1) / 2``.
    """
    n = ramp_length(a, b)
    v_n = ramp_velocity(v, a, n)
    if v_n > 0.0:
        x_n = n * v + 0.5 * a * n * n - n * (n - 1.0) * (2.0 * n - 1.0) / 12.0
        return max(x_n + v_n / (b + b) * v_n, 0.0)
    e = a + 0.5
    disc = e * e + (v + v)
    if disc < 0.0:
        return 0.0
    c = min(np.ceil(e + math.sqrt(disc)) - 1.0, n - 1.0)
    if c + 1.0 < n and ramp_velocity(v, a, c + 1.0) > 0.0:
        c += 1.0
    elif not ramp_velocity(v, a, c) > 0.0:
        c -= 1.0
    if c < 0.0 or not ramp_velocity(v, a, c) > 0.0:
        return 0.0
    big_v = v + 0.5 * c * (c + 1.0)
    return max(big_v / (2.0 * (c - a)) * big_v - c * (c + 1.0) * (2.0 * c + 1.0) / 12.0, 0.0)


@kernel
def crossing_root(v, d, b):
    """The root ``a`` of ``peak_displacement(a) = d`` if its velocity zero lies in the ramp.

    With ``c + 1 = first_overshooting_stop(v, d)``, the apex of the candidate in step ``c``
    is ``V_c^2 / (2 u) - c (c + 1)(2 c + 1) / 12 = d``, *linear* in ``1 / u``:
    ``u = V_c^2 / (2 D_c)``, ``D_c = d + c (c + 1)(2 c + 1) / 12``; ``S_c < d <= S_{c+1}`` is
    exactly ``v_c > 0 >= v_{c+1}`` at ``a = c - u``. Returns ``(a, u)``; the candidate is the
    root iff ``u < b`` (the ramp has not reached ``-b`` by step ``c``).
    """
    c = first_overshooting_stop(v, d) - 1.0
    big_v = v + 0.5 * c * (c + 1.0)
    big_d = d + c * (c + 1.0) * (2.0 * c + 1.0) / 12.0
    if big_d > 0.0:
        u = big_v / (big_d + big_d) * big_v
    elif big_v > 0.0:
        u = math.inf
    else:
        u = 0.0
    return c - u, u


@kernel
def saturated_root(v, d, b, n):
    """The root ``a`` of ``x_n + v_n^2 / (2 b) = d`` (ramp of ``n >= 1`` steps, then ``-b``).

    In ``w = v_n``, ``x_n = S_n + n w / 2`` and the equation is ``w^2 + b n w - K = 0``,
    ``K = 2 b (d - S_n)``: ``w = 2 K / (b n + sqrt(b^2 n^2 + 4 K))`` (no cancellation;
    ``K`` clamped at 0), then ``a = (w - v + n (n - 1) / 2) / n``.
    """
    four_k = 8.0 * b * (d - stop_displacement(v, n))
    if four_k < 0.0:
        four_k = 0.0
    bn = b * n
    w = four_k / (bn + math.sqrt(bn * bn + four_k)) * 0.5
    return (w - v + 0.5 * n * (n - 1.0)) / n


@kernel
def peak_position_bound(lo, hi, v, d, b, slack):
    """The largest ``a`` in ``[lo, hi]`` (``-b <= lo <= hi``) whose peak displacement is ``<= d``.

    ``+inf`` if all of ``[lo, hi]`` is admissible, ``-inf`` if none of it is (or ``d < 0``),
    except that a window whose strongest braking ``lo`` overshoots by at most ``slack`` (the
    rounding of a state on the boundary, where ``lo`` is the one admissible command) gives
    ``lo``: that state is not outside the kernel, and its interval is not a repair.
    Otherwise the root lies in ``(lo, hi]``: if :func:`crossing_root` is valid it is the
    root; else the ramp saturates before the apex, and the ramp length ``n`` of the root is
    the first of the (at most three) lengths in the window whose breakpoint
    ``a = n - b`` reaches ``d``; :func:`saturated_root` gives the root on that piece.
    """
    if d < 0.0:
        if d < -slack:
            return -math.inf
        d = 0.0
    if peak_displacement(hi, v, b) <= d:  # the usual case, far from the limit: one evaluation
        return math.inf
    overshoot = peak_displacement(lo, v, b) - d
    if overshoot > 0.0:
        return lo if overshoot <= slack else -math.inf
    a, u = crossing_root(v, d, b)
    if u < b:
        return min(max(a, lo), hi)
    n = max(ramp_length(lo, b), 1.0)
    last = ramp_length(hi, b)
    while n < last and peak_displacement(n - b, v, b) < d:
        n += 1.0
    a = saturated_root(v, d, b, n)
    return min(max(a, max(lo, n - 1.0 - b)), min(hi, n - b))
