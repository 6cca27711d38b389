"""Stratified sampling of jerk-set states ``(q, dq, ddq_prev)`` for certification.

The strata (:data:`JERK_STRATUM_WEIGHTS`), in the order the states are listed:

* ``jerk_boundary``: states on the boundary of the (greedy) jerk kernel, where the interval
  shrinks to one point, and just inside it. For fixed ``(q, ddq_prev)`` the upper side holds
  at the lowest admissible command ``max(ddq_prev - J dt, -ddq_max)`` for ``dq`` up to some
  ``dq*`` (greedy braking's peaks rise with ``dq``); ``dq*`` is found by multisection on
  ``dq`` and the state put there (half the states mirrored to the lower side);
* ``corner``: a position limit at rest after a zero command, ``(q_max, 0, 0)`` and
  ``(q_min, 0, 0)``, then states next to them;
* ``outside``: states ``1e-3 dq_max`` beyond the boundary, which every oracle must call
  infeasible;
* ``jerk_window``, ``acceleration_limit``, ``step0_position``, ``peak_velocity``,
  ``peak_position``: feasible states where that constraint sets the upper or the lower bound
  (the per-constraint bounds of :func:`verify.models.jerk_limited.greedy.greedy_interval`).

Candidates come from a uniform draw over the box ``F x [-ddq_max, ddq_max]``, from states
near a limit (distance log-uniform from ``1e-7`` of the range to half of it, or about one
braking distance ``dq^2 / (2 ddq_max)`` with the jerk's recovery ``ddq_max^3 / J^2`` added)
and from states within ``2 ddq_max dt`` of the velocity limit, half of the last three
mirrored to the lower limit (:func:`candidates`); each binding stratum takes the first candidates
in its class (rejection). The stratum's seed is :func:`verify.sampling.strata.set_seed` of the set,
so the states depend on ``(seed, set name)`` only. The classification is the greedy oracle's
(independent of ``core``); the store's ``region`` of a state is the index in
:data:`verify.models.jerk_limited.greedy.CONSTRAINTS` of its upper bound's binding constraint
(``-1`` where infeasible).
"""

from __future__ import annotations

import numpy as np

from verify.models.jerk_limited.greedy import CONSTRAINTS, greedy_interval, greedy_peaks, supremum
from verify.models.jerk_limited.horizon import JERK_STATE_NAMES
from verify.models.jerk_limited.keys import has_jerk, jerk_step
from verify.sampling.strata import StateSample, allocate_capped, set_seed
from verify.sets.definition import ParameterSet

#: Stratum -> relative share of a jerk set's states.
JERK_STRATUM_WEIGHTS: dict[str, float] = {
    "jerk_boundary": 2.0,
    "corner": 0.5,
    "outside": 0.5,
    **dict.fromkeys(CONSTRAINTS, 1.0),
}
JERK_STRATA: tuple[str, ...] = tuple(JERK_STRATUM_WEIGHTS)
#: Candidates per rejection round, classified in chunks of :data:`CHUNK` (memory: a chunk
#: holds ``CHUNK x GRID x braking_steps`` floats).
BATCH = 128
CHUNK = 32
MAX_ROUNDS = 3
#: Bracket of the classification's bounds, in units of ``ddq_max`` (which constraint binds
#: needs no more).
CLASSIFY_TOL = 1e-6
#: How far beyond the boundary the ``outside`` states lie, in units of ``dq_max``.
OUTSIDE_OFFSET = 1e-3
#: How far inside the boundary half of the ``jerk_boundary`` states lie, in units of ``dq_max``.
INSIDE_OFFSET = 1e-7


def _mirror(params: ParameterSet, q, dq, a, flip):
    """States mirrored to the other limit where ``flip``: ``q -> q_min + q_max - q``."""
    return (
        np.where(flip, params.q_min + params.q_max - q, q),
        np.where(flip, -dq, dq),
        np.where(flip, -a, a),
    )


def candidates(params: ParameterSet, rng: np.random.Generator, n: int):
    """``n`` candidate states, a quarter each: uniform; near a limit; about a braking
    distance from it; within two steps' velocity change ``2 ddq_max dt`` of the velocity
    limit. All but the uniform ones are mirrored to the lower limit with probability 1/2."""
    p, span = params, params.q_max - params.q_min
    k = n // 4
    near = 10.0 ** rng.uniform(np.log10(1e-7 * span), np.log10(0.5 * span), k)
    speed = rng.uniform(0.0, p.dq_max, k)
    recovery = p.ddq_max**3 / p.jerk_max**2 if p.jerk_max else 0.0
    braking = speed**2 / (2.0 * p.ddq_max) * rng.uniform(0.9, 1.3, k)
    braking = np.minimum(braking + rng.uniform(0.0, 1.0, k) * recovery, span)
    fast = p.dq_max - rng.uniform(0.0, 2.0 * p.ddq_max * p.dt, n - 3 * k)
    q = np.concatenate(
        [
            rng.uniform(p.q_min, p.q_max, 2 * k),
            p.q_max - braking,
            rng.uniform(p.q_min, p.q_max, n - 3 * k),
        ]
    )
    q[k : 2 * k] = p.q_max - near
    dq = np.concatenate([rng.uniform(-p.dq_max, p.dq_max, 2 * k), speed, fast])
    a = rng.uniform(-p.ddq_max, p.ddq_max, n)
    flip = np.concatenate([np.zeros(k, bool), rng.random(n - k) < 0.5])
    return _mirror(p, q, dq, a, flip)


