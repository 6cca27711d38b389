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

:func:`limit_rate_velocity` is libfranka's ``franka::limitRate`` for joint velocities
(``rate_limiting.h``; the control loop applies it to a joint velocity command when
``limit_rate`` is set, ``ControlLoop<JointVelocities>::convertMotion``), re-implemented from
its documented algorithm, not from its code:

* the commanded velocity ``v_c`` is differentiated against the last commanded velocity
  ``v_last`` and acceleration ``a_last``, ``a_d = (v_c - v_last) / dt``;
* step 1 above (the jerk);
* step 2 above with the velocity limits ``[lower, upper]`` in place of ``[-dq_max,
  dq_max]``: libfranka passes the position-dependent limits at the last commanded position
  ``q_d`` (``getUpperJointVelocityLimits`` / ``getLowerJointVelocityLimits``, from
  ``JointVelocityLimitsConfig``; here :class:`core.VelocityEnvelope`). It clips to
  ``a_hi`` first and then to ``a_lo``: where the last velocity lies above ``upper`` (the
  limit fell as the position moved), ``a_hi < a_lo`` and ``a_lo`` wins, a command that may
  leave the jerk window;
* the velocity sent is ``v_last + a dt``: no clamp (step 3), and no position term but the
  one the position-dependent velocity limits carry.
"""

from __future__ import annotations

import numpy as np

from core import JointLimits

from .window import jerk_limit


def velocity_margin_limits(
    dq, limits: JointLimits, lower=None, upper=None
) -> tuple[np.ndarray, np.ndarray]:
    """Step 2's acceleration limits ``(a_lo, a_hi)`` at velocity ``dq`` (module docstring),
    for the velocity limits ``[lower, upper]`` (default ``[-dq_max, dq_max]``)."""
    dq = np.asarray(dq, dtype=float)
    upper = limits.dq_max if upper is None else np.asarray(upper, dtype=float)
    lower = -limits.dq_max if lower is None else np.asarray(lower, dtype=float)
    jerk = jerk_limit(limits)
    a_hi = np.minimum(jerk / limits.ddq_max * (upper - dq), limits.ddq_max)
    a_lo = np.maximum(jerk / -limits.ddq_min * (lower - dq), limits.ddq_min)
    return a_lo, a_hi


def _jerk_step(desired, ddq_prev, limits: JointLimits, dt: float) -> np.ndarray:
    """Step 1 (module docstring): ``desired`` moved into the jerk window of ``ddq_prev``."""
    step = jerk_limit(limits) * dt
    return ddq_prev + np.clip(desired - ddq_prev, -step, step)


def limit_rate(desired, dq, ddq_prev, limits: JointLimits, dt: float) -> np.ndarray:
    """The rate-limited acceleration: jerk, acceleration, velocity (module docstring)."""
    desired, dq, ddq_prev = (np.asarray(x, dtype=float) for x in (desired, dq, ddq_prev))
    a = _jerk_step(desired, ddq_prev, limits, dt)
    a_lo, a_hi = velocity_margin_limits(dq, limits)
    a = np.minimum(np.maximum(a, a_lo), a_hi)
    end = dq + a * dt
    clamped = np.clip(end, -limits.dq_max, limits.dq_max)
    return np.where(end == clamped, a, (clamped - dq) / dt)


def limit_rate_velocity(
    commanded, last_velocity, last_acceleration, lower, upper, limits: JointLimits, dt: float
) -> np.ndarray:
    """libfranka's ``limitRate`` for joint velocities (module docstring): the velocity sent
    instead of ``commanded``, after ``last_velocity`` and ``last_acceleration``, within the
    velocity limits ``[lower, upper]`` (at the last commanded position) and the acceleration
    and jerk limits of ``limits``."""
    commanded, last_velocity, last_acceleration = (
        np.asarray(x, dtype=float) for x in (commanded, last_velocity, last_acceleration)
    )
    a = _jerk_step((commanded - last_velocity) / dt, last_acceleration, limits, dt)
    a_lo, a_hi = velocity_margin_limits(last_velocity, limits, lower, upper)
    # libfranka's order: the upper limit first, so that the lower one wins where they cross
    # (a last velocity above ``upper``: ``a_hi`` below ``a_lo``)
    return last_velocity + np.maximum(np.minimum(a, a_hi), a_lo) * dt


def _passed_by_steps_1_2(dq, ddq_prev, limits: JointLimits, dt: float, lower=None, upper=None):
    """The commands steps 1 and 2 leave unchanged, ``(lb, ub)``, for the velocity limits
    ``[lower, upper]``."""
    dq, ddq_prev = np.asarray(dq, dtype=float), np.asarray(ddq_prev, dtype=float)
    step = jerk_limit(limits) * dt
    a_lo, a_hi = velocity_margin_limits(dq, limits, lower, upper)
    return np.maximum(ddq_prev - step, a_lo), np.minimum(ddq_prev + step, a_hi)


def passed_unchanged(dq, ddq_prev, limits: JointLimits, dt: float):
    """The interval of commands the rate limiter passes unchanged, ``(lb, ub)``: the jerk
    window intersected with step 2's limits and the velocity clamp's ``[(-dq_max - dq) / dt,
    (dq_max - dq) / dt]``; ``lb > ub`` where it changes every command."""
    dq = np.asarray(dq, dtype=float)
    lb, ub = _passed_by_steps_1_2(dq, ddq_prev, limits, dt)
    return np.maximum(lb, (-limits.dq_max - dq) / dt), np.minimum(ub, (limits.dq_max - dq) / dt)


def passed_unchanged_velocity(dq, ddq_prev, lower, upper, limits: JointLimits, dt: float):
    """The accelerations ``(v_c - dq) / dt`` that :func:`limit_rate_velocity` passes
    unchanged at ``dq`` after ``ddq_prev``, ``(lb, ub)`` (steps 1 and 2 with ``[lower,
    upper]``); ``lb > ub`` where it changes every command."""
    return _passed_by_steps_1_2(dq, ddq_prev, limits, dt, lower, upper)
