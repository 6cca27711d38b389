"""Dense-time oracle: problem (12) by sampling the step and bisecting the acceleration.

Problem (12) asks for the accelerations ``a`` with ``|a| <= ddq_max`` whose step (5) stays in
``F`` for all ``t in [0, dt]`` and ends in the viability kernel, (8)-(9). The velocity is
linear in ``t``, so its limit is checked at ``t = dt``; the viability conditions are checked
exactly at the next state (1); only the position constraint (13) is sampled, at ``M`` times.

**The feasible set is an interval** (``docs/design.md``, "problem (12) is one-dimensional"). Every
constraint of (12) is monotone in
``a``: the position ``q + t dq + t^2 a / 2`` at each ``t``, the next velocity ``dq + dt a`` and
``dq_1 -+ sqrt(2 ddq_max (q_max - q_1))`` (resp. ``(q_1 - q_min)``) all increase with ``a``. So the
*upper-side* constraints (toward ``q_max`` and ``+dq_max``) hold on ``a <= U`` and the
*lower-side* ones on ``a >= L``, for the sampled problem as for the exact one. A grid over
``[-ddq_max, ddq_max]`` checks that structure and brackets ``U`` and ``L``, each of which is
then bisected on its own side's constraints; ``L > U`` or an empty side is infeasibility.
A one-point interval (a state on the boundary of ``Vc``), narrower than the grid, is found
all the same, and intervals narrower than the bisection bracket are returned as one point;
exactly on that boundary rounding decides, and some such states come out infeasible
by an ulp of the viability test (the campaign's *borderline* states).

**Sampling error, in acceleration** (``docs/design.md``, "continuous-time position limits").
Sampling keeps the constraints at the sample times only, an outer approximation:
``U_sampled >= U`` and ``L_sampled <= L``. Between
two samples ``t_j < t < t_{j+1}`` a concave step (``a < 0``) exceeds the chord through its
samples by ``|a| (t - t_j) (t_{j+1} - t) / 2``, at most ``|a| s^2 / 8`` for a spacing ``s``.
That position error becomes an acceleration error through the sensitivity ``2 / t^2`` of the
constraint at the binding time ``t``: lowering ``a`` by ``delta`` lowers the position at ``t``
by ``delta t^2 / 2``, so the sampled bound is within ``delta`` of the exact one iff

    |a| (t - t_j) (t_{j+1} - t) <= delta t^2    on every interval.

Uniform samples ``t_j = j s`` cannot give a useful ``delta``: ``[s, 2 s]`` needs
``delta = |a| / 8`` and nothing bounds it on ``[0, s]`` (the sensitivity is unbounded as
``t -> 0``, which happens at states near ``(q_max, 0+)``). Geometric samples
``t_{j+1} = r t_j`` bound the ratio ``(u - 1)(r - u) / u^2``, ``u = t / t_j in [1, r]``, by
its maximum ``(r - 1)^2 / (4 r)``:

    U <= U_sampled <= U + delta,   delta = ddq_max (r - 1)^2 / (4 r),

and the mirror for ``L``, since the other constraints are exact and the acceleration limit
caps ``|a|`` (``L`` and ``U`` move independently by the monotone structure). The samples run
from ``t_1 = first_sample dt`` to ``t_M = dt``, so ``r = first_sample^(-1 / (M - 1))``. On
``[0, t_1]`` the chord bound is the absolute ``ddq_max t_1^2 / 8``, far below a rounding
error of ``q`` (~1e-20 rad for ``dt = 0.1 s``): the guarantee holds for every state but those
with ``0 < q_max - q < ddq_max t_1^2 / 2`` (and the mirror), i.e. none that a double can
represent away from zero, and ``(q_max, dq)`` with ``0 < dq < ddq_max t_1 / 2``, outside ``V``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from verify.oracles.base import INFEASIBLE, OK, Oracle, OracleResult, Tolerance
from verify.oracles.horizon_problem import in_feasible_set
from verify.sets.definition import ParameterSet

#: Default number of position samples per step: ``delta ~ 7.5e-7 ddq_max``.
N_SAMPLES = 12_000
#: Default first sample time, as a fraction of the step.
FIRST_SAMPLE = 1e-9
#: Default number of grid points over ``[-ddq_max, ddq_max]``.
N_GRID = 33
#: Bisection stops when the bracket is this fraction of ``ddq_max``.
BISECTION_TOL = 1e-10


def braking_speed(braking: float, room):
    """``sqrt(2 b max(room, 0))``: the largest speed toward a limit ``room`` away from which
    braking ``b`` still stops in time, the right-hand side of (8) (and of (9), mirrored)."""
    return np.sqrt(2.0 * braking * np.maximum(room, 0.0))


class DenseTimeOracle(Oracle):
    """Problem (12) with the position constraint sampled at ``n_samples`` geometric times."""

    name = "dense"

    def __init__(
        self,
        params: ParameterSet,
        n_samples: int = N_SAMPLES,
        first_sample: float = FIRST_SAMPLE,
        n_grid: int = N_GRID,
    ) -> None:
        super().__init__(params)
        if n_samples < 2 or not 0.0 < first_sample < 1.0 or n_grid < 2:
            raise ValueError("need n_samples >= 2, 0 < first_sample < 1 and n_grid >= 2")
        self.ratio = first_sample ** (-1.0 / (n_samples - 1))
        self.times = params.dt * self.ratio ** np.arange(1 - n_samples, 1)
        self.grid = np.linspace(-params.ddq_max, params.ddq_max, n_grid)

    def tolerance(self) -> Tolerance:
        ddq_max, r = self.params.ddq_max, self.ratio
        sampling = ddq_max * (r - 1.0) ** 2 / (4.0 * r)
        bisection = 2.0 * BISECTION_TOL * ddq_max  # one bracket, two for a merged one point
        return Tolerance(
            sampling + bisection,
            f"geometric position samples with ratio r = {r:.6g}: the sampled bounds exceed the "
            f"exact ones of (12) by at most ddq_max (r - 1)^2 / (4 r) = {sampling:.3g} (chord "
            f"error |a| (t - t_j)(t_{{j+1}} - t) / 2 over the sensitivity t^2 / 2 at the binding "
            f"time t), plus two bisection brackets, {bisection:.3g}; velocity, viability and "
            "acceleration constraints are exact.",
        )

    def _sides(self, q: float, dq: float, a) -> tuple[np.ndarray, np.ndarray]:
        """Whether the upper-side and the lower-side constraints of (12) hold at ``a``."""
        limits, dt = self.params.limits, self.params.dt
        dq_max = limits.dq_max[0]
        a = np.asarray(a, dtype=float)
        t = self.times
        # (13) at the samples by (5), as margins to the limits: q_max - q is exact near the
        # limit (Sterbenz), so rounding stays relative to the margin, not to |q|.
        travel = t * dq + 0.5 * t * t * a[..., None]
        room_up = limits.q_max[0] - q - travel[..., -1]  # q_max - q_1, recursion (1)
        room_lo = q - limits.q_min[0] + travel[..., -1]  # q_1 - q_min
        dq_1 = dq + dt * a
        kernel_up, kernel_lo = self.next_state_sides(room_up, room_lo, dq_1)
        upper = (travel.max(axis=-1) <= limits.q_max[0] - q) & (dq_1 <= dq_max) & kernel_up
        lower = (travel.min(axis=-1) >= limits.q_min[0] - q) & (dq_1 >= -dq_max) & kernel_lo
        return upper, lower

    def next_state_sides(self, room_up, room_lo, dq_1) -> tuple[np.ndarray, np.ndarray]:
        """Whether the next state meets the upper-side and the lower-side conditions of the
        kernel it must end in: (8) and (9), ``dq_1 <= sqrt(2 ddq_max (q_max - q_1))`` and the
        mirror, exactly (``room_up = q_max - q_1``, ``room_lo = q_1 - q_min``). Each is
        monotone in ``a`` (module docstring)."""
        ddq_max = self.params.ddq_max
        return (
            dq_1 <= braking_speed(ddq_max, room_up),  # (8)
            dq_1 >= -braking_speed(ddq_max, room_lo),  # (9)
        )

    def _bisect(self, holds, inside: float, outside: float) -> float:
        """The end of ``{a: holds(a)}`` between ``inside`` (holds) and ``outside`` (fails)."""
        while abs(outside - inside) > BISECTION_TOL * self.params.ddq_max:
            middle = 0.5 * (inside + outside)
            if holds(middle):
                inside = middle
            else:
                outside = middle
        return inside

    def _interval(self, q: float, dq: float) -> tuple[float, float, str]:
        if not in_feasible_set(q, dq, self.params.limits):
            return math.nan, math.nan, INFEASIBLE
        upper, lower = self._sides(q, dq, self.grid)
        # Monotone constraints: `upper` must read True..False and `lower` False..True.
        if np.any(np.diff(upper.astype(int)) > 0) or np.any(np.diff(lower.astype(int)) < 0):
            return math.nan, math.nan, "dense: the sampled constraints are not monotone in a"
        if not upper[0] or not lower[-1]:
            return math.nan, math.nan, INFEASIBLE
        grid = self.grid
        i, j = np.flatnonzero(upper)[-1], np.flatnonzero(lower)[0]
        ub, lb = grid[i], grid[j]
        if i < grid.size - 1:
            ub = self._bisect(lambda a: self._sides(q, dq, a)[0], grid[i], grid[i + 1])
        if j > 0:
            lb = self._bisect(lambda a: self._sides(q, dq, a)[1], grid[j], grid[j - 1])
        # lb, ub are within one bracket of the sampled L, U: lb > ub + 2 brackets proves L > U.
        bracket = BISECTION_TOL * self.params.ddq_max
        if lb > ub + 2.0 * bracket:
            return math.nan, math.nan, INFEASIBLE
        if lb > ub:  # a one-point interval, narrower than the brackets
            lb = ub = 0.5 * (lb + ub)
        return float(lb), float(ub), OK

    def solve(self, *state: float) -> OracleResult:
        start = time.perf_counter()
        q, dq = self.state_values(state)
        lb, ub, status = self._interval(q, dq)
        return OracleResult(lb, ub, status=status, solve_time=time.perf_counter() - start)