def classify(params: ParameterSet, q, dq, a):
    """``(feasible, upper binding, lower binding)`` of each state, by the greedy oracle."""
    feasible, up, lo = [], [], []
    for start in range(0, q.size, CHUNK):
        s = slice(start, start + CHUNK)
        g = greedy_interval(q[s], dq[s], a[s], params, CLASSIFY_TOL * params.ddq_max)
        feasible.append(g.feasible)
        up.append(g.upper.binding)
        lo.append(g.lower.binding)
    join = lambda parts: np.concatenate(parts) if parts else np.empty(0)  # noqa: E731
    return join(feasible).astype(bool), join(up), join(lo)


def boundary_velocity(params: ParameterSet, q, a) -> np.ndarray:
    """``dq*``: the largest ``dq`` whose upper side holds at the lowest command after ``a``
    (the jerk kernel's upper boundary at ``(q, a)``; ``-inf`` if none in ``[-dq_max, dq_max]``)."""
    q, a = np.asarray(q, dtype=float), np.asarray(a, dtype=float)
    lowest = np.maximum(a - jerk_step(params), -params.ddq_max)
    out = np.empty(q.shape)
    for start in range(0, q.size, CHUNK):
        s = slice(start, start + CHUNK)
        p0, a0 = q[s] - params.q_max, lowest[s]

        def holds(dq, p0=p0, a0=a0):
            extra = (slice(None),) + (None,) * (np.ndim(dq) - 1)
            peak_p, peak_v = greedy_peaks(p0[extra], dq, a0[extra], params)
            return (peak_p <= 0.0) & (peak_v <= params.dq_max)

        lo, hi = np.full(p0.shape, -params.dq_max), np.full(p0.shape, params.dq_max)
        out[s] = supremum(holds, lo, hi, 1e-12 * params.dq_max)
    return out


def _boundary_states(params: ParameterSet, rng: np.random.Generator, n: int, offset: float):
    """``n`` states at ``dq* + offset dq_max`` (upper boundary), half mirrored."""
    p = params
    span = p.q_max - p.q_min
    q = p.q_max - 10.0 ** rng.uniform(np.log10(1e-6 * span), np.log10(0.5 * span), n)
    a = rng.uniform(-p.ddq_max, p.ddq_max, n)
    dq = boundary_velocity(p, q, a) + offset * p.dq_max
    keep = np.isfinite(dq) & (np.abs(dq) <= p.dq_max)
    return _mirror(p, q[keep], dq[keep], a[keep], rng.random(int(keep.sum())) < 0.5)


def sample_jerk_states(params: ParameterSet, n: int, seed: int = 0) -> StateSample:
    """``n`` states of a jerk set, stratified as in the module docstring; deterministic."""
    if not has_jerk(params):
        raise ValueError(f"parameter set {params.name!r} has no jerk limit")
    if n < 0:
        raise ValueError(f"number of states must be >= 0, got {n}")
    pool_seed, boundary_seed, outside_seed = set_seed(seed, params.name).spawn(3)
    want = max(n, 1)
    pools: dict[str, list[tuple[float, float, float]]] = {s: [] for s in JERK_STRATA}
    rng = np.random.default_rng(boundary_seed)
    half = (want + 1) // 2
    on = _boundary_states(params, rng, half, 0.0)
    inside = _boundary_states(params, rng, want - half, -INSIDE_OFFSET)
    pools["jerk_boundary"] = [*zip(*on, strict=True), *zip(*inside, strict=True)]
    outside = _boundary_states(params, np.random.default_rng(outside_seed), want, OUTSIDE_OFFSET)
    pools["outside"] = list(zip(*outside, strict=True))
    span = params.q_max - params.q_min
    pools["corner"] = [(params.q_max, 0.0, 0.0), (params.q_min, 0.0, 0.0)]
    pools["corner"] += [(params.q_max - 1e-6 * span * k, 0.0, 0.0) for k in range(1, want)]
    rng = np.random.default_rng(pool_seed)
    for _ in range(MAX_ROUNDS):
        if all(len(pools[c]) >= want for c in CONSTRAINTS):
            break
        q, dq, a = candidates(params, rng, BATCH)
        feasible, up, lo = classify(params, q, dq, a)
        for c in CONSTRAINTS:
            hit = feasible & ((up == c) | (lo == c))
            pools[c] += list(zip(q[hit], dq[hit], a[hit], strict=True))
    shares = allocate_capped(n, JERK_STRATUM_WEIGHTS, {s: len(v) for s, v in pools.items()})
    used: set[tuple[float, float, float]] = set()
    states, labels = [], []
    for s in JERK_STRATA:
        got = 0
        for qi, dqi, ai in pools[s]:
            if got == shares[s]:
                break
            state = (float(qi), float(dqi), float(ai))
            if state not in used:
                used.add(state)
                states.append(state)
                labels.append(s)
                got += 1
    q, dq, a = (np.array([x[i] for x in states], dtype=float) for i in range(3))
    region = np.full(q.size, -1, dtype=int)
    if q.size:
        feasible, up, _ = classify(params, q, dq, a)
        index = {c: i for i, c in enumerate(CONSTRAINTS)}
        region = np.where(feasible, [index[str(u)] for u in up], -1)
    values = dict(zip(JERK_STATE_NAMES, (q, dq, a), strict=True))
    return StateSample(params, values, tuple(labels), region, strata=JERK_STRATA)
