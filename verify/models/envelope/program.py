"""The velocity envelope in the jerk-limited truncated problem: the sandwich of its layer.

The program of :mod:`verify.models.jerk_limited.horizon` (near-limit frame, positions ``q_k``
and velocities ``v_k`` of the samples ``k = 1 .. N``) gets, at every sample, the envelope
``lower(q_k) <= v_k <= upper(q_k)`` of :class:`core.VelocityEnvelope`
(``docs/envelope_oracles.md``). Both sides have one form in the frame: with the *room*
``r = r0 - s q`` (the distance to the side's ``q_upper``, or to ``q_lower`` for the lower
side) and the sign ``s`` of the velocity toward it,

    s v <= F(r) = min(V, max(0, sqrt(2 decel r) - offset)) - margin     (-margin for r < 0)

(:func:`sides`: the *near* side, toward the frame's limit ``q = 0``, has ``s = +1``; the *far*
side ``s = -1``). Three layers:

* ``min(V, .)``: the linear bound ``|v| <= V - margin``;
* the square-root branch ``G(r) = sqrt(2 decel r) - c``, ``c = offset + margin``, is
  concave, so ``s v <= G(r)`` is a cone, written with an auxiliary ``w``: ``w >= s v + c``,
  ``w >= 0``, ``w^2 <= 2 decel r`` (squaring ``s v + c`` itself would also bound ``v`` from
  the other side);
* the clamp ``max(G, -margin)`` on the *layer* ``r < h = offset^2 / (2 decel)`` makes the
  set not convex. It is bracketed (:class:`Hull`): the **restriction** keeps the branch only
  (``s v <= G(r)``, no clamp: inside the true set), the **relaxation** replaces ``F`` on the
  reachable rooms ``r >= r_lo`` by its concave envelope ``H``: the tangent from
  ``(r_lo, -margin)`` to the branch up to the tangent point ``r_t``, the branch beyond
  (``H >= F``, convex hypograph: outside the true set). ``H(r) = G(rho) - slope (rho - r)``
  maximised over ``rho >= max(r, r_t)``: with ``sigma = rho - r >= 0``,
  ``sigma >= r_t - r``, ``w >= s v + c + slope sigma``, ``w >= 0``,
  ``w^2 <= 2 decel (r + sigma)``. Where the layer is out of reach (``r_lo >= h``) ``H = F``
  on the reachable rooms and the relaxation is the restriction with the tangent at
  ``r_lo``.

The inner truncated variant (rest at ``N``) takes the restriction and the outer (no
terminal constraint) the relaxation, so ``inner <= true <= outer`` holds for the layer as it
does for the horizon; where they meet within the tolerance the truncated problem is solved
exactly, elsewhere the two are a bracket (:mod:`verify.certificate.rules`, ``bracketed``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from core import VelocityEnvelope
from verify.sets.definition import ParameterSet

#: The two sides of the envelope in the frame, each with the sign ``s`` of the velocity
#: toward its limit: toward the frame's limit (``q = 0``) and away from it.
ENVELOPE_SIDES = {"near": 1.0, "far": -1.0}


@dataclass(frozen=True)
class Side:
    """One side of the envelope in the frame: ``s v <= F(r0 - s q)``; ``r_lo`` the smallest
    room the positions ``[-(q_max - q_min), 0]`` of the frame reach."""

    sign: float
    r0: float
    r_lo: float


@dataclass(frozen=True)
class Hull:
    """The relaxation of one side: ``H(r) = max over rho >= max(r, r_t) of G(rho) - slope
    (rho - r)`` on the rooms ``r >= r_lo``."""

    r_t: float
    slope: float


def sides(params: ParameterSet, env: VelocityEnvelope, mirrored: bool) -> dict[str, Side]:
    """The envelope's two sides in the near-limit frame (``mirrored``: nearer ``q_min``,
    :func:`verify.oracles.horizon_problem.to_frame`). Not mirrored, ``q = q_f + q_max``,
    ``v = v_f``: the upper side is near (``r0 = q_upper - q_max``), the lower one far
    (``r0 = q_max - q_lower``); mirrored, ``q = q_min - q_f``, ``v = -v_f``: the lower side
    is near (``r0 = q_min - q_lower``), the upper one far (``r0 = q_upper - q_min``)."""
    q_upper, q_lower = float(env.q_upper[0]), float(env.q_lower[0])
    span = params.q_max - params.q_min
    if mirrored:
        near, far = params.q_min - q_lower, q_upper - params.q_min
    else:
        near, far = q_upper - params.q_max, params.q_max - q_lower
    return {
        "near": Side(ENVELOPE_SIDES["near"], near, near),
        "far": Side(ENVELOPE_SIDES["far"], far, far - span),
    }


def hull(env: VelocityEnvelope, r_lo: float, span: float) -> Hull:
    """The concave envelope of ``F`` on ``r >= r_lo``. With ``u = sqrt(2 decel r_t)`` the
    tangent from ``(r_lo, -margin)`` to ``G`` touches it where ``u^2 - 2 offset u + 2 decel
    r_lo = 0``: ``u = offset + sqrt(offset^2 - 2 decel r_lo)`` (the larger root), slope
    ``G'(r_t) = decel / u``. Out of the layer's reach (``r_lo >= h``) the tangent is at
    ``r_lo`` (``u = sqrt(2 decel r_lo)``); ``u`` is at least ``sqrt(2 decel 1e-12 span)``,
    a relaxation by at most that room where ``offset = 0`` and the branch starts at a limit."""
    offset, decel = float(env.offset[0]), float(env.decel[0])
    if 2.0 * decel * r_lo < offset * offset:
        u = offset + math.sqrt(offset * offset - 2.0 * decel * r_lo)
    else:
        u = math.sqrt(2.0 * decel * r_lo)
    u = max(u, math.sqrt(2.0 * decel * 1e-12 * span))
    return Hull(u * u / (2.0 * decel), decel / u)


def envelope_speed(env: VelocityEnvelope) -> float:
    """``V - margin``: the constant layer, a velocity limit at the samples."""
    return float(env.v_max[0] - env.margin[0])


def branch_offset(env: VelocityEnvelope) -> float:
    """``c = offset + margin``: the branch is ``G(r) = sqrt(2 decel r) - c``."""
    return float(env.offset[0] + env.margin[0])
