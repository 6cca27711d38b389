"""Independent references for the ``core`` tests. Nothing here imports ``core``.

Two kinds of reference live here:

* A brute-force solver of problem (12) that knows nothing of the paper's case analysis.
  For one acceleration ``a`` at one state it decides feasibility *exactly*, in rational
  arithmetic on the (dyadic) float inputs:

  - position on ``[0, dt]``: the parabola ``q + t dq + t^2 a / 2`` has its extrema at the
    ends of the step or at its vertex ``t* = -dq / a`` when that lies inside the step;
  - velocity: ``dq(t)`` is linear, so ``|dq(0)|`` and ``|dq(dt)|`` decide;
  - the next state must lie in ``Vc``, eq. (10), with eqs. (8)-(9) evaluated directly:
    ``w <= sqrt(2 B d)`` is decided as ``w <= 0 or w^2 <= 2 B d`` (``d >= 0``), which is the
    same statement without a rounded square root;
  - the acceleration box.

  The feasible set is an interval; a float grid search finds an interior point, which is
  certified exactly, and bisection (on floats, with the exact test) finds both ends to
  ``~1e-13`` of the acceleration scale.

* A scalar transcription of Algorithms 1-3 exactly as printed in the paper.

``random_states`` draws the states the tests compare them on, in and around ``F``, and
``adversary_commands`` the desired accelerations of the closed-loop tests.

Asymmetric acceleration limits ``ddq_min != -ddq_max`` generalise eqs. (8)-(9) in the obvious
way: a joint moving toward ``q_max`` brakes with ``|ddq_min|``, one moving toward ``q_min``
with ``ddq_max``. With ``ddq_min = -ddq_max`` every formula is the paper's.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

# --------------------------------------------------------------------------------------------
# Scalar limits of one joint
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Joint:
    """Limits of one joint in the paper's symbols (``ddq_min`` defaults to ``-ddq_max``)."""

    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    ddq_min: float | None = None

    def __post_init__(self) -> None:
        if self.ddq_min is None:
            object.__setattr__(self, "ddq_min", -self.ddq_max)

    @property
    def brake_up(self) -> float:
        """Deceleration available when moving toward ``q_max`` (``ddq_max`` in the paper)."""
        return -self.ddq_min

    @property
    def brake_down(self) -> float:
        """Deceleration available when moving toward ``q_min``."""
        return self.ddq_max

    @property
    def acc_scale(self) -> float:
        return max(self.ddq_max, -self.ddq_min)

    def mirrored(self) -> Joint:
        """The joint seen through ``q -> -q``, written out by hand."""
        return Joint(-self.q_max, -self.q_min, self.dq_max, -self.ddq_min, -self.ddq_max)


FIG3 = Joint(-0.5, 0.5, 2.0, 10.0)  # with dt = 0.1
FIG4 = Joint(-2.0, 2.0, 2.0, 12.0)  # with dt = 0.01


def paper_condition_11(joint: Joint, dt: float) -> bool:
    """Condition (11) as printed: ``q_max - q_min >= dt^2 ddq_max`` and ``dq_max >= dt ddq_max``."""
    span_ok = joint.q_max - joint.q_min >= dt * dt * joint.ddq_max
    return span_ok and joint.dq_max >= dt * joint.ddq_max


def simulated_braking_drop(brake: float, accelerate: float, dt: float) -> float:
    """The overshoot behind a limit in the paper's worst case of Section III-A.2, simulated.

    The joint reaches the limit at rest just after a step began with ``-brake``: it keeps
    braking for (almost) the whole step, then stops as fast as the opposite limit
    ``accelerate`` allows, one constant acceleration per step (eq. (1)). Returns the total
    distance travelled beyond the limit. With ``brake = accelerate = ddq_max`` this is the
    paper's ``dt^2 ddq_max``.
    """
    F = Fraction
    brake, accelerate, dt = F(brake), F(accelerate), F(dt)
    drop = brake * dt * dt / 2
    speed = brake * dt
    while speed > 0:
        a = min(accelerate, speed / dt)
        drop += speed * dt - a * dt * dt / 2
        speed -= a * dt
    return float(drop)


