"""Problem (4) truncated at ``N`` steps: the mathematics shared by the horizon oracles.

The decision variables are the accelerations ``a_0 .. a_{N-1}`` (one per control step of
length ``h = dt``), the states ``(q_k, dq_k)`` at the step ends ``k = 1 .. N`` and one
certificate multiplier per step ``k >= 1`` and side. Keeping the states as variables, tied
by the recursion, makes every constraint touch one step only, so the solvers' linear
systems stay banded; the condensed form (states as sums over all past accelerations) is
dense, and cost Ipopt 0.85 ms per iteration against 0.33 ms at ``N = 19`` (4.9 ms against
1.4 ms at 76). Every function below is affine or quadratic in its arguments and builds
CasADi (Ipopt) and cvxpy (SOCP) expressions and plain numpy values alike.

* **Near-limit frame.** The oracles measure positions from the limit nearer to the initial
  state: ``q - q_max`` (so the limits are ``[-(q_max - q_min), 0]``, :func:`frame_limits`)
  or, nearer ``q_min``, the mirror image ``q_min - q`` with velocities and accelerations
  negated (the problem is symmetric under ``q -> -q`` with the limits swapped, since
  ``ddq_min = -ddq_max``); :func:`to_frame` maps the state in, :func:`from_frame` maps the
  interval back. The position variable near the binding limit is then the margin itself:
  small numbers with small absolute rounding and solver residuals, instead of
  ``q_k ~ 3 rad`` minus ``q_max`` inside the solver. It also makes the corners
  ``(q_min, 0)`` and ``(q_max, 0)`` one and the same problem.
* **Recursion (1)**: ``q_{k+1} = q_k + h dq_k + h^2 a_k / 2`` and ``dq_{k+1} = dq_k + h a_k``.
* **Velocity limits.** The velocity (5) is linear inside a step, so ``|dq_k| <= dq_max`` at the
  step ends ``k = 1 .. N`` is the whole continuous-time constraint (``k = 0`` is data, checked
  by :func:`in_feasible_set`).
* **Position limits in continuous time** (``docs/design.md``, "continuous-time position limits").
  Inside step ``k`` the margins to the
  limits are quadratics in ``t in [0, h]``, by (5)::

      upper:  p(t) = (q_max - q_k) - dq_k t - a_k t^2 / 2
      lower:  p(t) = (q_k - q_min) + dq_k t + a_k t^2 / 2

  In the normalised time ``tau = t / h`` a margin ``p = c0 + c1 t + c2 t^2`` reads
  ``P(tau) = c0 + h c1 tau + h^2 c2 tau^2``. By Lukács' theorem a polynomial of degree <= 2 is
  nonnegative on ``[0, 1]`` iff ``P(tau) = s(tau) + mu tau (1 - tau)`` with ``s`` a sum of
  squares and ``mu >= 0`` (``docs/design.md``, "continuous-time position limits", with ``mu = lam
  h^2``). The remainder
  ``s = c0 + (h c1 - mu) tau + (h^2 c2 + mu) tau^2`` is a sum of squares iff it is nonnegative
  on the real line, i.e. iff, with ``x = h c1 - mu``, ``y = c0`` and ``z = h^2 c2 + mu``,

      y >= 0,  z >= 0,  x^2 <= 4 y z                                 (the certificate)

  (for ``z > 0`` the discriminant condition; for ``z = 0``, ``s`` is affine and must be the
  constant ``y >= 0``). That is the rotated second-order cone ``||(x, y - z)||_2 <= y + z``.
  One multiplier per step and side turns the infinitely many constraints of (5) into finitely
  many, exactly; ``x, y, z, mu`` are all in position units, which keeps the solvers well
  scaled whatever ``h``.
* **Step 0 exactly.** In step 0 only ``a_0`` is free, so its position constraint is an
  interval of ``a_0`` in closed form (:func:`first_step_bounds`), imposed as a bound; the
  certificates cover the steps ``1 .. N - 1``. That is the constraint whose sensitivity is
  unbounded: a margin binding at time ``t`` moves the optimal ``a_0`` by ``2 / t^2`` per
  radian, and ``t -> 0`` near a limit approached slowly. As a cone it let the solvers'
  residual of ~1e-10 rad through as errors of 4e-5 rad/s^2 (1.4e-4 rad from a limit) up to
  ``ddq_max`` itself (1e-12 rad from it); as a bound its error is the residual in
  rad/s^2. The constraints of the later steps bind at ``t >= h`` from the start, where a
  perturbation ``delta`` of ``a_0`` moves every position by at least ``delta h^2 / 2``, so a
  residual ``eps`` costs at most about ``2 eps / h^2`` (the braking condition of the next
  state, ``dq_1^2 <= 2 ddq_max m_1`` with margin ``m_1``, has
  ``d a_0 / d m_1 = 2 ddq_max / (2 dq_1 h + ddq_max h^2) <= 2 / h^2``).
* **Variants.** The *inner* problem adds ``dq_N = 0``: a stopped state inside the limits can
  stay there with ``a = 0``, so every feasible truncated sequence extends to an infinite one
  and the optimum under-estimates (4). The *outer* problem drops it: it only asks for ``N``
  feasible steps and over-estimates (4) (``docs/design.md``, "bracketing (4)"). Each oracle solves
  the outer variant
  first: if it is infeasible so is the inner one (status ``infeasible``, no value); if only
  the inner one is (``N`` too short to stop), the status is ``infeasible`` with the outer
  values kept. A state whose step-0 interval is empty is infeasible without a solve.
"""

