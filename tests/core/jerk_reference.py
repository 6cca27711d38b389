"""Independent references for the jerk-limited bounds. Nothing here imports ``core``.

Model: the command ``a_k`` is held over step ``k`` (length ``dt``); ``|a_k - a_{k-1}| <= s``
with ``s = dddq_max dt`` and ``a_{-1} = ddq_prev``; positions are checked in continuous
time, velocities at the samples.

* :func:`greedy_interval`: per side, a command is tested by *simulating* greedy braking
  ``a_k = max(a_{k-1} - s, ddq_min)`` step by step, with the apex inside a step where the
  velocity crosses zero; bisection over the jerk window finds the largest admissible
  command. The lower side is the same simulation of the mirrored joint.
* :func:`socp_interval`: the exact two-sided problem truncated at a long horizon with rest
  at its end (``v_N = 0``, ``a_{N-1} = 0``), as a second-order cone program: the position
  over a step, ``d_k - v_k t - a_k t^2 / 2 >= 0`` on ``[0, dt]``, is written by the
  Lukacs certificate ``sigma(t) + t (dt - t) mu`` (``sigma`` a square, ``mu >= 0``).
* :func:`settling_upper_bound`: the largest command toward ``q_max`` from which the joint
  comes to rest at a sample without reversing: the upper limits alone, a truncated horizon
  ending at rest (``v_N = 0``, ``|a_{N-1}| <= s``) with non-negative sampled velocities,
  the position in continuous time as in :func:`socp_interval`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JerkJoint:
    """One joint's limits (``ddq_min`` negative, ``dddq_max`` finite)."""

    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    ddq_min: float
    dddq_max: float

    def mirrored(self) -> JerkJoint:
        return JerkJoint(
            -self.q_max, -self.q_min, self.dq_max, -self.ddq_min, -self.ddq_max, self.dddq_max
        )


def step_peak(x: float, v: float, a: float, dt: float) -> float:
    """The highest position over one step from ``(x, v)`` with acceleration ``a``."""
    end = x + v * dt + 0.5 * a * dt * dt
    peak = max(x, end)
    if v > 0.0 and a < 0.0 and v < -a * dt:
        peak = max(peak, x + v * v / (-2.0 * a))
    return peak


def greedy_admissible(joint: JerkJoint, q: float, dq: float, a0: float, dt: float) -> bool:
    """Whether greedy braking from ``a0`` keeps ``q(t) <= q_max`` and ``dq_k <= dq_max``."""
    step = joint.dddq_max * dt
    x, v, a = q, dq, a0
    while True:
        if step_peak(x, v, a, dt) > joint.q_max:
            return False
        x, v = x + v * dt + 0.5 * a * dt * dt, v + a * dt
        if v > joint.dq_max:
            return False
        if v <= 0.0 and a <= 0.0:
            return True
        a = max(a - step, joint.ddq_min)


def upper_bound(joint: JerkJoint, q: float, dq: float, a_prev: float, dt: float) -> float:
    """The largest admissible command of the window toward ``q_max`` (``-inf``: none)."""
    step = joint.dddq_max * dt
    lo = max(a_prev - step, joint.ddq_min)
    hi = min(a_prev + step, joint.ddq_max)
    if lo > hi or not greedy_admissible(joint, q, dq, lo, dt):
        return -math.inf
    if greedy_admissible(joint, q, dq, hi, dt):
        return hi
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if greedy_admissible(joint, q, dq, mid, dt) else (lo, mid)
    return lo


def greedy_interval(
    joint: JerkJoint, q: float, dq: float, a_prev: float, dt: float
) -> tuple[float, float]:
    """``(lb, ub)`` by simulation and bisection; ``lb > ub`` where no command is admissible."""
    ub = upper_bound(joint, q, dq, a_prev, dt)
    lb = -upper_bound(joint.mirrored(), -q, -dq, -a_prev, dt)
    return lb, ub


def socp_interval(
    joint: JerkJoint, q: float, dq: float, a_prev: float, dt: float, horizon: int
) -> tuple[float, float] | None:
    """The exact two-sided interval of ``a_0`` (truncated at ``horizon`` with rest), or None."""
    import cvxpy as cp

    n = horizon
    a = cp.Variable(n)
    v = cp.hstack([dq, dq + dt * cp.cumsum(a)])  # v_0 .. v_n
    x = cp.hstack([q, q + dt * cp.cumsum(v[:n]) + 0.5 * dt * dt * cp.cumsum(a)])  # x_0 .. x_n
    step = joint.dddq_max * dt
    jumps = cp.hstack([a[0] - a_prev, cp.diff(a)])
    constraints = [
        cp.abs(jumps) <= step,
        a <= joint.ddq_max,
        a >= joint.ddq_min,
        cp.abs(v[1:]) <= joint.dq_max,
        v[n] == 0.0,
        a[n - 1] == 0.0,
    ]
    constraints += position_cones(cp, x, v, a, n, dt, ((1.0, joint.q_max), (-1.0, -joint.q_min)))
    ends = []
    for objective in (cp.Minimize(a[0]), cp.Maximize(a[0])):
        problem = cp.Problem(objective, constraints)
        problem.solve(solver=cp.CLARABEL)
        if problem.status not in ("optimal", "optimal_inaccurate"):
            return None
        ends.append(float(a.value[0]))
    return ends[0], ends[1]


