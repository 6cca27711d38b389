"""The robust viability kernel, when it is empty, and the robust analogue of condition (11).

Against an acceleration error ``|e| <= E``, a joint moving toward ``q_max`` can only rely on
the braking ``beta_up = |ddq_min| - E`` (the worst error pushes toward the limit), and one
moving toward ``q_min`` on ``beta_down = ddq_max - E``. The robust kernel is therefore
``Vc`` of eq. (10) with eqs. (8)-(9) evaluated with these brakings:

    K_E = {(q, dq) in F : -sqrt(2 beta_down (q - q_min)) <= dq <= sqrt(2 beta_up (q_max - q))}.

The robust bounds of :mod:`core.robust.bounds` keep the true state in ``K_E`` for every state in
the estimation box ``[q_hat -+ eq] x [dq_hat -+ edq]``. They are empty at every state
exactly for the parameters :func:`empty_kernel_reasons` lists.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from core.exceptions import EmptyRobustKernelError
from core.limits import FloatArray, JointLimits, check_time_step
from core.nominal.viability import satisfies_discretization_condition
from core.robust.errors import ErrorBounds


def robust_braking(limits: JointLimits, errors: ErrorBounds) -> tuple[FloatArray, FloatArray]:
    """``(beta_up, beta_down) = (|ddq_min| - E, ddq_max - E)``: braking left against ``E``."""
    acc_error = errors.per_joint(limits.n_joints)[0]
    return -limits.ddq_min - acc_error, limits.ddq_max - acc_error


def next_state_extents(
    limits: JointLimits, dt: float, errors: ErrorBounds
) -> tuple[FloatArray, FloatArray]:
    """``(P, W) = (2 eq + 2 edq dt + E dt^2, 2 edq + 2 E dt)``: how far apart the two worst
    trajectories of one step end, in position and in velocity, whatever the command.

    The upper side's worst trajectory starts at the corner ``(q_hat + eq, dq_hat + edq)``
    with the acceleration ``a + E``, the lower side's at ``(q_hat - eq, dq_hat - edq)`` with
    ``a - E`` (the same command ``a``); their difference does not depend on the state or on
    ``a``.
    """
    acc_error, eq, edq = errors.per_joint(limits.n_joints)
    return 2.0 * eq + 2.0 * edq * dt + acc_error * dt * dt, 2.0 * edq + 2.0 * acc_error * dt


def widest_box(
    limits: JointLimits, errors: ErrorBounds, extent: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The box of position extent ``extent`` with the largest velocity extent inside ``K_E``
    (and ``|dq| <= dq_max``): ``(u, f(u))``, ``u`` its distance to ``q_max``.

    A box ``[Q-, Q+] x [V-, V+]`` lies in ``K_E`` iff its upper corner satisfies (8) and its
    lower corner (9) (``K_E`` is an intersection of a down-set and an up-set of the plane).
    With ``u = q_max - Q+`` and ``S = q_max - q_min - extent``, the velocity extent available
    is the concave function

        f(u) = min(dq_max, sqrt(2 beta_up u)) + min(dq_max, sqrt(2 beta_down (S - u))),

    whose maximum over ``[0, S]`` is at the stationary point ``u* = S beta_up / (beta_up +
    beta_down)`` of the uncapped sum, at a kink where one term reaches ``dq_max``, or at an
    end. ``f = -inf`` where ``S < 0``. Assumes ``beta_up, beta_down > 0``.
    """
    up, down = robust_braking(limits, errors)
    cap = limits.dq_max
    s = limits.q_max - limits.q_min - extent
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
    best = np.argmax(width, axis=0)
    picked = np.take_along_axis(u, best[None], axis=0)[0]
    return picked, np.where(s >= 0.0, width.max(axis=0), -np.inf)


