"""How the truncated problem (4) converges with its horizon N, against Algorithm 3.

For the Fig. 3 and Fig. 4 sets, one state per region of Fig. 3 where a different upper bound
is active, the SOCP oracle solves (4) truncated at ``N = 1 .. 2 N*`` steps. The *inner*
value (terminal constraint ``dq_N = 0``) is a lower estimate of the true upper bound and the
*outer* one (no terminal constraint) an upper estimate; under (11) the inner value must
equal Algorithm 3's ``ub`` from ``N = N*`` on, and the outer value approach it from above
(``docs/design.md``, "bracketing (4)").
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from core import acc_bounds
from core.paper import Region
from verify.artifacts.horizon_study import HorizonSet, HorizonSolve, HorizonState, HorizonStudy
from verify.claims import paper as paper_claims
from verify.oracles import build_oracle
from verify.oracles.base import Oracle
from verify.sets.definition import ParameterSet
from verify.studies.regions import region_map

#: The regions whose representative state is studied, with the bound active there.
STUDY_REGIONS = (
    (Region.POSITION, "position (13)"),
    (Region.VELOCITY, "velocity (23)"),
    (Region.VIABILITY, "viability (24)"),
    (Region.ACCELERATION, "acceleration limit"),
)
#: The paper's parameter sets of the study.
STUDY_SETS = (paper_claims.FIG3, paper_claims.FIG4)
#: Horizons studied in a --quick run: at most this many values of N per set.
QUICK_HORIZONS = 12
#: The oracle of the study (exact conic form of the truncated (4)).
ORACLE = "socp"

OracleFactory = Callable[[ParameterSet, int], Oracle]


def horizons(n_star: int, quick: bool) -> list[int]:
    """N = 1 .. 2 N*; with ``quick`` at most :data:`QUICK_HORIZONS` of them, always with N*."""
    full = list(range(1, 2 * n_star + 1))
    if not quick or len(full) <= QUICK_HORIZONS:
        return full
    picked = np.unique(np.round(np.geomspace(1, 2 * n_star, QUICK_HORIZONS - 1)).astype(int))
    return sorted({*picked.tolist(), n_star, n_star + 1})


def representative_states(params: ParameterSet, resolution: int = 161) -> list[tuple]:
    """One ``(region, bound, q, dq)`` per region of :data:`STUDY_REGIONS`: the grid point
    nearest the region's centroid (coordinates scaled by the position range and ``dq_max``).
    Regions that the limits leave empty are skipped."""
    q, dq, region = region_map(params.limits, params.dt, resolution)
    grid_q, grid_dq = np.meshgrid(q, dq)
    states = []
    for value, label in STUDY_REGIONS:
        mask = region == value
        if not mask.any():
            continue
        pq, pdq = grid_q[mask] / (params.q_max - params.q_min), grid_dq[mask] / params.dq_max
        k = int(np.argmin((pq - pq.mean()) ** 2 + (pdq - pdq.mean()) ** 2))
        states.append((value.name.lower(), label, float(grid_q[mask][k]), float(grid_dq[mask][k])))
    return states


def _socp(params: ParameterSet, n_steps: int) -> Oracle:
    return build_oracle(ORACLE, params, n_steps=n_steps)


def _value(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def study_set(params: ParameterSet, quick: bool, factory: OracleFactory) -> HorizonSet:
    """Every (state, N) of one parameter set."""
    n_star = params.stopping_steps
    chosen = horizons(n_star, quick)
    states = representative_states(params)
    solves: list[list[HorizonSolve]] = [[] for _ in states]
    tolerance = None
    for n in chosen:
        oracle = factory(params, n)
        tolerance = tolerance if tolerance is not None else float(oracle.tolerance().value)
        for k, (_, _, q, dq) in enumerate(states):
            r = oracle.solve(q, dq)
            solves[k].append(
                HorizonSolve(
                    n, r.status, _value(r.ub), _value(r.ub_outer), _value(r.lb), _value(r.lb_outer)
                )
            )
    entries = []
    for (region, bound, q, dq), by_n in zip(states, solves, strict=True):
        lb, ub = acc_bounds(q, dq, params.limits, params.dt)
        entries.append(HorizonState(region, bound, q, dq, float(lb[0]), float(ub[0]), by_n))
    return HorizonSet(
        name=params.name,
        q_min=params.q_min,
        q_max=params.q_max,
        dq_max=params.dq_max,
        ddq_max=params.ddq_max,
        dt=params.dt,
        n_star=n_star,
        horizons=chosen,
        tolerance=tolerance,
        states=entries,
    )


def run_horizon_study(quick: bool = False, factory: OracleFactory | None = None) -> HorizonStudy:
    """The study of the module docstring (``factory(params, n)`` builds the oracle)."""
    start = time.perf_counter()
    sets = [study_set(params, quick, factory or _socp) for params in STUDY_SETS]
    return HorizonStudy(ORACLE, quick, sets, time.perf_counter() - start)
