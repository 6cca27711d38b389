"""The set the robust guarantee holds on: the robust kernel ``K_E`` cut by the reachable set.

The robust bounds (:mod:`core.robust.bounds`) look at every true state consistent with the
measurement, the whole estimation box ``[q_hat -+ eq] x [dq_hat -+ edq]``. ``K_E``
(:mod:`core.robust.viability`) alone does not exclude a conflict: a joint just inside
``q_min`` that moves away from it fast is in ``K_E``, but its box reaches below ``q_min``,
where the lower bound (19)-(20) asks for an unbounded acceleration, while the upper one
binds on the velocity limit (23).

No safe trajectory gets there. While a joint inside its limits moves away from ``q_min``
(``dq > 0``) with an applied acceleration of at most ``alpha_up = ddq_max + E`` (the
command's limit plus the error), ``dq^2 - 2 alpha_up (q - q_min)`` does not increase (its
derivative is ``2 dq (ddq - alpha_up) <= 0``) and it is ``<= 0`` when the joint starts
moving away (``dq = 0``), so ``dq <= sqrt(2 alpha_up (q - q_min))``; toward ``q_max``
likewise with ``alpha_down = |ddq_min| + E``. The robust invariant set is

    H_E = K_E  ∩  {-sqrt(2 alpha_down (q_max - q)) <= dq <= sqrt(2 alpha_up (q - q_min))}:

the states of ``K_E`` that a trajectory within the limits, started at rest (or anywhere in
``H_E``), can reach with accelerations in ``[ddq_min - E, ddq_max + E]``. It is invariant:
a step without a conflict keeps the true state in ``K_E`` (Theorem 2 of the robust
bounds' documentation) and in the second set (the argument above holds at every instant).
That no state of ``H_E`` meets a conflict under the robust condition is searched, not
proved (docs/robust_bounds.md, Section 7).
A measured state is consistent with the guarantee's premise iff its estimation box meets
``H_E`` (:func:`in_robust_invariant_set`); elsewhere the bounds give no guarantee.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from core.limits import FloatArray, JointLimits, check_state
from core.robust.errors import ErrorBounds
from core.robust.viability import robust_braking


def reach_accelerations(limits: JointLimits, errors: ErrorBounds) -> tuple[FloatArray, FloatArray]:
    """``(alpha_up, alpha_down) = (ddq_max + E, |ddq_min| + E)``: the largest applied
    accelerations away from ``q_min`` and away from ``q_max``."""
    acc_error = errors.per_joint(limits.n_joints)[0]
    return limits.ddq_max + acc_error, -limits.ddq_min + acc_error


def _at_least(
    speed: FloatArray,
    cap: FloatArray,
    toward: FloatArray,
    away: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """Positions ``[start, end]`` of ``[lo, hi]`` where the envelope
    ``min(cap, sqrt(2 toward (hi - q)), sqrt(2 away (q - lo)))`` is at least ``speed``
    (an interval: the envelope is concave). ``start > end`` where there is none."""
    need = np.maximum(speed, 0.0) ** 2
    start = np.where(speed > cap, np.inf, lo + need / (2.0 * away))
    end = np.where(speed > cap, -np.inf, hi - need / (2.0 * toward))
    return start, end


def in_robust_invariant_set(
    q_hat: npt.ArrayLike,
    dq_hat: npt.ArrayLike,
    limits: JointLimits,
    errors: ErrorBounds,
) -> npt.NDArray[np.bool_]:
    """Whether the estimation box of ``(q_hat, dq_hat)`` meets ``H_E`` (module docstring).

    ``False`` flags a measurement that no true state of ``H_E`` explains: the premise of the
    robust guarantee fails, and the robust interval may be a conflict. Exact: the upper
    envelope of ``H_E`` over ``q`` is ``U(q) = min(dq_max, sqrt(2 beta_up (q_max - q)),
    sqrt(2 alpha_up (q - q_min)))``, the lower one the mirror, both concave, so the box meets
    ``H_E`` iff the positions where ``U >= dq_hat - edq``, those where the lower envelope is
    at most ``dq_hat + edq`` and ``[q_hat -+ eq]`` intersect. Broadcasts like
    :func:`core.acc_bounds`; requires a non-empty robust kernel (``E`` below the brakings).
    """
    q, dq = check_state(q_hat, dq_hat, limits)
    _, eq, edq = errors.per_joint(limits.n_joints)
    beta_up, beta_down = robust_braking(limits, errors)
    alpha_up, alpha_down = reach_accelerations(limits, errors)
    lo, hi, cap = limits.q_min, limits.q_max, limits.dq_max
    up_start, up_end = _at_least(dq - edq, cap, beta_up, alpha_up, lo, hi)
    down_start, down_end = _at_least(-(dq + edq), cap, alpha_down, beta_down, lo, hi)
    start = np.maximum.reduce([up_start, down_start, q - eq, np.broadcast_to(lo, q.shape)])
    end = np.minimum.reduce([up_end, down_end, q + eq, np.broadcast_to(hi, q.shape)])
    return np.asarray(start <= end)
