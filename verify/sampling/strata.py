"""Stratified sampling of joint states for certification (``docs/design.md``, "sampling").

Uniform states mostly land where ``+-ddq_max`` is the active bound (region 4 of Fig. 3),
so a uniform campaign says little about the other terms of Algorithm 3. The states of a
parameter set are drawn instead from these strata, each getting a share of the ``n``
states (:data:`STRATUM_WEIGHTS`):

* ``ub_position``, ``ub_velocity``, ``ub_viability``, ``ub_acceleration``: viable states
  (eq. (10)) whose *upper* bound is set by that term of Algorithm 3 (position (13),
  velocity (23), viability (24), acceleration limit; the per-constraint bounds of
  :func:`core.acc_bounds_with_info`);
* ``lb_position`` ... ``lb_acceleration``: the same for the *lower* bound;
* ``vc_boundary``: ``dq`` exactly on, or just inside, ``dq = max_viable_velocity(q)``
  (eq. (8)) or ``min_viable_velocity(q)`` (eq. (9)), where the exact interval shrinks to a
  point and, outside condition (11), where ``V`` and ``Vc`` differ;
* ``velocity_limit``: ``|dq| = dq_max`` exactly;
* ``corner``: ``q`` at a position limit with ``dq = 0``, and viable states near it;
* ``outside``: a few states just outside ``V`` (beyond the ``Vc`` boundary, the velocity
  limit or a position limit), which every oracle must call infeasible.

Candidates come from three generators (uniform in the box ``F``; near a position limit, in
coordinates scaled by ``h = ddq_max dt^2`` and ``h / dt``, where the position term of
Algorithm 1 can be active at all; near the ``Vc`` boundary), and each stratum takes the
first candidates that satisfy its predicate (rejection), so the result depends only on the
generator's seed. A stratum that the limits leave empty (Fig. 3: "in some cases certain
regions may vanish") passes its share on to the others; counts are reported per stratum.

The per-set seed is derived from ``(seed, set name)`` with SHA-256, so adding or removing a
set does not change the states of the others.

A jerk set's states ``(q, dq, ddq_prev)`` and strata are
:mod:`verify.models.jerk_limited.sampler`'s; the set's model picks its sampler.

For a robust set the states are measured ones and every stratum is mapped to the robust
kernel of :mod:`verify.sets.viability`: the active terms are those of
:func:`core.robust_acc_bounds`,
``vc_boundary`` is the boundary (8)-(9) with the braking ``ddq_max - E`` shifted by the
errors, ``velocity_limit`` is ``|dq| = dq_max - edq``, the exact corners are
``(q_max - eq, -edq)`` and ``(q_min + eq, edq)`` (whose boxes touch ``(q_max, 0)`` and
``(q_min, 0)``), and ``outside`` lies beyond these.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from core import Constraint
from verify.sets import viability as viability_set
from verify.sets.definition import ParameterSet

#: The values of one state this sampler draws (the nominal and robust models' states).
STATE_NAMES = ("q", "dq")
#: Stratum name -> relative share of the states of a parameter set. With fewer states than
#: strata, those listed first get one each.
STRATUM_WEIGHTS: dict[str, float] = {
    "vc_boundary": 2.0,
    "corner": 1.0,
    "outside": 0.5,
    "velocity_limit": 1.0,
    "ub_position": 1.0,
    "lb_position": 1.0,
    "ub_viability": 1.0,
    "lb_viability": 1.0,
    "ub_velocity": 1.0,
    "lb_velocity": 1.0,
    "ub_acceleration": 1.0,
    "lb_acceleration": 1.0,
}
#: Strata in the order states are listed (and, for small ``n``, served first).
STRATA: tuple[str, ...] = tuple(STRATUM_WEIGHTS)

#: Candidates drawn per generator and round, and the number of rounds before a stratum
#: that is still short is declared (partly) empty.
BATCH = 4096
MAX_ROUNDS = 8

#: Bumped whenever the sampling changes, so that --resume refuses an old store.
SAMPLER_VERSION = 2


@dataclass(frozen=True)
class StateSample:
    """The states of one parameter set, in stratum order.

    Attributes:
        params: The parameter set.
        values: One array of shape ``(n,)`` per value of the model's state
            (:attr:`verify.models.base.BoundsModel.state_names`, in that order), e.g.
            ``q`` [rad] and ``dq`` [rad/s]; each is also an attribute (``sample.q``).
        stratum: Stratum name of each state (see the module docstring).
        region: Fig. 3 region of the upper bound (:class:`core.paper.Region` value) of each
            state, or the model's own region index.
        strata: The strata the sample draws from, in order.
    """

    params: ParameterSet
    values: dict[str, np.ndarray]
    stratum: tuple[str, ...]
    region: np.ndarray
    strata: tuple[str, ...] = STRATA

    def __getattr__(self, name: str) -> np.ndarray:
        if name.startswith("__") or name == "values":
            raise AttributeError(name)
        try:
            return self.values[name]
        except KeyError:
            raise AttributeError(f"the states hold {tuple(self.values)}, not {name!r}") from None

    def __len__(self) -> int:
        return next(iter(self.values.values())).size

    def state(self, i: int) -> tuple[float, ...]:
        """The values of state ``i``, in the model's order."""
        return tuple(float(v[i]) for v in self.values.values())

    def counts(self) -> dict[str, int]:
        """Number of states per stratum (every stratum listed, empty ones with 0)."""
        counts = dict.fromkeys(self.strata, 0)
        for name in self.stratum:
            counts[name] += 1
        return counts