def position_cones(cp, x, v, a, n, dt, limits):
    """The cone constraints ``sign q(t) <= limit`` on every step, for ``(sign, limit)`` pairs."""
    cones = []
    for sign, limit in limits:
        # p(t) = c0 + c1 t + c2 t^2 >= 0 on [0, dt]: c0 = limit - sign x_k, c1 = -sign v_k,
        # c2 = -sign a_k / 2; p = sigma + t (dt - t) mu, sigma = [1 t] [[c0, y], [y, z]] [1 t]^T.
        mu = cp.Variable(n, nonneg=True)
        c0 = limit - sign * x[:n]
        c1 = -sign * v[:n]
        c2 = -0.5 * sign * a
        y = 0.5 * (c1 - mu * dt)
        z = c2 + mu
        cones.append(cp.SOC(c0 + z, cp.vstack([2.0 * y, c0 - z])))
    return cones


def settling_upper_bound(
    joint: JerkJoint, q: float, dq: float, a_prev: float, dt: float, horizon: int
) -> float | None:
    """The largest ``a_0`` toward ``q_max`` that comes to rest without reversing, or None.

    The continuation respects the jerk and acceleration limits, keeps ``0 <= v_k <= dq_max``
    (``k >= 1``) and ``q(t) <= q_max`` and ends at rest: ``v_N = 0`` and ``|a_{N-1}| <= s``.
    """
    import cvxpy as cp

    n = horizon
    a = cp.Variable(n)
    v = cp.hstack([dq, dq + dt * cp.cumsum(a)])
    x = cp.hstack([q, q + dt * cp.cumsum(v[:n]) + 0.5 * dt * dt * cp.cumsum(a)])
    step = joint.dddq_max * dt
    jumps = cp.hstack([a[0] - a_prev, cp.diff(a)])
    constraints = [
        cp.abs(jumps) <= step,
        a <= joint.ddq_max,
        a >= joint.ddq_min,
        v[1:] >= 0.0,
        v[1:] <= joint.dq_max,
        v[n] == 0.0,
        cp.abs(a[n - 1]) <= step,
        *position_cones(cp, x, v, a, n, dt, ((1.0, joint.q_max),)),
    ]
    problem = cp.Problem(cp.Maximize(a[0]), constraints)
    problem.solve(solver=cp.CLARABEL)
    if problem.status not in ("optimal", "optimal_inaccurate"):
        return None
    return float(a.value[0])


def closed_loop_violations(
    joint: JerkJoint, q: float, dq: float, a_prev: float, commands: list[float], dt: float
) -> dict[str, float]:
    """Worst violations of a command sequence: position (continuous time), velocity, acc, jerk."""
    worst = dict.fromkeys(("position", "velocity", "acceleration", "jerk"), 0.0)
    x, v, prev = q, dq, a_prev
    for a in commands:
        high = step_peak(x, v, a, dt)
        low = -step_peak(-x, -v, -a, dt)
        worst["position"] = max(worst["position"], high - joint.q_max, joint.q_min - low)
        x, v = x + v * dt + 0.5 * a * dt * dt, v + a * dt
        worst["velocity"] = max(worst["velocity"], abs(v) - joint.dq_max)
        worst["acceleration"] = max(worst["acceleration"], a - joint.ddq_max, joint.ddq_min - a)
        worst["jerk"] = max(worst["jerk"], abs(a - prev) / dt - joint.dddq_max)
        prev = a
    return worst


def random_jerk_states(rng: np.random.Generator, joint: JerkJoint, size: int) -> np.ndarray:
    """``(size, 3)`` states ``(q, dq, ddq_prev)`` in and around the limits."""
    span = joint.q_max - joint.q_min
    q = joint.q_min - 0.02 * span + 1.04 * span * rng.uniform(size=size)
    dq = 1.1 * joint.dq_max * rng.uniform(-1.0, 1.0, size=size)
    ddq = rng.uniform(1.1 * joint.ddq_min, 1.1 * joint.ddq_max, size=size)
    return np.stack([q, dq, ddq], axis=1)
