"""Problem (4) truncated at ``N`` steps: the mathematics shared by the horizon oracles.

The decision variables are the accelerations ``a_0 .. a_{N-1}`` (one per control step of
length ``h = dt``), the states ``(q_k, dq_k)`` at the step ends ``k = 1 .. N`` and one
certificate multiplier per step and side. Keeping the states as variables, tied by the
recursion, makes every constraint touch one step only, so the solvers' linear systems stay
banded; the condensed form (states as sums over all past accelerations) is dense, and cost
Ipopt 0.85 ms per iteration against 0.33 ms at ``N = 19`` (4.9 ms against 1.4 ms at 76). Every
function below is affine or quadratic in its arguments and builds CasADi (Ipopt) and cvxpy
(SOCP) expressions and plain numpy values alike.

* **Recursion (1)**: ``q_{k+1} = q_k + h dq_k + h^2 a_k / 2`` and ``dq_{k+1} = dq_k + h a_k``.
* **Velocity limits.** The velocity (5) is linear inside a step, so ``|dq_k| <= dq_max`` at the
  step ends ``k = 1 .. N`` is the whole continuous-time constraint (``k = 0`` is data, checked
  by :func:`in_feasible_set`).
* **Position limits in continuous time** (DESIGN §3). Inside step ``k`` the margins to the
  limits are quadratics in ``t in [0, h]``, by (5)::

      upper:  p(t) = (q_max - q_k) - dq_k t - a_k t^2 / 2
      lower:  p(t) = (q_k - q_min) + dq_k t + a_k t^2 / 2

  In the normalised time ``tau = t / h`` a margin ``p = c0 + c1 t + c2 t^2`` reads
  ``P(tau) = c0 + h c1 tau + h^2 c2 tau^2``. By Lukács' theorem a polynomial of degree <= 2 is
  nonnegative on ``[0, 1]`` iff ``P(tau) = s(tau) + mu tau (1 - tau)`` with ``s`` a sum of
  squares and ``mu >= 0`` (DESIGN §3 with ``mu = lam h^2``). The remainder
  ``s = c0 + (h c1 - mu) tau + (h^2 c2 + mu) tau^2`` is a sum of squares iff it is nonnegative
  on the real line, i.e. iff, with ``x = h c1 - mu``, ``y = c0`` and ``z = h^2 c2 + mu``,

      y >= 0,  z >= 0,  x^2 <= 4 y z                                 (the certificate)

  (for ``z > 0`` the discriminant condition; for ``z = 0``, ``s`` is affine and must be the
  constant ``y >= 0``). That is the rotated second-order cone ``||(x, y - z)||_2 <= y + z``.
  One multiplier per step and side turns the infinitely many constraints of (5) into finitely
  many, exactly; ``x, y, z, mu`` are all in position units, which keeps the solvers well
  scaled whatever ``h``.
* **Variants.** The *inner* problem adds ``dq_N = 0``: a stopped state inside the limits can
  stay there with ``a = 0``, so every feasible truncated sequence extends to an infinite one
  and the optimum under-estimates (4). The *outer* problem drops it: it only asks for ``N``
  feasible steps and over-estimates (4) (DESIGN §2). Each oracle solves the outer variant
  first: if it is infeasible so is the inner one (status ``infeasible``, no value); if only
  the inner one is (``N`` too short to stop), the status is ``infeasible`` with the outer
  values kept.
"""

from __future__ import annotations

from core import JointLimits
from verify.parameters import ParameterSet

#: The two variants of the truncated problem (DESIGN §2), in the order the oracles solve them.
VARIANTS = ("outer", "inner")
#: The two position limits, each with its margin polynomial and certificate.
SIDES = ("upper", "lower")


def in_feasible_set(q: float, dq: float, limits: JointLimits) -> bool:
    """Eq. (3): ``(q, dq)`` in ``F``. Outside it (4) is infeasible, by continuity at ``t = 0``."""
    return bool(limits.q_min[0] <= q <= limits.q_max[0] and abs(dq) <= limits.dq_max[0])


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