def general_condition_11(joint: Joint, dt: float) -> bool:
    """Condition (11) for both braking directions: the worst case of Section III-A.2 stays in F."""
    span = joint.q_max - joint.q_min
    up, down = joint.brake_up, joint.brake_down
    velocity_ok = joint.dq_max >= dt * max(up, down)
    return (
        velocity_ok
        and span >= simulated_braking_drop(up, down, dt)
        and span >= simulated_braking_drop(down, up, dt)
    )


# --------------------------------------------------------------------------------------------
# Eqs. (8)-(10), directly
# --------------------------------------------------------------------------------------------


def max_viable_velocity(q, joint: Joint):
    """Eq. (8): ``sqrt(2 ddq_max (q_max - q))`` (braking with ``|ddq_min|``); vectorised."""
    return np.sqrt(2.0 * joint.brake_up * np.maximum(joint.q_max - np.asarray(q, float), 0.0))


def min_viable_velocity(q, joint: Joint):
    """Eq. (9): ``-sqrt(2 ddq_max (q - q_min))``; vectorised."""
    return -np.sqrt(2.0 * joint.brake_down * np.maximum(np.asarray(q, float) - joint.q_min, 0.0))


def exactly_viable(joint: Joint, q: float, dq: float, tol_q: float = 0.0, tol_v: float = 0.0):
    """Eq. (10) decided in rational arithmetic, each inequality relaxed by ``tol_q``/``tol_v``."""
    F = Fraction
    q, dq = F(q), F(dq)
    tq, tv = F(tol_q), F(tol_v)
    q_min, q_max = F(joint.q_min) - tq, F(joint.q_max) + tq
    if not (q_min <= q <= q_max and abs(dq) <= F(joint.dq_max) + tv):
        return False
    up = dq - tv
    if up > 0 and up * up > 2 * F(joint.brake_up) * (q_max - q):
        return False
    down = -dq - tv
    return not (down > 0 and down * down > 2 * F(joint.brake_down) * (q - q_min))


# --------------------------------------------------------------------------------------------
# Problem (12), decided exactly for one acceleration
# --------------------------------------------------------------------------------------------


