"""The viability kernel: eqs. (8)-(10) for continuous-time control and condition (11).

With acceleration limits ``ddq_min < 0 < ddq_max``, braking toward ``q_max`` uses
``|ddq_min|`` and braking toward ``q_min`` uses ``ddq_max``; with symmetric limits every
formula below is the paper's.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from core.limits import FloatArray, JointLimits, check_state, check_time_step, refuse_jerk_limits


def max_viable_velocity(q: npt.ArrayLike, limits: JointLimits) -> FloatArray:
    """Eq. (8): ``sqrt(2 |ddq_min| (q_max - q))``, the fastest approach that can still stop.

    Positions beyond ``q_max`` return 0 (the kernel is empty there; see :func:`is_viable`).
    """
    q = np.asarray(q, dtype=float)
    return np.sqrt(2.0 * -limits.ddq_min * np.maximum(limits.q_max - q, 0.0))


def min_viable_velocity(q: npt.ArrayLike, limits: JointLimits) -> FloatArray:
    """Eq. (9): ``-sqrt(2 ddq_max (q - q_min))``; positions below ``q_min`` return 0."""
    q = np.asarray(q, dtype=float)
    return -np.sqrt(2.0 * limits.ddq_max * np.maximum(q - limits.q_min, 0.0))


def is_viable(
    q: npt.ArrayLike,
    dq: npt.ArrayLike,
    limits: JointLimits,
    dt: float | None = None,
    *,
    tol: float = 0.0,
) -> npt.NDArray[np.bool_]:
    """Eq. (10): whether ``(q, dq)`` lies in ``Vc`` (equal to ``V`` under condition (11)).

    ``dt`` gives the predicate the shape of :func:`core.is_jerk_viable` and
    :func:`core.is_robust_viable` (``..., limits, dt``): it is checked
    (:class:`~core.exceptions.InvalidTimeStepError`) and does not change the answer, since
    ``Vc`` is continuous-time; it is ``V`` of that time step where
    :func:`satisfies_discretization_condition` holds. ``tol`` relaxes each of the
    inequalities by that amount (in rad or rad/s), for states that rounding put a few ulps
    outside. Broadcasts like :func:`core.acc_bounds`. ``Vc`` knows no jerk limit: limits with
    a finite ``dddq_max`` raise :class:`~core.exceptions.InvalidLimitsError`
    (:func:`core.limits.refuse_jerk_limits`; :func:`core.is_jerk_viable` honours it).
    """
    if dt is not None:
        check_time_step(dt)
    refuse_jerk_limits(limits, "eq. (10) (core.is_viable)", "core.is_jerk_viable")
    q, dq = check_state(q, dq, limits)
    in_box = (
        (q >= limits.q_min - tol) & (q <= limits.q_max + tol) & (np.abs(dq) <= limits.dq_max + tol)
    )
    can_stop = (dq <= max_viable_velocity(q, limits) + tol) & (
        dq >= min_viable_velocity(q, limits) - tol
    )
    return in_box & can_stop


def braking_drop(brake: npt.ArrayLike, accelerate: npt.ArrayLike, dt: float) -> FloatArray:
    """Worst-case overshoot behind a limit reached at rest, the left-hand sides of (11).

    The joint reaches its limit with zero velocity just after a step started while
    braking at ``brake``; it keeps braking for the rest of the step (``brake dt^2 / 2``,
    ending at speed ``brake dt`` away from the limit), then stops as fast as the opposite
    limit ``accelerate`` allows with one acceleration per step. With
    ``n = floor(brake / accelerate)`` full steps and a remainder, the stop covers
    ``dt^2 / 2 (brake (1 + 2 n) - accelerate n (n + 1))``. Symmetric limits give
    ``n = 1`` and the paper's total ``ddq_max dt^2``.
    """
    brake = np.asarray(brake, dtype=float)
    accelerate = np.asarray(accelerate, dtype=float)
    n = np.floor(brake / accelerate)
    stop = 0.5 * dt * dt * (brake * (1.0 + 2.0 * n) - accelerate * n * (n + 1.0))
    return 0.5 * brake * dt * dt + stop


def satisfies_discretization_condition(limits: JointLimits, dt: float) -> npt.NDArray[np.bool_]:
    """Condition (11), per joint: ``q_max - q_min >= dt^2 ddq_max`` and ``dq_max >= dt ddq_max``.

    Under (11) the discrete-time kernel ``V`` equals ``Vc`` and Algorithm 3 solves (4)
    exactly. Asymmetric limits check both directions with :func:`braking_drop`.
    """
    dt = check_time_step(dt)
    up, down = -limits.ddq_min, limits.ddq_max
    span = limits.q_max - limits.q_min
    velocity_ok = limits.dq_max >= dt * np.maximum(up, down)
    position_ok = (span >= braking_drop(up, down, dt)) & (span >= braking_drop(down, up, dt))
    return velocity_ok & position_ok


def limits_satisfying_discretization_condition(limits: JointLimits, dt: float) -> JointLimits:
    """The paper's remedy for (11): the largest acceleration limits that satisfy it.

    Joints that satisfy (11) keep their limits; the others have both acceleration limits
    scaled by the largest common factor that satisfies (11). For symmetric limits this is
    ``ddq_max' = min(ddq_max, dq_max / dt, (q_max - q_min) / dt^2)``. Both sides of (11)
    are homogeneous of degree one in ``(ddq_min, ddq_max)``, so the factor is a ratio.
    """
    dt = check_time_step(dt)
    up, down = -limits.ddq_min, limits.ddq_max
    span = limits.q_max - limits.q_min
    drop = np.maximum(braking_drop(up, down, dt), braking_drop(down, up, dt))
    scale = np.minimum.reduce(
        [np.ones_like(span), limits.dq_max / (dt * np.maximum(up, down)), span / drop]
    )
    # The quotients are rounded to nearest; step down by ulps until (11) holds in floats.
    while True:
        scaled = limits.with_acc_limits(scale * limits.ddq_max, scale * limits.ddq_min)
        failing = ~satisfies_discretization_condition(scaled, dt)
        if not failing.any():
            return scaled
        scale = np.where(failing, np.nextafter(scale, 0.0), scale)
