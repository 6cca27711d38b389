"""Stratified states ``(q, dq, ddq_prev)`` of an envelope set: the jerk strata, and states at
the envelope, its kernel's boundary and its layer.

The strata (:data:`ENVELOPE_STRATUM_WEIGHTS`), in the order the states are listed:

* ``envelope``: ``dq`` within ``2 ddq_max dt`` below ``upper(q)`` or below the envelope
  kernel's boundary velocity where that is lower (the joint can still follow the envelope;
  half of them mirrored to ``lower(q)``), ``q`` at a distance from ``q_upper`` (``q_lower``)
  log-uniform from ``4 h`` (the relaxation's tangent point at a limit) to half the range
  (``h = offset^2 / (2 decel)``, the layer's thickness);
* ``envelope_boundary``: on the boundary of the envelope kernel, where the interval shrinks
  to one point, and ``1e-7 dq_max`` inside it: ``dq*`` of
  :func:`verify.models.envelope.greedy.boundary_velocity` at random ``ddq_prev`` and ``q`` at
  a distance from ``q_upper`` log-uniform from ``h / 4`` to half the range (half mirrored);
* ``envelope_outside``: ``1e-3 dq_max`` beyond that boundary (unsaveable);
* ``layer``: ``q`` within ``3 h`` of ``q_upper`` (``q_lower``), where the clamp makes the
  envelope non-convex, ``dq`` from ``-0.05`` rad/s below ``-margin`` to ``upper(q) + 2
  ddq_max dt``;
* the strata of :func:`verify.models.jerk_limited.sampler.sample_jerk_states` (labelled by
  the constraint that binds without the envelope).

The stratum seeds are :func:`verify.sampling.strata.set_seed` of the set, so the states
depend on ``(seed, set name)`` only. ``region`` is the jerk sampler's (``-1`` for the
envelope strata).
"""

from __future__ import annotations

import numpy as np

from verify.models.envelope.greedy import boundary_velocity
from verify.models.envelope.keys import envelope
from verify.models.jerk_limited.horizon import JERK_STATE_NAMES
from verify.models.jerk_limited.sampler import JERK_STRATA, sample_jerk_states
from verify.sampling.strata import StateSample, allocate, set_seed
from verify.sets.definition import ParameterSet

#: Stratum -> relative share of an envelope set's states (the jerk strata share the rest).
ENVELOPE_WEIGHTS: dict[str, float] = {
    "envelope": 3.0,
    "envelope_boundary": 1.5,
    "envelope_outside": 0.5,
    "layer": 1.0,
}
#: The jerk strata's share, in the weights' units.
JERK_WEIGHT = 2.0
ENVELOPE_STRATA: tuple[str, ...] = (*ENVELOPE_WEIGHTS, *JERK_STRATA)
#: Offsets from the kernel's boundary, in units of ``dq_max`` (as the jerk sampler's).
INSIDE_OFFSET = 1e-7
OUTSIDE_OFFSET = 1e-3


def _mirror(params: ParameterSet, q, dq, a, flip):
    """States mirrored where ``flip``: ``q -> q_min + q_max - q`` and the mirrored envelope's
    position: the envelope's upper side seen from ``q_lower``."""
    env = envelope(params)
    q_m = float(env.q_lower[0] + env.q_upper[0]) - q
    return np.where(flip, q_m, q), np.where(flip, -dq, dq), np.where(flip, -a, a)


def _inside(params: ParameterSet, q, dq, a):
    keep = (params.q_min <= q) & (q <= params.q_max) & (np.abs(dq) <= params.dq_max)
    return q[keep], dq[keep], a[keep]