class ExactStep:
    """The constraints of problem (12) at one state, decided exactly for a given ``a``.

    ``tol_q`` and ``tol_v`` relax the position and velocity inequalities (including those of
    the next state's viability) by absolute amounts; zero gives problem (12) itself.
    """

    def __init__(
        self, joint: Joint, dt: float, q: float, dq: float, tol_q: float = 0.0, tol_v: float = 0.0
    ) -> None:
        F = Fraction
        self.joint = joint
        self.q, self.dq, self.dt = F(q), F(dq), F(dt)
        self.q_min = F(joint.q_min) - F(tol_q)
        self.q_max = F(joint.q_max) + F(tol_q)
        self.dq_max = F(joint.dq_max) + F(tol_v)
        self.tol_v = F(tol_v)
        self.ddq_max, self.ddq_min = F(joint.ddq_max), F(joint.ddq_min)
        self.brake_up, self.brake_down = F(joint.brake_up), F(joint.brake_down)

    # Each check takes a float (converted exactly) or a Fraction.

    def positions(self, a) -> list[Fraction]:
        """Candidate extrema of ``q + t dq + t^2 a / 2`` on ``[0, dt]``: ends and vertex."""
        a = Fraction(a)
        q, dq, dt = self.q, self.dq, self.dt
        points = [q, q + dt * dq + dt * dt * a / 2]
        if a != 0:
            t = -dq / a
            if 0 < t < dt:
                points.append(q + t * dq + t * t * a / 2)
        return points

    def position_ok(self, a) -> bool:
        return all(self.q_min <= p <= self.q_max for p in self.positions(a))

    def position_upper_ok(self, a) -> bool:
        return all(p <= self.q_max for p in self.positions(a))

    def velocity_ok(self, a) -> bool:
        w = self.dq + self.dt * Fraction(a)
        return abs(self.dq) <= self.dq_max and abs(w) <= self.dq_max

    def next_state(self, a) -> tuple[Fraction, Fraction]:
        a = Fraction(a)
        dt = self.dt
        return self.q + dt * self.dq + dt * dt * a / 2, self.dq + dt * a

    def viable_upper_ok(self, a) -> bool:
        """Eq. (24): ``w <= sqrt(2 B (q_max - q_next))``, with ``sqrt`` of a negative as 0.

        (The paper reads (24) as satisfied whenever ``w <= 0``; with the position limits also
        imposed, as in (12), ``q_next <= q_max`` anyway.)
        """
        q_next, w = self.next_state(a)
        w = w - self.tol_v
        return w <= 0 or w * w <= 2 * self.brake_up * (self.q_max - q_next)

    def viable_lower_ok(self, a) -> bool:
        q_next, w = self.next_state(a)
        w = -w - self.tol_v
        return w <= 0 or w * w <= 2 * self.brake_down * (q_next - self.q_min)

    def next_viable(self, a) -> bool:
        """The next state lies in ``Vc`` (eq. (10)): in ``F`` and within eqs. (8)-(9)."""
        q_next, w = self.next_state(a)
        in_f = self.q_min <= q_next <= self.q_max and abs(w) <= self.dq_max
        return in_f and self.viable_upper_ok(a) and self.viable_lower_ok(a)

    def acceleration_ok(self, a) -> bool:
        return self.ddq_min <= Fraction(a) <= self.ddq_max

    def violated(self, a) -> list[str]:
        """Names of the constraints of (12) that ``a`` violates (empty iff feasible)."""
        checks = {
            "position": self.position_ok,
            "velocity": self.velocity_ok,
            "viability": self.next_viable,
            "acceleration": self.acceleration_ok,
        }
        return [name for name, check in checks.items() if not check(a)]

    def feasible(self, a) -> bool:
        return (
            self.acceleration_ok(a)
            and self.position_ok(a)
            and self.velocity_ok(a)
            and self.next_viable(a)
        )


def stop_distance(w: Fraction, brake: Fraction, dt: Fraction) -> Fraction:
    """Distance of the shortest stop from ``w >= 0`` that ends at rest at a sample, exactly.

    ``m = ceil(w / (B dt)) - 1`` full steps at ``-B``, then the remainder in one step: the
    trapezoids of the sampled velocities ``w, w - B dt, ..., w - m B dt, 0`` summed in rational
    arithmetic (a sum of ``m`` terms written as its arithmetic series).
    """
    if w <= 0:
        return Fraction(0)
    m = math.ceil(w / (brake * dt)) - 1
    return dt * (w / 2 + m * w - brake * dt * m * (m + 1) / 2)


class SettleStep(ExactStep):
    """Problem (12) with the next state asked to stop at a sample, not merely to be in ``Vc``."""

    def next_viable(self, a) -> bool:
        q_next, w = self.next_state(a)
        if not (self.q_min <= q_next <= self.q_max and abs(w) <= self.dq_max):
            return False
        if w > 0:
            return stop_distance(w, self.brake_up, self.dt) <= self.q_max - q_next
        return stop_distance(-w, self.brake_down, self.dt) <= q_next - self.q_min


