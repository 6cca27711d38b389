"""One side of problem (12): the largest acceleration toward one limit, per constraint.

Every function takes the state seen from that limit (``d``, ``v``, ``brake``, ``acc``; see
:mod:`core.kernel`) and returns an upper bound on the acceleration toward it. These names
are stable: kernels built on Algorithm 3 (robust bounds at a shifted state, say) call them
with their own arguments and combine the two sides with :func:`interval_from_sides`.

The formulas are homogeneous in position and time, so any consistent units do; the
kernel's callers use those of :mod:`core.units` (:mod:`core.kernel.joints`), in which no
operation here overflows and no division is by zero except the intended ``-inf`` of
Algorithm 1.
"""

from __future__ import annotations

import math

import numpy as np

from core.kernel.jit import kernel

#: Kernel units (positions in ``P``, with the range and ``dt`` in ``[0.5, 1)``): a position
#: this far beyond a limit, or beyond the stop of the strongest braking, is the rounding of a
#: state on the boundary (about 1e-12 of the range; the adversarial loops of the tests leave
#: a joint up to about 2e-14 of its range outside).
ROUNDING = 2.0**-40

#: Kernel units (accelerations in ``P / T^2``): an empty interval whose ends cross by at most
#: this is a one-point interval split by rounding. It is an acceleration, not a position: over
#: a stop of ``m`` steps a gap in the command moves the final position about ``m`` times its
#: one-step effect, so a position's allowance would admit states far outside; this one is a
#: few hundred ulps of the bounds' terms.
CROSSING = 2.0**-42


@kernel
def position_bound(d, v, dt):
    """Algorithm 1 (accBoundsFromPosLimits), one side: ``q(t) <= q_max`` on ``[0, dt]``.

    With constant acceleration ``a`` the position ``q + t v + t^2 a / 2`` stays below the
    limit at a fixed ``t > 0`` iff ``a <= g(t) = 2 (d - t v) / t^2``. ``g`` has its only
    stationary point at the apex time ``t* = 2 d / v``, where it equals
    ``ddq_M2 = -v^2 / (2 d)`` (eq. (19)); otherwise its minimum over ``(0, dt]`` is at
    ``t = dt``, ``ddq_M3 = 2 (d - dt v) / dt^2`` (eq. (20)). So the bound is ``ddq_M2`` if
    the apex falls inside the step (``2 d < dt v``, which implies ``v > 0``) and ``ddq_M3``
    otherwise: the paper's case analysis over the orderings of Fig. 2a as one test.

    The test is strict, so ``v = 0`` takes ``ddq_M3`` (= 0 at ``d = 0``): no 0/0 at the limit
    at rest, where the printed algorithm divides 0 by 0. It is written ``2 d / dt < v`` so
    that a tiny ``v`` at ``d = 0`` cannot underflow ``dt v`` to 0, and ``ddq_M2`` as
    ``(v / -2d) v`` so that ``v^2`` cannot underflow to ``0 / 0``. A position beyond the
    limit (``d < 0``), or on it moving outward, admits no acceleration: ``-inf``.
    """
    if d < 0.0:
        return -math.inf
    two_d = d + d
    if two_d * (1.0 / dt) < v:
        return v / -two_d * v
    return (d - dt * v) * (2.0 / (dt * dt))


@kernel
def step_overshoot(d, v, a, dt):
    """How far ``q + t v + t^2 a / 2`` passes the limit on ``[0, dt]`` (``<= 0``: it does not).

    The highest displacement is at the apex ``t = -v / a`` when that falls inside the step
    (``a < 0``), else at an end.
    """
    if a < 0.0 and v > 0.0 and v < -a * dt:
        return v / (-2.0 * a) * v - d
    return max(0.0, dt * v + (0.5 * dt * dt) * a) - d


@kernel
def admit_rounding(position, d, v, dt, strongest):
    """Algorithm 1's bound ``position``, or the strongest braking ``strongest`` where only
    rounding keeps that braking outside the limit.

    Where even ``strongest`` (the most negative command available: ``ddq_min`` toward
    ``q_max``, or the jerk window's low end) passes the limit, Algorithm 1 is below it and the
    interval is empty. If it passes by at most :data:`ROUNDING` the state lies on the
    boundary up to the rounding of its coordinates (near the apex a position error ``e``
    moves Algorithm 1 by ``v^2 e / (2 d^2)``, unboundedly): the interval takes
    ``strongest``, the one-point interval of the boundary, not a repair.
    """
    if position < strongest and step_overshoot(d, v, strongest, dt) <= ROUNDING:
        return strongest
    return position


