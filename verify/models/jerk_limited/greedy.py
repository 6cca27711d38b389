"""Jerk-limited bounds by simulation: greedy braking, step by step, and bisection on ``a_0``.

The model (``docs/jerk_oracles.md``): state ``(q, dq, a_prev)``; the command ``a_k`` is held
over step ``k`` (positions (5) in continuous time, velocities at the samples) and obeys
``|a_k| <= ddq_max`` and ``|a_k - a_{k-1}| <= J dt`` (``a_{-1} = a_prev``).

**Greedy braking is pointwise lowest.** For a fixed ``a_0`` the sequence
``a_k = max(a_{k-1} - J dt, -ddq_max) = max(a_0 - k J dt, -ddq_max)`` is, step by step, the
lowest acceleration any feasible continuation can command (by induction: a lower ``a_{k-1}``
only lowers the lowest ``a_k`` allowed), so its velocities and its positions at every
instant are the lowest of all continuations. Hence the *upper-side* constraints
(``q(t) <= q_max``, ``dq_k <= dq_max``) can be met after ``a_0`` iff they hold along greedy
braking; both its peak position and its peak velocity increase with ``a_0``. The simulation
runs until the braking has certainly stopped (:func:`braking_steps`): afterwards the velocity
and the position only decrease, so the upper side cannot fail later. The lower side is the
mirror image (``q -> -q``, limits swapped, ``dq, a -> -dq, -a``).

**What this oracle computes.** The two-sided *greedy interval* ``[L, U]``: ``U`` the largest
``a_0`` in the jerk window and the acceleration limits whose upper side holds, ``L`` the
smallest whose lower side holds. Both sides are necessary, so the true interval always lies
inside ``[L, U]`` (an outer estimate); it equals it when the joint can come to rest after
either greedy stop without breaking the other side's limits, which is what the jerk
condition of the closed form claims. The horizon oracles (:mod:`verify.models.jerk_limited.horizon`)
solve the two-sided problem itself and check that claim.

**Per constraint.** Each side's bound is the minimum of five: the jerk window
``a_prev +- J dt``, the acceleration limit, the exact step-0 interval of the position
(:func:`verify.oracles.horizon_problem.first_step_bounds`, the step whose sensitivity is unbounded),
the peak velocity and the peak position of the steps ``k >= 1``; :class:`SideBounds` keeps
all five, so the sampler can tell which one binds.

**Error bound.** Multisection (:data:`GRID` points per round) brackets every bound within
``BISECTION_TOL ddq_max``. The simulation runs in the near-limit coordinates ``p = q - q_max``
(exact near the limit, by Sterbenz), so its rounding is relative to the travel: after ``n``
steps at most ``3 n eps R`` rad with ``R`` the larger of the range and one braking distance.
A peak in a step ``k >= 1`` lies at ``t >= dt`` from the start, where raising ``a_0`` by
``delta`` raises the position by at least ``delta dt^2 / 2`` (every later greedy command rises
or stays), so that rounding moves ``U`` by at most ``2 * 3 n eps R / dt^2``; the velocity
rises by at least ``delta dt``. :meth:`GreedyBrakingOracle.tolerance` is their sum.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from verify.models.jerk_limited.horizon import JERK_STATE_NAMES
from verify.models.jerk_limited.keys import has_jerk, jerk_step
from verify.oracles.base import INFEASIBLE, OK, Oracle, OracleResult, Tolerance
from verify.oracles.horizon_problem import first_step_bounds, in_feasible_set
from verify.sets.definition import ParameterSet, full_braking_steps, one_joint_limits

#: Candidates of ``a_0`` per multisection round (each round narrows a bracket by ``GRID - 1``;
#: 9 costs the fewest candidate evaluations to a bracket of 1e-11 among 9, 17, 33 and 65).
GRID = 9
#: Multisection stops when every bracket is this fraction of ``ddq_max``.
BISECTION_TOL = 1e-11
#: The constraints of one side, in the order :class:`SideBounds` holds them.
CONSTRAINTS = (
    "jerk_window",
    "acceleration_limit",
    "step0_position",
    "peak_velocity",
    "peak_position",
)


def braking_steps(params: ParameterSet) -> int:
    """Steps after which greedy braking has stopped (``dq <= 0`` with a command ``<= 0``, so
    that it only slows down from then on), from any state whose velocities stay within
    ``dq_max``: at most ``ceil(2 ddq_max / (J dt))`` steps of ramp from ``ddq_max`` to
    ``-ddq_max``, then at most ``ceil(dq_max / (ddq_max dt))`` of full braking from at most
    ``dq_max``, plus 2. A run whose velocity exceeds ``dq_max`` fails its velocity test
    whether it stopped or not."""
    ramp = math.ceil(2.0 * params.ddq_max / jerk_step(params) - 1e-12)
    brake = full_braking_steps(params.dq_max, params.ddq_max, params.dt)
    return ramp + brake + 2


def greedy_peaks(p0, v0, a0, params: ParameterSet) -> tuple[np.ndarray, np.ndarray]:
    """Peak position (steps ``k >= 1``, continuous time) and peak velocity of greedy braking.

    ``p0 = q - q_max`` (the upper frame), ``v0 = dq``, ``a0`` the first command; arrays
    broadcasting together. Returns ``(peak_p, peak_v)``: the largest ``p(t)`` over the steps
    ``1 .. n - 1`` and the largest ``dq_k`` over ``k = 1 .. n`` (``n`` =
    :func:`braking_steps`), and raises nothing (a non-stopping run shows in ``peak_v``).
    """
    h, n = params.dt, braking_steps(params)
    p0, v0, a0 = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (p0, v0, a0)))
    k = np.arange(n)
    a = np.maximum(a0[..., None] - k * jerk_step(params), -params.ddq_max)
    v = v0[..., None] + np.cumsum(h * a, axis=-1)  # dq_1 .. dq_n
    v_start = np.concatenate([v0[..., None], v[..., :-1]], axis=-1)  # dq_0 .. dq_{n-1}
    p_end = p0[..., None] + np.cumsum(h * v_start + 0.5 * h * h * a, axis=-1)  # p_1 .. p_n
    # Steps 1 .. n - 1 start at p_k, dq_k with command a_k; the apex is inside the step if
    # the velocity crosses zero there (a < 0 < dq, -dq / a < h), else an end is highest.
    ps, vs, ak, pe = p_end[..., :-1], v[..., :-1], a[..., 1:], p_end[..., 1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        inside = (ak < 0.0) & (vs > 0.0) & (vs < -ak * h)
        apex = np.where(inside, ps + vs * vs / (-2.0 * np.where(inside, ak, -1.0)), -np.inf)
    peak_p = np.max(np.maximum(np.maximum(ps, pe), apex), axis=-1, initial=-np.inf)
    return peak_p, np.max(v, axis=-1)


def supremum(holds, lo: np.ndarray, hi: np.ndarray, tol: float) -> np.ndarray:
    """``sup {a in [lo, hi] : holds(a)}`` per entry for a ``holds`` that is true then false
    in ``a``; ``-inf`` where it fails at ``lo`` (or ``lo > hi``). Multisection with
    :data:`GRID` candidates per round, to a bracket of ``tol``; the value is the bracket's
    inner end (where ``holds`` was seen true)."""
    lo, hi = np.broadcast_arrays(np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))
    empty = ~(lo <= hi) | ~holds(lo)
    top = holds(hi) & ~empty
    whole = hi
    hi = np.where(empty | top, lo, hi)
    fractions = np.linspace(0.0, 1.0, GRID)
    while np.any(hi - lo > tol):
        grid = lo[..., None] + (hi - lo)[..., None] * fractions
        ok = holds(grid)
        last = GRID - 1 - np.argmax(ok[..., ::-1], axis=-1)  # ok[..., 0] holds (it is lo)
        lo, hi = (
            np.take_along_axis(grid, last[..., None], -1)[..., 0],
            np.take_along_axis(grid, np.minimum(last + 1, GRID - 1)[..., None], -1)[..., 0],
        )
    return np.where(empty, -np.inf, np.where(top, whole, lo))


@dataclass(frozen=True)
class SideBounds:
    """The largest ``a_0`` each constraint of one side allows (``-inf``: none), per state.

    For the lower side the values are of ``-a_0`` (the mirror frame).
    """

    jerk_window: np.ndarray
    acceleration_limit: np.ndarray
    step0_position: np.ndarray
    peak_velocity: np.ndarray
    peak_position: np.ndarray

    @property
    def bound(self) -> np.ndarray:
        """The side's bound: the smallest of the five."""
        return np.minimum.reduce([getattr(self, c) for c in CONSTRAINTS])

    @property
    def binding(self) -> np.ndarray:
        """Name of the constraint that binds (the first of :data:`CONSTRAINTS` at the min)."""
        values = np.stack([getattr(self, c) for c in CONSTRAINTS])
        return np.asarray(CONSTRAINTS)[np.argmin(values, axis=0)]