def empty_kernel_reasons(
    limits: JointLimits, dt: float, errors: ErrorBounds
) -> dict[str, npt.NDArray[np.bool_]]:
    """Per joint, the parameter conditions under which no measured state has a robust interval.

    Keys are the reasons, values boolean masks over the joints; a joint is in some mask iff
    the robust interval is empty at every measured state (exact, docs/robust_bounds.md,
    Section 6):

    * ``E >= |ddq_min|`` or ``E >= ddq_max``: the worst error cancels full braking toward a
      limit, ``K_E`` has no moving state and a joint at rest cannot be held (``a + E <= 0``
      and ``a - E >= 0`` have no common solution for ``E > 0``).
    * otherwise, no box of the next states fits: the two worst trajectories end the step
      ``P`` apart in position and ``W`` in velocity (:func:`next_state_extents`); the upper
      one must end in ``K_E`` below ``q_max`` and ``dq_max`` (Algorithms 1-2, eq. (23)), the
      lower one likewise at the other limits, so a robust interval needs a ``P x W`` box in
      ``K_E`` (:func:`widest_box`), and a fitting box gives one (:func:`robust_witness`).
      Two special cases are named for the message: ``dq_max < W / 2`` (the velocity bounds
      (23) of the two corners cross) and ``q_max - q_min < P`` (their position bounds (20)).
    """
    dt = check_time_step(dt)
    acc_error = errors.per_joint(limits.n_joints)[0]
    up, down = -limits.ddq_min, limits.ddq_max
    position, velocity = next_state_extents(limits, dt, errors)
    braking_cancelled = (acc_error >= up) | (acc_error >= down)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        _, width = widest_box(limits, errors, position)
    velocity_short = ~braking_cancelled & (2.0 * limits.dq_max < velocity)
    position_short = ~braking_cancelled & (limits.q_max - limits.q_min < position)
    return {
        "the acceleration error E is at least the braking capability |ddq_min| or ddq_max": (
            braking_cancelled
        ),
        "the velocity limit is below edq + E dt": velocity_short,
        "the position range is below 2 eq + 2 edq dt + E dt^2": position_short,
        "the box of the next states (2 eq + 2 edq dt + E dt^2 by 2 edq + 2 E dt) does not "
        "fit in the robust kernel": ~braking_cancelled
        & ~velocity_short
        & ~position_short
        & ~(width >= velocity),
    }


def robust_witness(
    limits: JointLimits, dt: float, errors: ErrorBounds
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """A measured state and a command of its robust interval, per joint: ``(q_hat, dq_hat, a)``.

    The constructive half of :func:`empty_kernel_reasons`: the widest ``P x W`` box
    (:func:`widest_box`), with the upper corner's velocity ``V+ = min(f_up, W) >= 0`` and
    the lower one's ``V- = V+ - W <= 0``, is the box of next states of the command ``a`` in
    ``[-E, E]`` (so the upper trajectory's acceleration ``a + E >= 0`` and the lower one's
    ``a - E <= 0``: each is extreme at the ends of the step, and ``a`` is chosen so that both
    start inside the limits). Only for joints whose reasons are all false.
    """
    dt = check_time_step(dt)
    acc_error, eq, edq = errors.per_joint(limits.n_joints)
    position, velocity = next_state_extents(limits, dt, errors)
    up, _ = robust_braking(limits, errors)
    u, _ = widest_box(limits, errors, position)
    s = limits.q_max - limits.q_min - position
    v_up = np.minimum(np.minimum(limits.dq_max, np.sqrt(2.0 * up * u)), velocity)
    v_down = v_up - velocity
    h = 0.5 * dt * dt
    highest = np.minimum(acc_error, (u + v_up * dt) / h - acc_error)
    lowest = np.maximum(-acc_error, acc_error - (s - u - v_down * dt) / h)
    a = 0.5 * (highest + lowest)
    q_up = limits.q_max - u - v_up * dt + (a + acc_error) * h
    dq_up = v_up - (a + acc_error) * dt
    return q_up - eq, dq_up - edq, a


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