#: Kernel units: a joint that moves less than this in a step (an ulp of the range) moves by
#: rounding only. Larger outward motions, however small, are the exact bounds' to judge: a
#: joint on the boundary of the kernel a few ulps from its limit must still brake fully.
REST_STEP = 2.0**-52


@kernel
def at_rest_on_limit(d, v, dt):
    """Whether the joint is at rest on the limit up to rounding: ``|d| <= ROUNDING`` and an
    outward ``dt v <= REST_STEP`` (kernel units)."""
    return -ROUNDING <= d <= ROUNDING and dt * v <= REST_STEP


@kernel
def interval_position_bound(position, d, v, dt, strongest):
    """The position bound an interval takes: Algorithm 1's bound ``position`` at ``(d, v)``,
    with two allowances for rounding.

    At rest on the limit to rounding (:func:`at_rest_on_limit`) it is Algorithm 1 at
    ``(max(d, 0), min(v, 0))``: otherwise the ulp that rounding leaves a resting joint outside
    (or moving out) would make it ``-inf`` and brake the joint away and back, forever; the
    velocity and viability bounds stop the residual velocity, so the position overshoots by
    at most :data:`ROUNDING`. Elsewhere :func:`admit_rounding`.
    """
    if at_rest_on_limit(d, v, dt):
        return position_bound(max(d, 0.0), min(v, 0.0), dt)
    return admit_rounding(position, d, v, dt, strongest)


@kernel
def velocity_bound(v, dq_max, dt):
    """Eq. (23), one side: the velocity is linear in time, so ``v + dt a <= dq_max``."""
    return dq_max / dt - (1.0 / dt) * v


@kernel
def viability_bound(d, v, brake, dt):
    """Algorithm 2 (accBoundsFromViability), one side: the next state satisfies eq. (8).

    Eq. (24) asks ``v + dt a <= sqrt(2 B (d - dt v - dt^2 a / 2))`` with ``B = brake``. It
    holds for ``a <= ddq_1 = -v / dt`` (eq. (25)) and, beyond, between the roots
    ``ddq_2 <= ddq_3`` of the parabola (26)-(28). The parabola's vertex is
    ``ddq_1 - B / 2 < ddq_1`` and its value at ``ddq_1`` is ``B (dt v - 2 d)``, so the
    feasible set is connected (the paper's argument of Fig. 2b) and the bound is
    ``max(ddq_1, ddq_3)``.

    In the next velocity ``w = v + dt a``, (26) reads ``w^2 + B dt w - K <= 0`` with
    ``K = B (2 d - dt v)``, whose larger root ``w_3 = 2 K / (B dt + sqrt(B^2 dt^2 + 4 K))``
    is a sum of positive terms without the cancellation of the quadratic formula (28) near
    the boundary of ``Vc``. ``K < 0`` is exactly the case ``ddq_3 < ddq_1`` (or no real
    root), where the bound is ``w = 0``: clamping ``K`` at zero gives
    ``max(ddq_1, ddq_3) = (max(w_3, 0) - v) / dt`` in one expression.
    """
    four_k = (4.0 * brake) * ((d + d) - dt * v)
    if four_k < 0.0:
        four_k = 0.0
    brake_dt = brake * dt
    root = math.sqrt(brake_dt * brake_dt + four_k)
    return four_k / (brake_dt + root) * (0.5 / dt) - (1.0 / dt) * v


#: Ramp counts beyond which the settling stop's rounding corrections stop (``m`` is then
#: exact only to rounding, and a unit move may not change it).
SETTLE_COUNT_BOUND = 2.0**40


