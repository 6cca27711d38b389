"""The robust viability kernel, when it is empty, and the robust analogue of condition (11).

Against an acceleration error ``|e| <= E``, a joint moving toward ``q_max`` can only rely on
the braking ``beta_up = |ddq_min| - E`` (the worst error pushes toward the limit), and one
moving toward ``q_min`` on ``beta_down = ddq_max - E``. The robust kernel is therefore
``Vc`` of eq. (10) with eqs. (8)-(9) evaluated with these brakings:

    K_E = {(q, dq) in F : -sqrt(2 beta_down (q - q_min)) <= dq <= sqrt(2 beta_up (q_max - q))}.

The robust bounds of :mod:`core.robust` keep the true state in ``K_E`` for every state in
the estimation box ``[q_hat -+ eq] x [dq_hat -+ edq]``. They are empty everywhere, or void,
for the parameters :func:`empty_kernel_reasons` lists.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .exceptions import EmptyRobustKernelError
from .limits import FloatArray, JointLimits, check_time_step
from .robust_model import ErrorBounds
from .viability import satisfies_discretization_condition


def robust_braking(limits: JointLimits, errors: ErrorBounds) -> tuple[FloatArray, FloatArray]:
    """``(beta_up, beta_down) = (|ddq_min| - E, ddq_max - E)``: braking left against ``E``."""
    acc_error = errors.per_joint(limits.n_joints)[0]
    return -limits.ddq_min - acc_error, limits.ddq_max - acc_error


def box_fit_width(limits: JointLimits, errors: ErrorBounds) -> FloatArray:
    """Largest velocity extent of a box of position extent ``2 eq`` inside ``K_E``.

    A box with corners ``(q_c -+ eq, v_c -+ edq)`` lies in ``K_E`` iff its upper corner
    satisfies (8) and its lower corner (9) (``K_E`` is an intersection of a down-set and an
    up-set of the plane). With ``u = q_max - q_c - eq`` and ``S = q_max - q_min - 2 eq``,
    the velocity extent available is the concave function

        f(u) = min(dq_max, sqrt(2 beta_up u)) + min(dq_max, sqrt(2 beta_down (S - u))),

    whose maximum over ``[0, S]`` is at the stationary point ``u* = S beta_up / (beta_up +
    beta_down)`` of the uncapped sum, at a kink where one term reaches ``dq_max``, or at an
    end. Returns that maximum, or ``-inf`` where ``S < 0``. The box fits iff it is
    ``>= 2 edq``. Assumes ``beta_up, beta_down > 0``.
    """
    _, eq, _ = errors.per_joint(limits.n_joints)
    up, down = robust_braking(limits, errors)
    cap = limits.dq_max
    s = limits.q_max - limits.q_min - 2.0 * eq
    candidates = np.stack(
        [
            np.zeros_like(s),
            s,
            s * up / (up + down),
            cap * cap / (2.0 * up),
            s - cap * cap / (2.0 * down),
        ]
    )
    u = np.clip(candidates, 0.0, np.maximum(s, 0.0))
    width = np.minimum(cap, np.sqrt(2.0 * up * u)) + np.minimum(
        cap, np.sqrt(2.0 * down * np.maximum(s - u, 0.0))
    )
    return np.where(s >= 0.0, width.max(axis=0), -np.inf)


def empty_kernel_reasons(
    limits: JointLimits, dt: float, errors: ErrorBounds
) -> dict[str, npt.NDArray[np.bool_]]:
    """Per joint, the parameter conditions under which no measured state has a robust interval.

    Keys are the reasons, values boolean masks over the joints:

    * ``E >= |ddq_min|`` or ``E >= ddq_max``: the worst error cancels full braking toward a
      limit, ``K_E`` has no moving state and a joint at rest cannot be held (``a + E <= 0``
      and ``a - E >= 0`` have no common solution for ``E > 0``).
    * the estimation box does not fit in ``K_E`` (:func:`box_fit_width` ``< 2 edq``): every
      measured state is consistent with a true state outside ``K_E``.
    * ``dq_max < edq + E dt``: the velocity bounds (23) at the two worst corners,
      ``(dq_max - dq_hat - edq) / dt - E`` and ``(-dq_max - dq_hat + edq) / dt + E``, cross
      for every state.
    * ``q_max - q_min < 2 eq + 2 edq dt + E dt^2``: likewise the position bounds (20) at
      ``t = dt`` (the two worst trajectories are this far apart at the end of the step).
    """
    dt = check_time_step(dt)
    acc_error, eq, edq = errors.per_joint(limits.n_joints)
    up, down = -limits.ddq_min, limits.ddq_max
    span = limits.q_max - limits.q_min
    braking_cancelled = (acc_error >= up) | (acc_error >= down)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        width = box_fit_width(limits, errors)
    return {
        "the acceleration error E is at least the braking capability |ddq_min| or ddq_max": (
            braking_cancelled
        ),
        "the estimation box (2 eq x 2 edq) does not fit in the robust kernel": (
            ~braking_cancelled & ~(width >= 2.0 * edq)
        ),
        "the velocity limit is below edq + E dt": limits.dq_max < edq + acc_error * dt,
        "the position range is below 2 eq + 2 edq dt + E dt^2": (
            span < 2.0 * eq + 2.0 * edq * dt + acc_error * dt * dt
        ),
    }


def check_robust_kernel(limits: JointLimits, dt: float, errors: ErrorBounds) -> None:
    """Raise :class:`EmptyRobustKernelError` naming the first joint and reason of
    :func:`empty_kernel_reasons`."""
    acc_error, eq, edq = errors.per_joint(limits.n_joints)
    for reason, mask in empty_kernel_reasons(limits, dt, errors).items():
        bad = np.flatnonzero(mask)
        if bad.size:
            j = bad[0]
            raise EmptyRobustKernelError(
                f"joint {j}: the robust kernel is empty: {reason} (E={acc_error[j]}, "
                f"eq={eq[j]}, edq={edq[j]}, q_min={limits.q_min[j]}, q_max={limits.q_max[j]}, "
                f"dq_max={limits.dq_max[j]}, ddq_min={limits.ddq_min[j]}, "
                f"ddq_max={limits.ddq_max[j]}, dt={dt})",
                joint=j,
                reason=reason,
                ddq=acc_error[j],
                q=eq[j],
                dq=edq[j],
            )


def _braking_scenario_ok(
    brake: FloatArray,
    other_brake: FloatArray,
    dq_max: FloatArray,
    span: FloatArray,
    acc_error: FloatArray,
    eq: FloatArray,
    edq: FloatArray,
    dt: float,
) -> npt.NDArray[np.bool_]:
    """The paper's worst case behind (11), toward one limit, with the errors (see below)."""
    speed_up = brake + acc_error
    forced = 2.0 * edq + 2.0 * np.sqrt(speed_up * eq)
    speed = forced + speed_up * dt + 2.0 * edq
    travel = 4.0 * eq + forced * dt + 0.5 * speed_up * dt * dt
    stop = speed * speed / (2.0 * (other_brake - acc_error))
    return (dq_max >= speed) & (span >= travel + stop)


