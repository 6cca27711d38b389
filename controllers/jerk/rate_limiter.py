"""A rate limiter in the style of libfranka's ``limitRate``, written from its description.

libfranka can pass each commanded signal through a rate limiter before sending it (off by
default). Its documented order, for an acceleration command ``a_d`` after the previous
command ``a_prev`` at velocity ``dq`` (per joint, time step ``dt``):

1. jerk: ``a = a_prev + clip(a_d - a_prev, -J dt, J dt)``;
2. acceleration: ``a`` clipped to ``[a_lo, a_hi]``, acceleration limits that shrink linearly
   with the velocity margin, ``a_hi = min((J / ddq_max) (dq_max - dq), ddq_max)`` and
   ``a_lo = max((J / |ddq_min|) (-dq_max - dq), ddq_min)``, so that the velocity can reach its
   limit without a jerk beyond ``J``;
3. velocity: the velocity at the end of the step, ``dq + a dt``, clamped to
   ``[-dq_max, dq_max]``.

There is no position term: nothing keeps the joint inside ``[q_min, q_max]``.

Properties, from a state with ``|dq| <= dq_max`` and ``a_prev`` inside ``[a_lo, a_hi]`` of
the previous step: the acceleration limit holds by step 2, the velocity limit by step 3;
the jerk limit holds because the velocity-dependent limits move by at most
``(J / ddq_max) |a| dt <= J dt`` per step, and step 3 changes nothing when
``J dt <= ddq_max`` (``dq + a_hi dt <= dq_max``), which holds for the Panda (``J dt /
ddq_max = 0.5``).
"""

from __future__ import annotations

import numpy as np

from core import JointLimits

from .window import jerk_limit


def velocity_margin_limits(dq, limits: JointLimits) -> tuple[np.ndarray, np.ndarray]:
    """Step 2's acceleration limits ``(a_lo, a_hi)`` at velocity ``dq`` (module docstring)."""
    dq = np.asarray(dq, dtype=float)
    jerk = jerk_limit(limits)
    a_hi = np.minimum(jerk / limits.ddq_max * (limits.dq_max - dq), limits.ddq_max)
    a_lo = np.maximum(jerk / -limits.ddq_min * (-limits.dq_max - dq), limits.ddq_min)
    return a_lo, a_hi


def limit_rate(desired, dq, ddq_prev, limits: JointLimits, dt: float) -> np.ndarray:
    """The rate-limited acceleration: jerk, acceleration, velocity (module docstring)."""
    desired, dq, ddq_prev = (np.asarray(x, dtype=float) for x in (desired, dq, ddq_prev))
    step = jerk_limit(limits) * dt
    a = ddq_prev + np.clip(desired - ddq_prev, -step, step)
    a_lo, a_hi = velocity_margin_limits(dq, limits)
    a = np.minimum(np.maximum(a, a_lo), a_hi)
    end = dq + a * dt
    clamped = np.clip(end, -limits.dq_max, limits.dq_max)
    return np.where(end == clamped, a, (clamped - dq) / dt)


def passed_unchanged(dq, ddq_prev, limits: JointLimits, dt: float):
    """The interval of commands the rate limiter passes unchanged, ``(lb, ub)``: the jerk
    window intersected with step 2's limits and the velocity clamp's ``[(-dq_max - dq) / dt,
    (dq_max - dq) / dt]``; ``lb > ub`` where it changes every command."""
    dq, ddq_prev = np.asarray(dq, dtype=float), np.asarray(ddq_prev, dtype=float)
    step = jerk_limit(limits) * dt
    a_lo, a_hi = velocity_margin_limits(dq, limits)
    lb = np.maximum.reduce([ddq_prev - step, a_lo, (-limits.dq_max - dq) / dt])
    ub = np.minimum.reduce([ddq_prev + step, a_hi, (limits.dq_max - dq) / dt])
    return lb, ub