@kernel
def settling_bound(d, v, brake, dt):
    """The settling bound, one side: the next state can stop *at a sample*, without reversing.

    From velocity ``w >= 0`` the shortest stop that ends at rest at a sample brakes at ``-B``
    for ``m = ceil(w / (B dt)) - 1`` steps and takes the remainder ``w - m B dt`` in the last
    one, covering ``D(w) = dt ((m + 1/2) w - B dt m (m + 1) / 2)``: the piecewise linear
    interpolant of ``w^2 / (2 B)`` at the knots ``w = m B dt`` (docs/settling_bounds.md).
    The next state ``(d - dt (v + w) / 2, w)`` must satisfy ``d_1 >= D(w)``, i.e.
    ``R = d - dt v / 2 >= E(w) = D(w) + dt w / 2``, piecewise linear and increasing with
    ``E(m B dt) = B dt^2 m (m + 1) / 2``. So ``m`` is the integer with
    ``m (m + 1) <= 2 R / (B dt^2) < (m + 1)(m + 2)`` (one square root, corrected by a move
    at most each way), and ``w = R / (dt (m + 1)) + B dt m / 2``. ``R < 0`` admits no
    ``w >= 0``: the bound is ``w = 0`` (the position bound then decides), as in
    :func:`viability_bound`. Returns ``(w - v) / dt``.
    """
    r = d - (0.5 * dt) * v
    if not r > 0.0:
        return (-1.0 / dt) * v
    x = (r + r) / (brake * dt * dt)
    m = np.floor(0.5 * (math.sqrt(4.0 * x + 1.0) - 1.0))
    if m < SETTLE_COUNT_BOUND:
        while m > 0.0 and m * (m + 1.0) > x:
            m -= 1.0
        while (m + 1.0) * (m + 2.0) <= x:
            m += 1.0
    return r / (m + 1.0) / (dt * dt) + 0.5 * brake * m - (1.0 / dt) * v


@kernel
def settling_side_bounds(d, v, brake, dt, dq_max):
    """:func:`side_bounds` with the settling bound in place of Algorithm 2's."""
    return (
        position_bound(d, v, dt),
        velocity_bound(v, dq_max, dt),
        settling_bound(d, v, brake, dt),
    )


@kernel
def side_bounds(d, v, brake, dt, dq_max):
    """The kinematic constraints of (12) toward one limit: ``(position, velocity, viability)``.

    Algorithm 1, eq. (23) and Algorithm 2, in the order of Algorithm 3.
    """
    return (
        position_bound(d, v, dt),
        velocity_bound(v, dq_max, dt),
        viability_bound(d, v, brake, dt),
    )


@kernel
def tightest(position, velocity, viability, acc):
    """Algorithm 3, one side: the smallest of the four upper bounds of (12)."""
    return min(min(min(position, velocity), viability), acc)


@kernel
def midpoint(a, b):
    """``(a + b) / 2``, without overflow when ``a + b`` exceeds the float range."""
    total = a + b
    if math.isfinite(total):
        return 0.5 * total
    return 0.5 * a + 0.5 * b


@kernel
def resolve_empty_intervals(lb, ub, ddq_min, ddq_max):
    """The empty-interval policy for one interval: ``(lb, ub, empty)``, an empty one becoming
    one point (:func:`core.resolve_empty_intervals` elementwise).

    Where ``lb <= ub`` fails, both ends become ``(clip(lb) + clip(ub)) / 2``, ``clip`` the
    projection onto ``[ddq_min, ddq_max]`` (see :mod:`core.nominal.acceleration_bounds`).
    """
    if lb <= ub:
        return lb, ub, False
    point = midpoint(min(max(lb, ddq_min), ddq_max), min(max(ub, ddq_min), ddq_max))
    return point, point, True


@kernel
def resolve_rounded_intervals(lb, ub, ddq_min, ddq_max):
    """:func:`resolve_empty_intervals` in kernel units, flagging only real repairs.

    Every empty interval becomes the same point; one whose ends cross by at most
    :data:`CROSSING` is a one-point interval on the boundary of the kernel split by rounding,
    not a state outside it, and is not flagged.
    """
    rounding = lb - ub <= CROSSING
    lb, ub, empty = resolve_empty_intervals(lb, ub, ddq_min, ddq_max)
    return lb, ub, empty and not rounding


@kernel
def interval_from_sides(lower, upper, ddq_min, ddq_max):
    """Combine the two sides: ``lb = -lower``, ``ub = upper``, then the empty-interval policy.

    ``lower`` is the bound of the mirrored (lower) side, ``upper`` that of the upper side;
    a crossing within :data:`CROSSING` is not flagged (:func:`resolve_rounded_intervals`).
    """
    return resolve_rounded_intervals(-lower, upper, ddq_min, ddq_max)
