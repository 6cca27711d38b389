"""Stratified sampling of velocity-set states ``(q, dq_prev)`` for certification.

The strata (:data:`VELOCITY_STRATUM_WEIGHTS`), in the order the states are listed, each
placed by the braking ramps of :mod:`verify.models.velocity.viability_set`:

* ``boundary_ub``, ``boundary_lb``: on the kernel's boundary, where the interval is one
  point, and ``1e-7 dq_max`` inside it. For a command ``c`` in ``(0, dq_max]`` the state
  ``q = q_max - dt S_d(c)``, ``dq_prev = c + h_d`` has ``ub = lb = c`` (the lowest next
  command meets the braking ramp); ``boundary_lb`` is the mirror image at ``q_min``;
* ``outside_ub``, ``outside_lb``: ``1e-3 dq_max`` beyond it (``dq_prev`` raised, or
  lowered), which every oracle must call infeasible;
* ``near_q_max``, ``near_q_min``: viable states within a braking distance of a limit
  (distance log-uniform from ``1e-9`` of the range up to the longest ramp's travel);
* ``velocity_limit``: ``|dq_prev|`` within a step's change of ``dq_max`` (an eighth exactly
  at it), where the velocity row can bound the command, viable ones;
* ``command_jump``: near a limit, ``dq_prev`` up to ``3 (h_d + h_u)`` beyond ``dq_max`` (a
  previous command of another controller) or at the velocity limit away from it, viable
  ones whose command-change row sets a side;
* ``interior``: uniform in the box ``[q_min, q_max] x [-dq_max, dq_max]``, viable ones;
* ``unsaveable``: states that no command saves: heading into a limit too fast to brake
  (``dq_prev`` between ``1e-3 dq_max`` and ``dq_max`` beyond the boundary) and positions up to
  one step's travel beyond a limit.

Candidates of the random strata are drawn from a seed of ``(seed, set name)``
(:func:`verify.sampling.strata.set_seed`); each takes the first candidates in its class. The
store's ``region`` of a state is the index in :data:`ROWS` of the row that sets its upper
bound (``-1`` outside the kernel).
"""

from __future__ import annotations

import numpy as np

from verify.models.velocity.horizon import VELOCITY_STATE_NAMES
from verify.models.velocity.keys import command_steps, is_velocity_set
from verify.models.velocity.viability_set import interval, is_viable, ramp_speed, ramp_travel
from verify.sampling.strata import StateSample, allocate_capped, set_seed
from verify.sets.definition import ParameterSet

#: Stratum -> relative share of a velocity set's states.
VELOCITY_STRATUM_WEIGHTS: dict[str, float] = {
    "boundary_ub": 1.5,
    "boundary_lb": 1.5,
    "outside_ub": 0.5,
    "outside_lb": 0.5,
    "near_q_max": 1.0,
    "near_q_min": 1.0,
    "velocity_limit": 1.0,
    "command_jump": 1.0,
    "interior": 1.0,
    "unsaveable": 0.5,
}
VELOCITY_STRATA: tuple[str, ...] = tuple(VELOCITY_STRATUM_WEIGHTS)
#: The rows of the upper bound, in the order of the region index.
ROWS = ("position", "velocity", "viability", "acceleration")
#: How far inside the boundary half of the boundary states lie, and how far beyond it the
#: ``outside`` states, in units of ``dq_max``.
INSIDE_OFFSET = 1e-7
OUTSIDE_OFFSET = 1e-3
#: Candidates drawn per random stratum.
BATCH = 512


def _mirror(params: ParameterSet, q, v):
    """The states mirrored to the other limit: ``q -> q_min + q_max - q``, ``v -> -v``."""
    return params.q_min + params.q_max - q, -v


def _boundary(params: ParameterSet, rng, n: int, offset: float, lower: bool):
    """``n`` states at the upper (``lower``: lower) boundary, ``dq_prev`` moved by ``offset
    dq_max`` outwards."""
    h_d, h_u = command_steps(params)
    span = params.q_max - params.q_min
    h = h_u if lower else h_d
    c = params.dq_max * rng.uniform(0.0, 1.0, n)
    c[: min(n, 2)] = [params.dq_max, 0.5 * h][: min(n, 2)]
    travel = params.dt * ramp_travel(c, h)
    keep = travel < span
    c, travel = c[keep], travel[keep]
    q, v = params.q_max - travel, c + h_d + offset * params.dq_max
    if lower:
        q, v = params.q_min + travel, -c - h_u - offset * params.dq_max
    return q, v