def _near_envelope(params: ParameterSet, rng: np.random.Generator, n: int):
    env = envelope(params)
    h = float(env.offset[0] ** 2 / (2.0 * env.decel[0]))
    span = params.q_max - params.q_min
    distance = 10.0 ** rng.uniform(np.log10(max(4.0 * h, 1e-9 * span)), np.log10(0.5 * span), n)
    q = np.minimum(float(env.q_upper[0]) - distance, params.q_max)
    a = rng.uniform(-params.ddq_max, params.ddq_max, n)
    top = np.minimum(env.upper(q[:, None])[:, 0], boundary_velocity(params, q, a))
    dq = top - rng.uniform(0.0, 2.0 * params.ddq_max * params.dt, n)
    keep = np.isfinite(dq)
    return _mirror(params, q[keep], dq[keep], a[keep], rng.random(int(keep.sum())) < 0.5)


def _layer(params: ParameterSet, rng: np.random.Generator, n: int):
    env = envelope(params)
    h = float(env.offset[0] ** 2 / (2.0 * env.decel[0]))
    q = float(env.q_upper[0]) - rng.uniform(0.0, 3.0 * h, n)
    top = env.upper(q[:, None])[:, 0] + 2.0 * params.ddq_max * params.dt
    dq = rng.uniform(-float(env.margin[0]) - 0.05, top)
    a = rng.uniform(-params.ddq_max, params.ddq_max, n)
    return _mirror(params, q, dq, a, rng.random(n) < 0.5)


def _boundary(params: ParameterSet, rng: np.random.Generator, n: int, offset: float):
    env = envelope(params)
    span = params.q_max - params.q_min
    h = float(env.offset[0] ** 2 / (2.0 * env.decel[0]))
    low = max(h / 4.0, 1e-9 * span)
    q = float(env.q_upper[0]) - 10.0 ** rng.uniform(np.log10(low), np.log10(0.5 * span), n)
    q = np.minimum(q, params.q_max)
    a = rng.uniform(-params.ddq_max, params.ddq_max, n)
    dq = boundary_velocity(params, q, a) + offset * params.dq_max
    keep = np.isfinite(dq)
    return _mirror(params, q[keep], dq[keep], a[keep], rng.random(int(keep.sum())) < 0.5)


def sample_envelope_states(params: ParameterSet, n: int, seed: int = 0) -> StateSample:
    """``n`` states of an envelope set, stratified as in the module docstring; deterministic."""
    if n < 0:
        raise ValueError(f"number of states must be >= 0, got {n}")
    shares = allocate(n, {**ENVELOPE_WEIGHTS, "jerk": JERK_WEIGHT})
    near_seed, boundary_seed, outside_seed, layer_seed = set_seed(
        seed, f"{params.name}/envelope"
    ).spawn(4)
    half = (shares["envelope_boundary"] + 1) // 2
    rng = np.random.default_rng(boundary_seed)
    on = _boundary(params, rng, half, 0.0)
    inside = _boundary(params, rng, shares["envelope_boundary"] - half, -INSIDE_OFFSET)
    drawn = {
        "envelope": _near_envelope(params, np.random.default_rng(near_seed), shares["envelope"]),
        "envelope_boundary": tuple(np.concatenate(pair) for pair in zip(on, inside, strict=True)),
        "envelope_outside": _boundary(
            params, np.random.default_rng(outside_seed), shares["envelope_outside"], OUTSIDE_OFFSET
        ),
        "layer": _layer(params, np.random.default_rng(layer_seed), shares["layer"]),
    }
    parts, labels, regions = [], [], []
    for stratum, states in drawn.items():
        q, dq, a = _inside(params, *states)
        parts.append((q, dq, a))
        labels += [stratum] * q.size
        regions.append(np.full(q.size, -1, dtype=int))
    jerk = sample_jerk_states(params, max(n - len(labels), 0), seed)
    parts.append((jerk.q, jerk.dq, jerk.ddq_prev))
    labels += list(jerk.stratum)
    regions.append(jerk.region)
    q, dq, a = (np.concatenate([p[i] for p in parts]) for i in range(3))
    values = dict(zip(JERK_STATE_NAMES, (q, dq, a), strict=True))
    return StateSample(
        params, values, tuple(labels), np.concatenate(regions), strata=ENVELOPE_STRATA
    )