def set_seed(seed: int, name: str) -> np.random.SeedSequence:
    """Seed of one parameter set, stable under adding or removing other sets."""
    digest = hashlib.sha256(name.encode("utf-8")).digest()
    return np.random.SeedSequence([int(seed) & (2**64 - 1), int.from_bytes(digest[:8], "little")])


def allocate(n: int, weights: dict[str, float]) -> dict[str, int]:
    """Split ``n`` into integer shares proportional to ``weights`` (largest remainder).

    Ties in the remainder go to the name listed first, so the split is deterministic.
    """
    names = list(weights)
    total = sum(weights.values())
    if n <= 0 or total <= 0:
        return dict.fromkeys(names, 0)
    exact = {name: n * w / total for name, w in weights.items()}
    shares = {name: int(exact[name]) for name in names}
    left = n - sum(shares.values())
    order = sorted(names, key=lambda name: (-(exact[name] - shares[name]), names.index(name)))
    for name in order[:left]:
        shares[name] += 1
    return shares


def allocate_capped(n: int, weights: dict[str, float], supply: dict[str, int]) -> dict[str, int]:
    """:func:`allocate` with at most ``supply[name]`` for each name, and one for each first.

    The shortfall of a stratum that has too few states goes to the others in proportion to
    their weights, until ``n`` is reached or every stratum is exhausted.
    """
    shares = dict.fromkeys(weights, 0)
    left = n
    # Every stratum that has states gets one first (if n allows): a small campaign still
    # visits them all.
    for name in weights:
        if left > 0 and supply.get(name, 0) > 0 and weights[name] > 0:
            shares[name] = 1
            left -= 1
    open_names = [name for name in weights if supply.get(name, 0) > 0 and weights[name] > 0]
    while left > 0 and open_names:
        extra = allocate(left, {name: weights[name] for name in open_names})
        for name in open_names:
            take = min(extra[name], supply[name] - shares[name])
            shares[name] += take
            left -= take
        open_names = [name for name in open_names if shares[name] < supply[name]]
    return shares


class _Candidates:
    """Candidate generators for one parameter set (all arrays 1-D, one joint)."""

    def __init__(self, params: ParameterSet, rng: np.random.Generator) -> None:
        self.p = params
        self.q_lo, self.q_hi, self.cap = viability_set.measured_box(params)
        self.rng = rng
        self.h = params.ddq_max * params.dt**2  # position scale of one step
        self.v = params.ddq_max * params.dt  # velocity scale of one step

    def uniform_box(self, n: int):
        rng = self.rng
        return rng.uniform(self.q_lo, self.q_hi, n), rng.uniform(-self.cap, self.cap, n)

    def near_limit(self, n: int):
        """States within a few steps of a position limit, the only place (13) can be active."""
        rng = self.rng
        distance = rng.uniform(0.0, min(4.0 * self.h, self.q_hi - self.q_lo), n)
        # velocity toward the limit, within the velocity box
        toward = rng.uniform(-min(self.v, self.cap), min(3.0 * self.v, self.cap), n)
        upper = rng.random(n) < 0.5
        q = np.where(upper, self.q_hi - distance, self.q_lo + distance)
        dq = np.where(upper, toward, -toward)
        return q, dq

    def near_boundary(self, n: int):
        """States on or just inside the boundary of ``Vc``, eqs. (8)-(9)."""
        p, rng = self.p, self.rng
        q = rng.uniform(self.q_lo, self.q_hi, n)
        upper = rng.random(n) < 0.5
        edge = np.where(upper, viability_set.upper_edge(q, p), viability_set.lower_edge(q, p))
        edge = np.clip(edge, -self.cap, self.cap)
        # gap: 0 for a quarter of the states, else log-uniform in [1e-9, 1e-1] dq_max
        gap = p.dq_max * 10.0 ** rng.uniform(-9.0, -1.0, n)
        gap = np.where(rng.random(n) < 0.25, 0.0, gap)
        dq = np.where(upper, edge - gap, edge + gap)
        return q, dq

    def pool(self):
        """One round of candidates and the generator of each (0 box, 1 limit, 2 boundary)."""
        parts = [g(BATCH) for g in (self.uniform_box, self.near_limit, self.near_boundary)]
        q = np.concatenate([part[0] for part in parts])
        dq = np.concatenate([part[1] for part in parts])
        source = np.repeat(np.arange(len(parts)), BATCH)
        return q, dq, source