def upper_side(p0, v0, a_prev, params: ParameterSet, tol: float | None = None) -> SideBounds:
    """Bounds of the upper side in the upper frame ``p0 = q - q_max``, ``v0 = dq``."""
    p0, v0, a_prev = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (p0, v0, a_prev)))
    tol = BISECTION_TOL * params.ddq_max if tol is None else tol
    frame = one_joint_limits(-(params.q_max - params.q_min), 0.0, params.dq_max, params.ddq_max)
    step0 = np.array(
        [
            first_step_bounds(p, v, frame, params.dt)[1]
            for p, v in zip(p0.ravel(), v0.ravel(), strict=True)
        ]
    ).reshape(p0.shape)
    window_hi = a_prev + jerk_step(params)
    lo = np.maximum(a_prev - jerk_step(params), -params.ddq_max)
    hi = np.minimum(window_hi, params.ddq_max)

    def search(index: int):
        def holds(a):
            extra = (slice(None),) * p0.ndim + (None,) * (np.ndim(a) - p0.ndim)
            peaks = greedy_peaks(p0[extra], v0[extra], a, params)
            return peaks[0] <= 0.0 if index == 0 else peaks[1] <= params.dq_max

        return supremum(holds, lo, hi, tol)

    return SideBounds(
        jerk_window=window_hi,
        acceleration_limit=np.full(p0.shape, params.ddq_max),
        step0_position=step0,
        peak_velocity=search(1),
        peak_position=search(0),
    )