from __future__ import annotations

import math
import time

from core import JointLimits
from verify.oracles.base import INFEASIBLE, OK, OracleResult
from verify.sets.definition import ParameterSet, one_joint_limits

#: The two variants of the truncated problem (``docs/design.md``, "bracketing (4)"), in the order
#: the oracles solve them.
VARIANTS = ("outer", "inner")
#: The two position limits, each with its margin polynomial and certificate.
SIDES = ("upper", "lower")


def in_feasible_set(q: float, dq: float, limits: JointLimits) -> bool:
    """Eq. (3): ``(q, dq)`` in ``F``. Outside it (4) is infeasible, by continuity at ``t = 0``."""
    return bool(limits.q_min[0] <= q <= limits.q_max[0] and abs(dq) <= limits.dq_max[0])


def frame_limits(params: ParameterSet) -> JointLimits:
    """The limits in the near-limit frame: ``[-(q_max - q_min), 0]``, same ``dq_max, ddq_max``."""
    return one_joint_limits(-(params.q_max - params.q_min), 0.0, params.dq_max, params.ddq_max)


def to_frame(q: float, dq: float, params: ParameterSet) -> tuple[float, float, bool]:
    """The state in the near-limit frame, and whether the frame is mirrored.

    ``(q - q_max, dq)`` if ``q`` is nearer ``q_max``, else the mirror ``(q_min - q, -dq)``.
    Near its limit the difference is exact (Sterbenz): the frame position is the margin,
    to the last bit, however large ``|q|``.
    """
    if q - params.q_min < params.q_max - q:
        return params.q_min - q, -dq, True
    return q - params.q_max, dq, False


def from_frame(lo: float, hi: float, mirrored: bool) -> tuple[float, float]:
    """An interval of accelerations in the frame, back in joint coordinates."""
    return (-hi, -lo) if mirrored else (lo, hi)


def recursion_residuals(q, dq, a, dt: float):
    """Residuals of recursion (1) for the steps ``k = 0 .. N - 1`` (zero on a trajectory).

    ``q, dq`` hold the states ``k = 0 .. N`` and ``a`` the ``N`` accelerations.
    """
    return (
        q[1:] - q[:-1] - dt * dq[:-1] - 0.5 * dt * dt * a,
        dq[1:] - dq[:-1] - dt * a,
    )


def position_margins(q, dq, a, limits: JointLimits) -> dict:
    """Coefficients ``(c0, c1, c2)`` of the upper and lower margins inside each step.

    ``q, dq`` are the states at the starts of the steps ``k = 0 .. N - 1`` and ``a`` the
    accelerations. Returns ``{side: (c0, c1, c2)}``, see the module docstring.
    """
    q_min, q_max = float(limits.q_min[0]), float(limits.q_max[0])
    return {
        "upper": (q_max - q, -dq, -0.5 * a),
        "lower": (q - q_min, dq, 0.5 * a),
    }