def _float_slack(joint: Joint, dt: float, q: float, dq: float, a: np.ndarray) -> np.ndarray:
    """Smallest normalised slack of the constraints of (12) on a float grid (search aid only)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        p_end = q + dt * dq + 0.5 * dt * dt * a
        t_star = np.where(a != 0.0, -dq / a, -1.0)
        inside = (t_star > 0.0) & (t_star < dt)
        p_vertex = np.where(inside, q + t_star * dq + 0.5 * t_star * t_star * a, q)
    p_hi = np.maximum(np.maximum(q, p_end), p_vertex)
    p_lo = np.minimum(np.minimum(q, p_end), p_vertex)
    w = dq + dt * a
    span = joint.q_max - joint.q_min
    up = np.sqrt(2.0 * joint.brake_up * np.maximum(joint.q_max - p_end, 0.0))
    down = np.sqrt(2.0 * joint.brake_down * np.maximum(p_end - joint.q_min, 0.0))
    slacks = [
        (joint.q_max - p_hi) / span,
        (p_lo - joint.q_min) / span,
        (joint.dq_max - np.abs(w)) / joint.dq_max,
        (up - w) / joint.dq_max,
        (w + down) / joint.dq_max,
        (joint.ddq_max - a) / joint.acc_scale,
        (a - joint.ddq_min) / joint.acc_scale,
    ]
    return np.minimum.reduce(slacks)


def find_feasible_point(step: ExactStep, grid_points: int = 2001, levels: int = 4):
    """An exactly feasible acceleration, or ``None`` if the search finds none.

    A float grid over ``[ddq_min, ddq_max]`` (endpoints included) ranks candidates by their
    slack; the best few of each zoom level are certified with the exact test.
    """
    joint = step.joint
    q, dq, dt = float(step.q), float(step.dq), float(step.dt)
    lo, hi = joint.ddq_min, joint.ddq_max
    for level in range(levels):
        grid = np.linspace(lo, hi, grid_points)
        slack = _float_slack(joint, dt, q, dq, grid)
        order = np.argsort(-slack, kind="stable")
        candidates = list(order[:5])
        if level == 0:
            candidates += [0, grid_points - 1]
        for index in candidates:
            if step.feasible(float(grid[index])):
                return float(grid[index])
        best = int(order[0])
        lo, hi = grid[max(best - 1, 0)], grid[min(best + 1, grid_points - 1)]
    return None


def supremum(
    pred: Callable[[float], bool], lo: float, hi: float, rel: float = 1e-15, abs_tol: float = 0.0
) -> float:
    """Float bisection for the largest ``a`` with ``pred(a)``; needs ``pred(lo)``, not ``pred(hi)``.

    Stops when ``hi - lo`` is below ``rel`` times their magnitude (when both have one sign) or
    below ``abs_tol``, or when they are adjacent floats. Returns ``lo``, the largest float
    known to satisfy ``pred``; the supremum lies in ``[lo, hi]`` (the feasible set is assumed
    to be an interval, which test_acceleration_bounds checks on an acceleration grid).
    """
    assert pred(lo) and not pred(hi), (lo, hi)
    while True:
        scale = min(abs(lo), abs(hi)) if lo * hi > 0 else 0.0
        if hi - lo <= max(rel * scale, abs_tol):
            return lo
        mid = lo + 0.5 * (hi - lo)
        if mid in (lo, hi):
            return lo
        if pred(mid):
            lo = mid
        else:
            hi = mid


def infimum(
    pred: Callable[[float], bool], lo: float, hi: float, rel: float = 1e-15, abs_tol: float = 0.0
) -> float:
    """Smallest ``a`` with ``pred(a)``; needs ``pred(hi)`` and not ``pred(lo)``."""
    return -supremum(lambda a: pred(-a), -hi, -lo, rel, abs_tol)


def solve_problem_12(joint: Joint, dt: float, q: float, dq: float, problem=ExactStep):
    """Brute-force ``(lb, ub)`` of problem (12), or ``None`` when no feasible point is found.

    ``problem`` decides the constraints: :class:`ExactStep` (problem (12)) or
    :class:`SettleStep` (its settling form).
    """
    step = problem(joint, dt, q, dq)
    a0 = find_feasible_point(step)
    if a0 is None:
        return None
    # Bisection to ~1e-13 of the acceleration scale (and 1e-15 relative).
    tol = 1e-13 * joint.acc_scale
    ub = (
        joint.ddq_max
        if step.feasible(joint.ddq_max)
        else supremum(step.feasible, a0, joint.ddq_max, abs_tol=tol)
    )
    lb = (
        joint.ddq_min
        if step.feasible(joint.ddq_min)
        else infimum(step.feasible, joint.ddq_min, a0, abs_tol=tol)
    )
    return lb, ub


def single_constraint_upper_bound(
    pred: Callable[[float], bool], big: float, abs_tol: float = 1e-12
) -> float:
    """Supremum of ``{a : pred(a)}`` for a one-sided constraint, searched within ``[-big, big]``.

    Returns ``-inf`` if even ``-big`` fails and ``+inf`` if ``big`` holds; otherwise the
    supremum to ``1e-15`` relative or ``abs_tol``.
    """
    if not pred(-big):
        return -math.inf
    if pred(big):
        return math.inf
    return supremum(pred, -big, big, abs_tol=abs_tol)


# --------------------------------------------------------------------------------------------
# The paper's Algorithms 1-3, transcribed as printed (scalar, symmetric limits)
# --------------------------------------------------------------------------------------------


def paper_algorithm_1(q, dq, q_min, q_max, dt):
    """Algorithm 1 (accBoundsFromPosLimits) line by line.

    The only change: as printed, lines 2 and 4 divide 0 by 0 when ``dq = 0`` at a position
    limit. ``ddq_M2`` and ``ddq_m2`` are ``-dq^2 / (2 d)`` and ``dq^2 / (2 d)``, which are 0 for
    ``dq = 0`` and any ``d > 0``, so we take 0 whenever ``dq = 0``; elsewhere the printed
    expressions are used unchanged.
    """
    ddq_m1 = -dq / dt  # line 1, "ddq_M1" (the same value serves the lower side, line 14)
    ddq_m2_upper = 0.0 if dq == 0 else -(dq**2) / (2 * (q_max - q))  # line 2
    ddq_m3_upper = 2 * (q_max - q - dt * dq) / (dt**2)  # line 3
    ddq_m2_lower = 0.0 if dq == 0 else dq**2 / (2 * (q - q_min))  # line 4
    ddq_m3_lower = 2 * (q_min - q - dt * dq) / (dt**2)  # line 5
    if dq >= 0:  # line 6
        lb = ddq_m3_lower
        ub = ddq_m3_upper if ddq_m3_upper > ddq_m1 else min(ddq_m1, ddq_m2_upper)
    else:
        ub = ddq_m3_upper
        lb = ddq_m3_lower if ddq_m3_lower < ddq_m1 else max(ddq_m1, ddq_m2_lower)
    return lb, ub


def paper_algorithm_2(q, dq, q_min, q_max, ddq_max, dt, *, with_discriminants=False):
    """Algorithm 2 (accBoundsFromViability) line by line."""
    a = dt**2
    b = dt * (2 * dq + ddq_max * dt)
    c = dq**2 - 2 * ddq_max * (q_max - q - dt * dq)
    ddq_1 = -dq / dt
    delta_upper = b**2 - 4 * a * c
    ub = max(ddq_1, (-b + math.sqrt(delta_upper)) / (2 * a)) if delta_upper >= 0 else ddq_1
    b = 2 * dt * dq - ddq_max * dt**2
    c = dq**2 - 2 * ddq_max * (q + dt * dq - q_min)
    delta_lower = b**2 - 4 * a * c
    lb = min(ddq_1, (-b - math.sqrt(delta_lower)) / (2 * a)) if delta_lower >= 0 else ddq_1
    if with_discriminants:
        return lb, ub, delta_upper, delta_lower
    return lb, ub


def paper_algorithm_3(q, dq, joint: Joint, dt):
    """Algorithm 3: ``max`` of the four lower bounds, ``min`` of the four upper bounds."""
    lower = [0.0, 0.0, 0.0, -joint.ddq_max]
    upper = [0.0, 0.0, 0.0, joint.ddq_max]
    lower[0], upper[0] = paper_algorithm_1(q, dq, joint.q_min, joint.q_max, dt)
    lower[1] = (-joint.dq_max - dq) / dt
    upper[1] = (joint.dq_max - dq) / dt
    lower[2], upper[2] = paper_algorithm_2(q, dq, joint.q_min, joint.q_max, joint.ddq_max, dt)
    return max(lower), min(upper), lower, upper


def paper_orderings_position(q, dq, q_max, dt):
    """The three quantities of Fig. 2a (upper side), as printed."""
    m1 = -dq / dt
    m2 = -(dq**2) / (2 * (q_max - q))
    m3 = 2 * (q_max - q - dt * dq) / dt**2
    return m1, m2, m3


def paper_roots_viability(q, dq, q_max, ddq_max, dt):
    """``ddq_1`` and the roots ``ddq_2 <= ddq_3`` of (26)-(28) (``None`` if ``Delta < 0``)."""
    a = dt**2
    b = dt * (2 * dq + ddq_max * dt)
    c = dq**2 - 2 * ddq_max * (q_max - q - dt * dq)
    delta = b * b - 4 * a * c
    ddq_1 = -dq / dt
    if delta < 0:
        return ddq_1, None, None
    return ddq_1, (-b - math.sqrt(delta)) / (2 * a), (-b + math.sqrt(delta)) / (2 * a)


# --------------------------------------------------------------------------------------------
# Vectorised helpers: trajectories, eq. (2), continuous-time extrema, state sampling
# --------------------------------------------------------------------------------------------


def integrate(q, dq, a, dt):
    """Eq. (1)."""
    return q + dt * dq + 0.5 * dt * dt * a, dq + dt * a


def step_position_extrema(q, dq, a, dt):
    """Min and max of ``q + t dq + t^2 a / 2`` over ``t`` in ``[0, dt]``, vectorised."""
    q, dq, a = np.broadcast_arrays(*(np.asarray(x, float) for x in (q, dq, a)))
    p_end = q + dt * dq + 0.5 * dt * dt * a
    with np.errstate(divide="ignore", invalid="ignore"):
        t_star = np.where(a != 0.0, -dq / a, -1.0)
    inside = (t_star > 0.0) & (t_star < dt)
    p_vertex = np.where(inside, q + t_star * dq + 0.5 * t_star * t_star * a, q)
    return (
        np.minimum(np.minimum(q, p_end), p_vertex),
        np.maximum(np.maximum(q, p_end), p_vertex),
    )


def sample_viable_states(joint: Joint, rng: np.random.Generator, n: int):
    """States of ``Vc`` stratified over where the interesting constraints bind.

    A quarter uniform in ``Vc``, a quarter close to the viability boundary (eqs. (8)-(9)),
    a quarter close to a position limit, a quarter close to the velocity limit. Only states
    that :func:`exactly_viable` accepts are returned.
    """
    span = joint.q_max - joint.q_min
    kinds = np.arange(n) % 4
    q = joint.q_min + span * rng.uniform(0.0, 1.0, n)
    near_limit = kinds == 2
    gap = span * 10.0 ** rng.uniform(-9.0, -1.0, n)
    side_up = rng.uniform(size=n) < 0.5
    q = np.where(near_limit, np.where(side_up, joint.q_max - gap, joint.q_min + gap), q)
    lo = np.maximum(min_viable_velocity(q, joint), -joint.dq_max)
    hi = np.minimum(max_viable_velocity(q, joint), joint.dq_max)
    s = rng.uniform(0.0, 1.0, n)
    dq = lo + s * (hi - lo)
    close = 1.0 - 10.0 ** rng.uniform(-9.0, -2.0, n)
    towards_upper = rng.uniform(size=n) < 0.5
    # Near the viability boundary, at distances where the curve lies below dq_max.
    reach_up = min(joint.dq_max**2 / (2.0 * joint.brake_up), span)
    reach_down = min(joint.dq_max**2 / (2.0 * joint.brake_down), span)
    u = rng.uniform(0.0, 1.0, n)
    q_boundary = np.where(towards_upper, joint.q_max - u * reach_up, joint.q_min + u * reach_down)
    q = np.where(kinds == 1, q_boundary, q)
    boundary = np.where(
        towards_upper, close * max_viable_velocity(q, joint), close * min_viable_velocity(q, joint)
    )
    lo = np.maximum(min_viable_velocity(q, joint), -joint.dq_max)
    hi = np.minimum(max_viable_velocity(q, joint), joint.dq_max)
    dq = np.where(kinds == 1, np.clip(boundary, lo, hi), dq)
    at_speed = np.where(towards_upper, close * joint.dq_max, -close * joint.dq_max)
    dq = np.where(kinds == 3, np.clip(at_speed, lo, hi), dq)
    keep = [i for i in range(n) if exactly_viable(joint, q[i], dq[i])]
    return q[keep], dq[keep]


def vector_supremum(pred, lo: np.ndarray, hi: np.ndarray, iterations: int = 200) -> np.ndarray:
    """Elementwise float bisection: ``pred`` holds at ``lo``, fails at ``hi`` (search aid)."""
    lo, hi = np.array(lo, float), np.array(hi, float)
    for _ in range(iterations):
        mid = lo + 0.5 * (hi - lo)
        ok = pred(mid)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    return lo


# --------------------------------------------------------------------------------------------
# Parameter sets used across the tests
# --------------------------------------------------------------------------------------------

DYADIC = Joint(-0.5, 0.5, 2.0, 8.0)  # with dt = 0.125 every boundary value below is exact

PARAMETER_SETS = {
    "fig3": (FIG3, 0.1),
    "fig4": (FIG4, 0.01),
    "fig4_dt_1e-5": (FIG4, 1e-5),
    "fig1_dt_0.05": (Joint(-1.0, 1.0, 5.0, 15.0), 0.05),
    "limits_1e4": (Joint(-1e4, 1e4, 1e4, 1e4), 0.01),
    "acc_1e4": (Joint(-1.0, 1.0, 1e4, 1e4), 1e-3),
    "asymmetric": (Joint(-1.0, 0.5, 3.0, 20.0, -5.0), 0.02),
    "asymmetric_reversed": (Joint(-0.3, 0.7, 1.5, 4.0, -30.0), 0.01),
    "violates_11": (FIG3, 0.3),
}
"""Name -> (joint, dt): Figs. 1, 3, 4 of the paper, a tiny step, large limits, asymmetric
acceleration limits both ways, and one set outside condition (11)."""


def random_states(rng, shape, joints):
    """States in and around F: 5% beyond each position limit, 20% beyond the velocity limit."""
    lo = np.array([j.q_min for j in joints])
    hi = np.array([j.q_max for j in joints])
    v = np.array([j.dq_max for j in joints])
    span = hi - lo
    q = lo - 0.05 * span + 1.1 * span * rng.uniform(size=(*shape, len(joints)))
    dq = 1.2 * v * rng.uniform(-1.0, 1.0, size=(*shape, len(joints)))
    return q, dq


def adversary_commands(rng, kind, sign, dq, huge):
    """The desired accelerations of the closed-loop adversaries, and their new signs.

    ``kind`` per joint: 0 pushes to ``q_max``, 1 to ``q_min``, 2 follows the velocity
    (accelerates in the direction of motion), 3 is bang-bang with ``sign``, which flips with
    probability 5 % per step.
    """
    sign = np.where(rng.uniform(size=sign.shape) < 0.05, -sign, sign)
    desired = np.select(
        [kind == 0, kind == 1, kind == 2],
        [huge, -huge, np.where(dq >= 0.0, huge, -huge)],
        sign * huge,
    )
    return desired, sign
