"""Benchmarks of the horizon oracles on the Fig. 4 parameter set: Ipopt against SOCP."""

from __future__ import annotations

from verify.oracles import build_oracle
from verify.sampling.strata import sample_states
from verify.sets.config_file import paper_parameter_sets

from .entries import Entry
from .timing import Timing, measure


def _fig4():
    return next(p for p in paper_parameter_sets() if p.name == "fig4")


def _per_state(name: str, states, **options) -> Timing:
    """Time one oracle over a fixed list of states (4 solves each: inner/outer, max/min)."""
    oracle = build_oracle(name, _fig4(), **options)
    return measure(lambda: [oracle.solve(q, dq) for q, dq in states], repeats=3, min_time=0.0)


def _states(quick: bool):
    sample = sample_states(_fig4(), 8 if quick else 40, seed=0)
    return list(zip(sample.q.tolist(), sample.dq.tolist(), strict=True))


def _entry(name: str, other: str, quick: bool) -> Entry:
    states = _states(quick)
    timing = _per_state(name, states)
    baseline = _per_state(other, states)
    params = _fig4()
    return Entry(
        f"oracle_{name}",
        f"{name} horizon oracle, Fig. 4 set, N = N* = {params.stopping_steps}, "
        f"{len(states)} stratified states (4 solves each)",
        timing,
        len(states),
        "state",
        f"{other} horizon oracle on the same states",
        baseline,
        len(states),
        extra={"states_per_second": len(states) / timing.median, "solves_per_state": 4},
    )


def oracle_ipopt(quick: bool = False) -> Entry:
    return _entry("ipopt", "socp", quick)


def oracle_socp(quick: bool = False) -> Entry:
    return _entry("socp", "ipopt", quick)


def horizon_scaling(name: str, quick: bool = False) -> dict:
    """Seconds per state of oracle ``name`` against the horizon length N (Fig. 4 set)."""
    states = _states(True)[:4]
    n_star = _fig4().stopping_steps
    horizons = [5, n_star, 2 * n_star] if quick else [5, 10, n_star, 2 * n_star, 4 * n_star]
    points = [
        {"N": n, "median": _per_state(name, states, n_steps=n).median / len(states)}
        for n in horizons
    ]
    return {"parameter_set": "fig4", "oracle": name, "N_star": n_star, "points": points}


def ipopt_horizon_scaling(quick: bool = False) -> dict:
    return horizon_scaling("ipopt", quick)


def socp_horizon_scaling(quick: bool = False) -> dict:
    return horizon_scaling("socp", quick)