def _rejection_predicates(params: ParameterSet, q: np.ndarray, dq: np.ndarray, source):
    """Predicate of each rejection stratum on candidate states (1-D arrays).

    The active-bound strata take candidates of every generator (uniform ones come first in
    a pool); ``vc_boundary`` only those of the boundary generator and ``corner`` only those
    of the near-limit generator, so that they get states really close to the boundary.
    """
    viable = viability_set.is_viable(q, dq, params)
    info = viability_set.closed_form_info(q, dq, params)
    upper = info.active_upper[:, 0]
    lower = info.active_lower[:, 0]
    predicates = {}
    for side, active in (("ub", upper), ("lb", lower)):
        for constraint in Constraint:
            predicates[f"{side}_{constraint.name.lower()}"] = viable & (active == constraint)
    # On or inside the Vc boundary by at most 10 % of dq_max, where that boundary is the
    # viability curve (8)/(9) and not the velocity limit.
    vm = viability_set.upper_edge(q, params)
    vn = viability_set.lower_edge(q, params)
    q_lo, q_hi, cap = viability_set.measured_box(params)
    gap_up = vm - dq
    gap_down = dq - vn
    tol = 0.1 * params.dq_max
    predicates["vc_boundary"] = (
        viable
        & (source == 2)
        & (((gap_up <= tol) & (vm <= cap)) | ((gap_down <= tol) & (vn >= -cap)))
    )
    h = params.ddq_max * params.dt**2
    distance = np.minimum(q_hi - q, q - q_lo)
    predicates["corner"] = (
        viable & (source == 1) & (distance <= 2.0 * h) & (np.abs(dq) <= params.ddq_max * params.dt)
    )
    return predicates


def _velocity_limit_states(params: ParameterSet, rng: np.random.Generator, n: int):
    """``|dq| = dq_max`` (``dq_max - edq``) exactly, at positions where it is viable."""
    q_lo, q_hi, cap = viability_set.measured_box(params)
    q = rng.uniform(q_lo, q_hi, BATCH)
    dq = np.where(rng.random(BATCH) < 0.5, 1.0, -1.0) * cap
    keep = viability_set.is_viable(q, dq, params)
    return q[keep][:n], dq[keep][:n]


def _outside_states(params: ParameterSet, rng: np.random.Generator, n: int):
    """States outside ``V`` by a margin the oracles' tolerances cannot blur.

    Three kinds in turn, each toward a random side: beyond the ``Vc`` boundary (8)/(9) by a
    position margin ``m`` (the state would need ``m`` more room to stop; where that
    boundary is the velocity limit, beyond it by ``m / dt``), beyond the velocity limit by
    ``m / dt``, and beyond a position limit by ``m`` at rest. ``m`` is 1 % to 10 % of
    ``min(ddq_max dt^2, q_max - q_min)``, and at least 1e-4 rad. Every state is outside
    ``Vc`` (checked), hence outside ``V``. For a robust set, the same beyond the robust
    kernel in measured coordinates (:mod:`verify.sets.viability`): braking ``ddq_max - E``, the
    velocity limit ``dq_max - edq``, the positions ``q_min + eq`` and ``q_max - eq``.
    """
    p = params
    q_lo, q_hi, cap = viability_set.measured_box(p)
    edq = viability_set.state_errors(p).dq
    scale = min(p.ddq_max * p.dt**2, q_hi - q_lo)
    qs, dqs = [], []
    for i in range(n):
        margin = max(scale * rng.uniform(0.01, 0.1), 1e-4)
        sign = 1.0 if rng.random() < 0.5 else -1.0
        kind = i % 3
        if kind == 0:
            q = rng.uniform(q_lo, q_hi)
            room = (q_hi - q) if sign > 0 else (q - q_lo)
            dq = sign * (float(np.sqrt(2.0 * viability_set.braking(p) * (room + margin))) - edq)
            if abs(dq) > cap:
                dq = sign * (cap + margin / p.dt)
        elif kind == 1:
            q = rng.uniform(q_lo, q_hi)
            dq = sign * (cap + margin / p.dt)
        else:
            q = q_hi + margin if sign > 0 else q_lo - margin
            dq = 0.0
        qs.append(q)
        dqs.append(dq)
    q_out = np.array(qs, dtype=float)
    dq_out = np.array(dqs, dtype=float)
    if q_out.size and viability_set.is_viable(q_out, dq_out, p).any():
        raise AssertionError(f"{p.name}: an 'outside' state is viable")  # pragma: no cover
    return q_out, dq_out


