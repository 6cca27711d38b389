"""klimits' own plant, re-implemented from its documented model: the acceleration
interpolated linearly within a step.

klimits (Kiemel and Kroger, ICRA 2021; its ``calculate_end_position`` and
``calculate_end_velocity``) models a step of length ``dt`` from the acceleration ``a_0``
reached at the start to the command ``a_1`` reached at its end, with the jerk
``j = (a_1 - a_0) / dt`` constant in between:

    a(t) = a_0 + j t,
    v(t) = v_0 + a_0 t + j t^2 / 2,
    q(t) = q_0 + v_0 t + a_0 t^2 / 2 + j t^3 / 6,    t in [0, dt].

The robot of :mod:`controllers.simulation` instead holds ``a_1`` over the step; on this plant
the same controller sees the states klimits' range is computed for. Violations are measured
in continuous time like the held plant's: the position at the ends of a step and where
``v(t) = 0`` inside it, the velocity at the ends and where ``a(t) = 0`` inside it, the
acceleration at the samples (it is linear in between) and the jerk ``|a_1 - a_0| / dt``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from core import JointLimits

from ..scenarios.metrics import PlantMetrics
from ..simulation import ControlStep, acceleration_violation
from .metrics import JERK_COUNT_TOLERANCE, jerk_violation


def integrate_linear(q, dq, a_0, a_1, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The state at the end of a step whose acceleration moves linearly from ``a_0`` to
    ``a_1`` (module docstring, ``t = dt``)."""
    q, dq, a_0, a_1 = (np.asarray(x, dtype=float) for x in (q, dq, a_0, a_1))
    return q + dt * dq + (dt * dt / 6.0) * (2.0 * a_0 + a_1), dq + (0.5 * dt) * (a_0 + a_1)


def _interior(t, dt: float) -> np.ndarray:
    return np.isfinite(t) & (t > 0.0) & (t < dt)


def position_extrema(q, dq, a_0, a_1, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The lowest and highest position of each step, ``(low, high)``: the ends and the
    interior roots of ``v(t) = v_0 + a_0 t + j t^2 / 2``."""
    q, dq, a_0, a_1 = (np.asarray(x, dtype=float) for x in (q, dq, a_0, a_1))
    jerk = (a_1 - a_0) / dt
    end, _ = integrate_linear(q, dq, a_0, a_1, dt)
    candidates = [q, end]
    with np.errstate(divide="ignore", invalid="ignore"):
        half = 0.5 * jerk
        root = np.sqrt(a_0 * a_0 - 4.0 * half * dq)
        quadratic = np.abs(half) > 0.0
        roots = (
            np.where(quadratic, (-a_0 + root) / (2.0 * half), -dq / a_0),
            np.where(quadratic, (-a_0 - root) / (2.0 * half), np.nan),
        )
    for t in roots:
        inside = _interior(t, dt)
        t = np.where(inside, t, 0.0)
        at = q + t * dq + t * t * (0.5 * a_0 + t * jerk / 6.0)
        candidates.append(np.where(inside, at, q))
    return np.minimum.reduce(candidates), np.maximum.reduce(candidates)


def velocity_extrema(dq, a_0, a_1, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The lowest and highest velocity of each step, ``(low, high)``: the ends and the
    interior root of ``a(t) = 0``."""
    dq, a_0, a_1 = (np.asarray(x, dtype=float) for x in (dq, a_0, a_1))
    jerk = (a_1 - a_0) / dt
    end = dq + 0.5 * dt * (a_0 + a_1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -a_0 / jerk
    inside = _interior(t, dt)
    t = np.where(inside, t, 0.0)
    apex = np.where(inside, dq + a_0 * t + 0.5 * jerk * t * t, dq)
    return np.minimum.reduce([dq, end, apex]), np.maximum.reduce([dq, end, apex])


@dataclass(frozen=True)
class LinearPlantRun:
    """One run on the linear-interpolation plant: states at the ``N + 1`` samples, the
    commands ``(N, n)`` (the acceleration reached at each step's end), the acceleration
    before the run and the reference of each step."""

    dt: float
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    ddq0: np.ndarray
    references: np.ndarray


def simulate_linear(
    controller: Callable[[np.ndarray, np.ndarray], ControlStep],
    q0,
    dq0,
    ddq0,
    references,
    dt: float,
) -> LinearPlantRun:
    """Run ``controller`` for one step per reference on the linear-interpolation plant from
    ``(q0, dq0)`` with ``ddq0`` reached before the first step."""
    q, dq, a = (np.array(x, dtype=float) for x in (q0, dq0, ddq0))
    n_steps = len(references)
    qs, dqs = np.empty((n_steps + 1, q.size)), np.empty((n_steps + 1, q.size))
    ddqs = np.empty((n_steps, q.size))
    qs[0], dqs[0] = q, dq
    for k in range(n_steps):
        command = np.asarray(controller(q, dq).ddq, dtype=float)
        q, dq = integrate_linear(q, dq, a, command, dt)
        a = ddqs[k] = command
        qs[k + 1], dqs[k + 1] = q, dq
    return LinearPlantRun(dt, qs, dqs, ddqs, np.array(ddq0, dtype=float), np.asarray(references))


def linear_plant_metrics(runs: Sequence[LinearPlantRun], limits: JointLimits) -> PlantMetrics:
    """The violations and tracking of ``runs`` pooled (worst values, counts summed)."""
    if not runs:
        raise ValueError("linear_plant_metrics needs at least one run")
    pos, vel, acc, jerk, err = [], [], [], [], []
    for run in runs:
        before = np.vstack([run.ddq0[None], run.ddq[:-1]])
        low, high = position_extrema(run.q[:-1], run.dq[:-1], before, run.ddq, run.dt)
        pos.append(np.maximum.reduce([np.zeros_like(low), high - limits.q_max, limits.q_min - low]))
        v_low, v_high = velocity_extrema(run.dq[:-1], before, run.ddq, run.dt)
        vel.append(np.maximum(np.maximum(v_high, -v_low) - limits.dq_max, 0.0))
        acc.append(acceleration_violation(run.ddq, limits))
        jerk.append(jerk_violation(run.ddq, run.ddq0, run.dt, limits))
        err.append(run.q[1:] - np.clip(run.references, limits.q_min, limits.q_max))
    pooled = [np.vstack(values) for values in (pos, vel, acc, jerk, err)]
    return PlantMetrics(
        plant="linear acceleration within a step (klimits' model)",
        max_position_violation=float(pooled[0].max()),
        max_velocity_violation=float(pooled[1].max()),
        max_acceleration_violation=float(pooled[2].max()),
        max_jerk_violation=float(pooled[3].max()),
        steps_over_jerk_limit=int(np.count_nonzero(pooled[3] > JERK_COUNT_TOLERANCE)),
        tracking_error_rms=float(np.sqrt(np.mean(pooled[4] * pooled[4]))),
    )
