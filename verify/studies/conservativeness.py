"""How much of the exact interval each heuristic admits, and how much it admits beyond it.

On states sampled in ``Vc`` the exact interval ``E = [lb, ub]`` is Algorithm 3 at the
controller's step (:func:`core.acc_bounds`); a heuristic gives ``B = [lb_h, ub_h]``
(empty when ``lb_h > ub_h``: the incompatible bounds the paper points out for eq. (2)).
Per method, over the states:

* ``admitted``: mean of ``|B ∩ E| / |E|`` (1 where ``E`` is one point inside ``B``): the
  share of the safe accelerations that the heuristic lets the controller use;
* ``excess_mean``, ``excess_max``: mean and largest ``|B \\ E|`` in rad/s^2, the length of
  the heuristic's interval outside the exact one;
* ``unsafe``: share of states where ``|B \\ E| > tol`` (``tol = 1e-9 ddq_max``): the
  heuristic admits an acceleration from which no feasible future exists;
* ``empty``: share of states where the heuristic's bounds are incompatible.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from core import (
    ConditionWarning,
    JointLimits,
    acc_bounds,
    braking_distance_acc_bounds,
    is_viable,
    naive_acc_bounds,
)
from verify.artifacts.conservativeness import ConservativenessStudy, MethodConservativeness
from verify.claims import paper as paper_claims
from verify.sets.definition import ParameterSet
from verify.store import CampaignStore

#: Methods compared with the exact interval: (name, function, time-step multiple).
METHODS = (
    ("naive", naive_acc_bounds, 1),
    ("naive_x2", naive_acc_bounds, 2),
    ("naive_x5", naive_acc_bounds, 5),
    ("naive_x20", naive_acc_bounds, 20),
    ("braking", braking_distance_acc_bounds, 1),
    ("viability_x2", acc_bounds, 2),
    ("viability_x5", acc_bounds, 5),
    ("viability_x20", acc_bounds, 20),
)
#: The parameter sets of the comparison.
SETS = (paper_claims.FIG3, paper_claims.FIG4)
SAMPLES = 100_000
QUICK_SAMPLES = 20_000
SEED = 2018


def sample_viable(limits: JointLimits, n: int, seed: int = SEED) -> tuple[np.ndarray, np.ndarray]:
    """``n`` states uniform in ``Vc`` (eq. (10)) of a one-joint ``limits``, by rejection."""
    rng = np.random.default_rng(seed)
    qs, dqs, have = [], [], 0
    while have < n:
        q = rng.uniform(limits.q_min[0], limits.q_max[0], 4 * n)
        dq = rng.uniform(-limits.dq_max[0], limits.dq_max[0], 4 * n)
        keep = is_viable(q[:, None], dq[:, None], limits)[:, 0]
        qs.append(q[keep])
        dqs.append(dq[keep])
        have += int(keep.sum())
    return np.concatenate(qs)[:n], np.concatenate(dqs)[:n]


def interval_overlap(exact_lb, exact_ub, lb, ub, tol: float) -> dict[str, np.ndarray]:
    """Per state: admitted share of the exact interval, length outside it, empty flags."""
    exact_lb, exact_ub, lb, ub = (np.asarray(x, dtype=float) for x in (exact_lb, exact_ub, lb, ub))
    empty = ~(lb <= ub)
    width = np.where(empty, 0.0, ub - lb)
    inside = np.clip(np.minimum(ub, exact_ub) - np.maximum(lb, exact_lb), 0.0, None)
    inside = np.where(empty, 0.0, inside)
    exact_width = exact_ub - exact_lb
    point_inside = (~empty) & (lb <= exact_lb + tol) & (ub >= exact_ub - tol)
    admitted = np.where(
        exact_width > tol, inside / np.where(exact_width > tol, exact_width, 1.0), point_inside
    )
    outside = np.clip(width - inside, 0.0, None)
    return {"admitted": admitted.astype(float), "outside": outside, "empty": empty}


def compare(limits: JointLimits, dt: float, q, dq) -> dict[str, dict]:
    """The statistics of the module docstring, per method of :data:`METHODS`."""
    q, dq = np.asarray(q, dtype=float)[:, None], np.asarray(dq, dtype=float)[:, None]
    exact_lb, exact_ub = acc_bounds(q, dq, limits, dt)
    tol = 1e-9 * float(limits.ddq_max[0])
    results = {}
    for name, function, multiple in METHODS:
        with warnings.catch_warnings():  # at k dt outside (11) on purpose: the comparison
            warnings.simplefilter("ignore", ConditionWarning)
            lb, ub = function(q, dq, limits, multiple * dt)
        o = interval_overlap(exact_lb[:, 0], exact_ub[:, 0], lb[:, 0], ub[:, 0], tol)
        results[name] = {
            "bounds_dt": multiple * dt,
            "n_states": int(q.shape[0]),
            "admitted": float(o["admitted"].mean()),
            "admitted_min": float(o["admitted"].min()),
            "excess_mean": float(o["outside"].mean()),
            "excess_max": float(o["outside"].max()),
            "unsafe": float(np.mean(o["outside"] > tol)),
            "empty": float(o["empty"].mean()),
        }
    return results


def compare_typed(params: ParameterSet, q, dq) -> dict[str, MethodConservativeness]:
    """:func:`compare` on one parameter set, as the artifact's records."""
    return {
        name: MethodConservativeness(**values)
        for name, values in compare(params.limits, params.dt, q, dq).items()
    }


def certification_states(store: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The distinct states of the :data:`SETS` in a campaign's store, by set."""
    states = {}
    with CampaignStore(store) as campaign:
        for params in SETS:
            rows = {
                r.state_index: (r.state["q"], r.state["dq"]) for r in campaign.rows(params.name)
            }
            if rows:
                q, dq = zip(*(rows[i] for i in sorted(rows)), strict=True)
                states[params.name] = (np.array(q), np.array(dq))
    return states


def run_conservativeness_study(quick: bool = False, store: Path | None = None):
    """Per source (uniform in ``Vc``; the campaign's stratified states if ``store`` is given)
    and set, the statistics of the module docstring."""
    n = QUICK_SAMPLES if quick else SAMPLES
    sources: dict[str, dict[str, dict[str, MethodConservativeness]]] = {"uniform in Vc": {}}
    for params in SETS:
        q, dq = sample_viable(params.limits, n)
        sources["uniform in Vc"][params.name] = compare_typed(params, q, dq)
    stored = certification_states(store) if store is not None and store.is_file() else {}
    if stored:
        stratified = sources.setdefault("certification states (stratified)", {})
        for params in SETS:
            if params.name not in stored:
                continue
            q, dq = stored[params.name]
            keep = is_viable(q[:, None], dq[:, None], params.limits)[:, 0]
            if keep.any():
                stratified[params.name] = compare_typed(params, q[keep], dq[keep])
    return ConservativenessStudy(quick=quick, samples=n, sources=sources)