def satisfies_robust_discretization_condition(
    limits: JointLimits, dt: float, errors: ErrorBounds
) -> npt.NDArray[np.bool_]:
    """The robust analogue of condition (11), per joint.

    The paper's worst case: the joint reaches ``(q_max, 0)`` while braking, keeps braking
    for the rest of the step, then must be stopped by the opposite braking. With errors
    the robust bounds see the joint at the corner of its estimation box nearest to the
    limit, up to ``2 eq`` and ``2 edq`` beyond the true state, so:

    1. full braking (speed-up ``alpha = |ddq_min| + E`` away from ``q_max``) can be forced
       while the true position is within ``2 eq`` of ``q_max`` and its velocity within
       ``2 edq`` of rest: the joint leaves that zone at speed at most
       ``s = 2 edq + 2 sqrt(alpha eq)``;
    2. it keeps braking one more step: speed ``s + alpha dt``, distance ``s dt + alpha dt^2/2``;
    3. the lower bound sees the corner ``2 eq`` further and ``2 edq`` faster, which must lie
       in ``K_E`` (eq. (9) with ``beta_down = ddq_max - E``) and within the velocity limit:

           dq_max >= w = s + alpha dt + 2 edq,
           q_max - q_min >= 4 eq + s dt + alpha dt^2 / 2 + w^2 / (2 beta_down),

    and the mirror toward ``q_min``. The nominal (11) (:func:`satisfies_discretization_condition`)
    is required as well, so that with all errors zero this is exactly (11). Joints whose
    robust kernel is empty (:func:`empty_kernel_reasons`) do not satisfy it.
    """
    dt = check_time_step(dt)
    acc_error, eq, edq = errors.per_joint(limits.n_joints)
    empty = np.logical_or.reduce(list(empty_kernel_reasons(limits, dt, errors).values()))
    span = limits.q_max - limits.q_min
    up, down = -limits.ddq_min, limits.ddq_max
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        toward_max = _braking_scenario_ok(up, down, limits.dq_max, span, acc_error, eq, edq, dt)
        toward_min = _braking_scenario_ok(down, up, limits.dq_max, span, acc_error, eq, edq, dt)
    nominal = satisfies_discretization_condition(limits, dt)
    return nominal & toward_max & toward_min & ~empty