def _random(params: ParameterSet, rng, kind: str):
    """:data:`BATCH` candidates of the random stratum ``kind``, half mirrored where the
    stratum is one-sided."""
    p, n = params, BATCH
    h_d, h_u = command_steps(p)
    span = p.q_max - p.q_min
    v = rng.uniform(-p.dq_max, p.dq_max, n)
    if kind == "interior":
        return rng.uniform(p.q_min, p.q_max, n), v
    reach = min(span, p.dt * float(ramp_travel(p.dq_max, min(h_d, h_u))) + p.dq_max * p.dt)
    near = 10.0 ** rng.uniform(np.log10(1e-9 * span), np.log10(reach), n)
    if kind in ("near_q_max", "near_q_min"):
        q = p.q_max - near
        return (q, v) if kind == "near_q_max" else _mirror(p, q, v)
    flip = rng.random(n) < 0.5
    q = rng.uniform(p.q_min, p.q_max, n)
    if kind == "velocity_limit":
        v = p.dq_max - rng.uniform(0.0, h_d, n)
        v[: n // 8] = p.dq_max
        return np.where(flip, p.q_min + p.q_max - q, q), np.where(flip, -v, v)
    if kind == "command_jump":
        jump = rng.uniform(0.0, 3.0 * (h_d + h_u), n)
        v = np.where(rng.random(n) < 0.5, p.dq_max + jump, -p.dq_max + rng.uniform(0.0, h_u, n))
        q = p.q_max - near
        return np.where(flip, p.q_min + p.q_max - q, q), np.where(flip, -v, v)
    raise ValueError(kind)


def _unsaveable(params: ParameterSet, rng, n: int):
    """``n`` states outside the kernel (module docstring), half of each kind mirrored."""
    p = params
    h_d, _ = command_steps(p)
    span = p.q_max - p.q_min
    k = (n + 1) // 2
    travel = 10.0 ** rng.uniform(np.log10(1e-9 * span), np.log10(0.5 * span), k)
    fast = ramp_speed(travel / p.dt, h_d) + h_d + rng.uniform(OUTSIDE_OFFSET, 1.0, k) * p.dq_max
    beyond = p.q_max + rng.uniform(1e-9, 1.0, n - k) * p.dq_max * p.dt
    q = np.concatenate([p.q_max - travel, beyond])
    v = np.concatenate([fast, rng.uniform(-p.dq_max, p.dq_max, n - k)])
    flip = rng.random(n) < 0.5
    return np.where(flip, p.q_min + p.q_max - q, q), np.where(flip, -v, v)


def upper_row(params: ParameterSet, q, v) -> np.ndarray:
    """The index in :data:`ROWS` of the row that sets the upper bound (``-1`` outside the
    kernel), by the braking ramps."""
    h_d, h_u = command_steps(params)
    candidates = np.stack(
        [
            (params.q_max - q) / params.dt,
            np.full(np.shape(q), params.dq_max),
            ramp_speed((params.q_max - q) / params.dt, h_d),
            v + h_u,
        ]
    )
    # the position row binds where it is below the ramp (beyond the limit); ties go to the ramp
    candidates[0] = np.where(candidates[0] < candidates[2], candidates[0], np.inf)
    row = np.argmin(candidates, axis=0)
    return np.where(is_viable(q, v, params), row, -1)


def sample_velocity_states(params: ParameterSet, n: int, seed: int = 0) -> StateSample:
    """``n`` states of a velocity set, stratified as in the module docstring; deterministic."""
    if not is_velocity_set(params):
        raise ValueError(f"parameter set {params.name!r} is not a velocity set")
    if n < 0:
        raise ValueError(f"number of states must be >= 0, got {n}")
    want = max(n, 1)
    spawned = set_seed(seed, params.name).spawn(len(VELOCITY_STRATA))
    seeds = dict(zip(VELOCITY_STRATA, spawned, strict=True))
    pools: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for lower, side in ((False, "ub"), (True, "lb")):
        rng = np.random.default_rng(seeds[f"boundary_{side}"])
        half = (want + 1) // 2
        on = _boundary(params, rng, half, 0.0, lower)
        inside = _boundary(params, rng, want - half, -INSIDE_OFFSET, lower)
        pools[f"boundary_{side}"] = (
            np.concatenate([on[0], inside[0]]),
            np.concatenate([on[1], inside[1]]),
        )
        rng = np.random.default_rng(seeds[f"outside_{side}"])
        pools[f"outside_{side}"] = _boundary(params, rng, want, OUTSIDE_OFFSET, lower)
    for kind in ("near_q_max", "near_q_min", "velocity_limit", "command_jump", "interior"):
        q, v = _random(params, np.random.default_rng(seeds[kind]), kind)
        keep = is_viable(q, v, params)
        if kind == "command_jump":
            lb, ub = interval(q, v, params)
            h_d, h_u = command_steps(params)
            keep &= (lb == v - h_d) | (ub == v + h_u)
        pools[kind] = (q[keep], v[keep])
    pools["unsaveable"] = _unsaveable(params, np.random.default_rng(seeds["unsaveable"]), want)
    supply = {s: len(pools[s][0]) for s in VELOCITY_STRATA}
    shares = allocate_capped(n, VELOCITY_STRATUM_WEIGHTS, supply)
    q = np.concatenate([pools[s][0][: shares[s]] for s in VELOCITY_STRATA])
    v = np.concatenate([pools[s][1][: shares[s]] for s in VELOCITY_STRATA])
    labels = tuple(s for s in VELOCITY_STRATA for _ in range(shares[s]))
    values = dict(zip(VELOCITY_STATE_NAMES, (q, v), strict=True))
    return StateSample(
        params, values, labels, upper_row(params, q, v).astype(int), strata=VELOCITY_STRATA
    )