@dataclass(frozen=True)
class GreedyInterval:
    """The two-sided greedy interval at each state, with each side's per-constraint bounds."""

    lb: np.ndarray
    ub: np.ndarray
    upper: SideBounds
    lower: SideBounds  # of -a_0, in the mirror frame

    @property
    def feasible(self) -> np.ndarray:
        return np.isfinite(self.lb) & np.isfinite(self.ub) & (self.lb <= self.ub)


def greedy_interval(
    q, dq, ddq_prev, params: ParameterSet, tol: float | None = None
) -> GreedyInterval:
    """:class:`GreedyInterval` at the states ``(q, dq, ddq_prev)`` (arrays, broadcasting),
    each bound bracketed within ``tol`` (default ``BISECTION_TOL ddq_max``)."""
    if not has_jerk(params):
        raise ValueError(f"parameter set {params.name!r} has no jerk limit")
    q, dq, a = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (q, dq, ddq_prev)))
    upper = upper_side(q - params.q_max, dq, a, params, tol)
    lower = upper_side(params.q_min - q, -dq, -a, params, tol)
    return GreedyInterval(-lower.bound, upper.bound, upper, lower)


class GreedyBrakingOracle(Oracle):
    """The two-sided greedy interval of a jerk set (see the module docstring)."""

    name = "jerk_greedy"
    state_names: ClassVar[tuple[str, ...]] = JERK_STATE_NAMES

    def __init__(self, params: ParameterSet) -> None:
        if not has_jerk(params):
            raise ValueError(f"parameter set {params.name!r} has no jerk limit")
        super().__init__(params)

    def tolerance(self) -> Tolerance:
        p = self.params
        n = braking_steps(p)
        reach = max(p.q_max - p.q_min, p.dq_max**2 / p.ddq_max)
        rounding = 2.0 * 3.0 * n * np.finfo(float).eps * reach / (p.dt * p.dt)
        bracket = BISECTION_TOL * p.ddq_max
        return Tolerance(
            rounding + bracket,
            f"greedy braking simulated for n = {n} steps in near-limit coordinates: rounding "
            f"<= 3 n eps R = {3 * n * np.finfo(float).eps * reach:.2g} rad (R = {reach:.3g} "
            "rad, the range or a braking distance), moved into a_0 through the sensitivity "
            f"dt^2 / 2 of a peak in a step k >= 1: {rounding:.2g} rad/s^2; plus the "
            f"multisection bracket {bracket:.2g}. Step 0 is its exact interval. Exact for "
            "the two-sided problem where the jerk condition holds (an outer estimate "
            "elsewhere).",
        )

    def solve(self, *state: float) -> OracleResult:
        start = time.perf_counter()
        q, dq, ddq_prev = self.state_values(state)
        if not in_feasible_set(q, dq, self.params.limits):
            return OracleResult(math.nan, math.nan, status=INFEASIBLE)
        g = greedy_interval(q, dq, ddq_prev, self.params)
        lb, ub = float(g.lb), float(g.ub)
        status = OK if g.feasible else INFEASIBLE
        if status != OK:
            lb = ub = math.nan
        return OracleResult(lb, ub, status=status, solve_time=time.perf_counter() - start)