def _rejection_pools(params: ParameterSet, rng: np.random.Generator, want: dict[str, int]):
    """Candidates of every rejection stratum, at least ``want[s]`` each where possible."""
    candidates = _Candidates(params, rng)
    found_q: dict[str, list[np.ndarray]] = {s: [] for s in want}
    found_dq: dict[str, list[np.ndarray]] = {s: [] for s in want}
    have = dict.fromkeys(want, 0)
    for _ in range(MAX_ROUNDS):
        if all(have[s] >= want[s] for s in want):
            break
        q, dq, source = candidates.pool()
        predicates = _rejection_predicates(params, q, dq, source)
        for s in want:
            hit = predicates[s]
            found_q[s].append(q[hit])
            found_dq[s].append(dq[hit])
            have[s] += int(np.count_nonzero(hit))
    join = lambda parts: np.concatenate(parts) if parts else np.empty(0)  # noqa: E731
    return {s: (join(found_q[s]), join(found_dq[s])) for s in want}


def _take_distinct(n: int, pools: dict[str, tuple[np.ndarray, np.ndarray]]):
    """Each stratum's share from its pool, in pool order, never the same state twice.

    A candidate can satisfy several predicates (a state may have the viability term active
    on the upper side and the velocity term on the lower side); it goes to the first
    stratum that takes it, and what a stratum then lacks is spread over the others.
    """
    used: set[tuple[float, float]] = set()
    taken: dict[str, list[tuple[float, float]]] = {s: [] for s in STRATA}
    cursor = dict.fromkeys(STRATA, 0)

    def take(s: str, k: int) -> int:
        q, dq = pools[s]
        got = 0
        while got < k and cursor[s] < q.size:
            state = (float(q[cursor[s]]), float(dq[cursor[s]]))
            cursor[s] += 1
            if state not in used:
                used.add(state)
                taken[s].append(state)
                got += 1
        return got

    supply = {s: pools[s][0].size for s in STRATA}
    shares = allocate_capped(n, STRATUM_WEIGHTS, supply)
    left = n - sum(take(s, shares[s]) for s in STRATA)
    while left > 0:
        open_strata = [s for s in STRATA if cursor[s] < pools[s][0].size]
        if not open_strata:
            break
        extra = allocate(left, {s: STRATUM_WEIGHTS[s] for s in open_strata})
        left -= sum(take(s, extra[s]) for s in open_strata)
    return taken


def sample_states(params: ParameterSet, n: int, seed: int = 0) -> StateSample:
    """``n`` states of ``params``, stratified as in the module docstring; deterministic.

    Fewer than ``n`` states are returned only if every stratum is exhausted, which takes
    limits for which almost no state is viable.
    """
    model = params.model
    if model.state_names != STATE_NAMES:
        raise ValueError(
            f"parameter set {params.name!r} is a {model.name} set: its states are "
            f"{model.state_names}, sampled by its model (verify.models.base.BoundsModel.sample)"
        )
    if n < 0:
        raise ValueError(f"number of states must be >= 0, got {n}")
    # One child generator per use, so that no stratum's states depend on another's draws.
    pool_seed, velocity_seed, outside_seed = set_seed(seed, params.name).spawn(3)
    first = allocate(n, STRATUM_WEIGHTS)
    rejection = [s for s in STRATA if s not in ("velocity_limit", "outside")]
    # Redistribution can raise a share; ask each pool for twice its first share.
    pools = _rejection_pools(
        params, np.random.default_rng(pool_seed), {s: 2 * first[s] for s in rejection}
    )
    corner_q, corner_dq = pools["corner"]
    # Exact corners first: the measured states whose box touches (q_max, 0) and (q_min, 0).
    q_lo, q_hi, _ = viability_set.measured_box(params)
    edq = viability_set.state_errors(params).dq
    pools["corner"] = (
        np.concatenate([[q_hi, q_lo], corner_q]),
        np.concatenate([[-edq, edq], corner_dq]),
    )
    pools["velocity_limit"] = _velocity_limit_states(
        params, np.random.default_rng(velocity_seed), n
    )
    pools["outside"] = _outside_states(
        params, np.random.default_rng(outside_seed), max(first["outside"], 1) if n else 0
    )
    taken = _take_distinct(n, pools)
    labels = [s for s in STRATA for _ in taken[s]]
    q = np.array([state[0] for s in STRATA for state in taken[s]], dtype=float)
    dq = np.array([state[1] for s in STRATA for state in taken[s]], dtype=float)
    region = viability_set.upper_bound_region(q, dq, params)
    return StateSample(params, {"q": q, "dq": dq}, tuple(labels), np.asarray(region, dtype=int))