def first_step_bounds(q: float, dq: float, limits: JointLimits, dt: float) -> tuple[float, float]:
    """The exact interval of ``a_0`` that keeps step 0 inside the position limits, eq. (5).

    With the margin ``m = q_max - q >= 0`` and the approach speed ``v = dq``, the upper
    margin ``m - v t - a t^2 / 2 >= 0`` on ``(0, h]`` reads ``a <= f(s) = 2 m s^2 - 2 v s``
    for every ``s = 1 / t >= 1 / h``. ``f`` is a convex parabola in ``s`` with vertex
    ``s* = v / (2 m)``, so its infimum on ``[1 / h, inf)`` is ``-v^2 / (2 m)`` if
    ``v > 0`` and ``v h >= 2 m`` (a peak inside the step, at ``t* = 2 m / v``; ``-inf``,
    i.e. no admissible ``a``, for ``m = 0 < v``) and ``f(1 / h) = 2 (m - v h) / h^2``
    otherwise (the end of the step binds). The lower limit is the mirror: ``m = q - q_min``,
    ``v = -dq``, a bound on ``-a``. The interval returned is intersected with the
    acceleration limits, ``|a_0| <= ddq_max``, so that ``a_0`` has one bound per side (a
    loose bound of ``a_0`` next to ``|a| <= ddq_max`` cost Clarabel two orders of magnitude
    of accuracy); ``lo > hi`` proves the state infeasible. Each end is a few roundings of
    the margin, which the near-limit frame holds exactly.
    """
    q_min, q_max = float(limits.q_min[0]), float(limits.q_max[0])
    ddq_max = float(limits.ddq_max[0])

    def largest(margin: float, speed: float) -> float:
        if margin < 0.0 or (margin == 0.0 and speed > 0.0):
            return -math.inf  # outside F, or leaving it at once
        if speed > 0.0 and speed * dt >= 2.0 * margin:  # the peak is inside the step
            return -speed * speed / (2.0 * margin)
        return 2.0 * (margin - speed * dt) / (dt * dt)

    return max(-largest(q - q_min, -dq), -ddq_max), min(largest(q_max - q, dq), ddq_max)


def certificate(c0, c1, c2, mu, dt: float):
    """The terms ``(x, y, z)`` of the certificate ``y >= 0, z >= 0, x^2 <= 4 y z``.

    They hold for some ``mu >= 0`` iff ``c0 + c1 t + c2 t^2 >= 0`` for all ``t in [0, dt]``.
    """
    return dt * c1 - mu, c0, dt * dt * c2 + mu


def horizon_length(params: ParameterSet, n_steps: int | None = None) -> int:
    """``n_steps``, by default ``N* = params.stopping_steps`` (inner value exact under (11))."""
    n = params.stopping_steps if n_steps is None else int(n_steps)
    if n < 1:
        raise ValueError(f"the horizon needs at least one step, got n_steps={n_steps}")
    return n


def horizon_result(
    values: dict[tuple[str, str], float], status: str, mirrored: bool, start: float
) -> OracleResult:
    """The result of a horizon oracle from its solves in the near-limit frame.

    ``values[(variant, sense)]`` are the optimal ``a_0`` of the solves that ran (missing
    ones are ``nan``); they are mapped back to the joint's frame, and a failure ``status``
    notes when the mirrored frame swapped ``min`` and ``max``. ``start`` is the
    ``time.perf_counter()`` of the solve's beginning.
    """
    if mirrored and status not in (OK, INFEASIBLE):
        status += " (nearer q_min: in the mirrored frame, so min/max are swapped)"
    bounds = {
        variant: from_frame(
            values.get((variant, "min"), math.nan),
            values.get((variant, "max"), math.nan),
            mirrored,
        )
        for variant in VARIANTS
    }
    return OracleResult(
        lb=bounds["inner"][0],
        ub=bounds["inner"][1],
        lb_outer=bounds["outer"][0],
        ub_outer=bounds["outer"][1],
        status=status,
        solve_time=time.perf_counter() - start,
    )
