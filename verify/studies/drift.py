"""The held-torque drift bound of Fig. 5 against an adversarial search of ``drift / E``.

The robust methods of Fig. 5 rest on the per-step bound ``E(q, dq) = dt J(q, dq) + R`` of
:mod:`controllers.torque_drift`, whose remainder ``R`` is searched, not proved. This study
tries to break it the way a hostile tester would, independently of the estimate: another
seed (:data:`SEED`), and the objective ``drift_i / E_i(q, dq)`` itself rather than the
remainder, maximised per joint over the Fig. 5 position, velocity and acceleration boxes by
the corner-biased random search plus Nelder-Mead of :mod:`controllers.drift_search`
(:data:`BUDGET`), once per speed band of the bound (initial velocities within each band's
fraction of the limits, :data:`controllers.torque_drift.SPEED_BANDS`), so that the smaller
remainder bound of slow steps is attacked on its own. The drift of each evaluation is read
at the RK4 sub-step instants (:func:`controllers.torque_drift.integrated_drift`); each
joint's worst point is then re-integrated by an adaptive solver (``scipy`` DOP853, ``rtol``
1e-12) and read at :data:`DENSE_INSTANTS` instants of the step, which also covers the
instants between sub-steps. A ratio below 1 on every joint means the search did not break
the bound.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from controllers.dynamics_simulation import TorqueSimulator
from controllers.robot import arm_joint_names
from controllers.robust.drift_search import SearchBudget, search
from controllers.robust.torque_drift import (
    MARGIN,
    N_SUBSTEPS,
    SPEED_BANDS,
    HeldTorqueDrift,
    drift_box,
    integrated_drift,
)
from controllers.scenarios.task_space import fig5_scenario
from verify.artifacts.drift_study import DriftStudy, JointDrift

#: Seed of the study's search (the estimate's is the scenario's seed, 0).
SEED = 20_181
BUDGET = SearchBudget(points=20_000, starts=3, evaluations=3_000)
QUICK_BUDGET = SearchBudget(points=1_000, starts=1, evaluations=300)
#: Instants of the step at which the adaptive solver's drift is read.
DENSE_INSTANTS = 201


def dense_drift(model: pin.Model, q, dq, ddq, dt: float) -> np.ndarray:
    """``max_t |aba(q(t), dq(t), tau) - ddq|`` with ``tau = rnea(q, dq, ddq)`` held, by DOP853
    (``rtol`` 1e-12) read at :data:`DENSE_INSTANTS` instants of ``[0, dt]``."""
    data, n = model.createData(), model.nv
    tau = pin.rnea(model, data, q, dq, ddq).copy()

    def flow(_, x):
        return np.concatenate([x[n:], pin.aba(model, data, x[:n], x[n:], tau)])

    times = np.linspace(0.0, dt, DENSE_INSTANTS)
    start = np.concatenate([q, dq])
    path = solve_ivp(flow, (0.0, dt), start, "DOP853", times, rtol=1e-12, atol=1e-12)
    drift = [pin.aba(model, data, x[:n], x[n:], tau) - ddq for x in path.y.T]
    return np.abs(np.array(drift)).max(axis=0)


def _budget_dict(budget: SearchBudget) -> dict[str, int]:
    return {"points": budget.points, "starts": budget.starts, "evaluations": budget.evaluations}


def run_drift_study(quick: bool, cache_dir=None, budget: SearchBudget | None = None) -> DriftStudy:
    """Search ``drift / E`` per joint against the Fig. 5 bound (``quick``: the quick scenario
    and :data:`QUICK_BUDGET`; ``budget`` overrides the search's)."""
    began = time.perf_counter()
    scenario = fig5_scenario(quick=quick, cache_dir=cache_dir)
    model, estimate = scenario.model, scenario.held_torque_drift
    bound = HeldTorqueDrift(model, estimate)
    simulator = TorqueSimulator(model, estimate.dt, N_SUBSTEPS)
    n = model.nv

    def ratio(x: np.ndarray) -> np.ndarray:
        q, dq, ddq = x[:n], x[n : 2 * n], x[2 * n :]
        return integrated_drift(simulator, q, dq, ddq).drift / bound(q, dq)

    budget = budget or (QUICK_BUDGET if quick else BUDGET)
    found = [
        search(ratio, *drift_box(model, estimate.ddq_lb, estimate.ddq_ub, speed), budget, SEED)
        for speed in SPEED_BANDS
    ]
    joints = {}
    for j, name in enumerate(arm_joint_names("right")):
        band = int(np.argmax([f.values[j] for f in found]))
        x = found[band].arguments[j]
        q, dq, ddq = x[:n], x[n : 2 * n], x[2 * n :]
        step, e = integrated_drift(simulator, q, dq, ddq), bound(q, dq)
        dense = dense_drift(model, q, dq, ddq, estimate.dt)
        joints[name] = JointDrift(
            speed_band=SPEED_BANDS[band],
            ratio=float(found[band].values[j]),
            dense_ratio=float(dense[j] / e[j]),
            drift=float(step.drift[j]),
            bound=float(e[j]),
            remainder=float(step.remainder[j]),
            remainder_bound=float(estimate.remainder_at(dq)[j]),
            q=q.tolist(),
            dq=dq.tolist(),
            ddq=ddq.tolist(),
        )
    return DriftStudy(
        quick=quick,
        margin=MARGIN,
        estimate_search=_budget_dict(estimate.budget),
        study_search=_budget_dict(budget),
        seed=SEED,
        joints=joints,
        seconds=time.perf_counter() - began,
    )


def format_drift_study(study: DriftStudy) -> str:
    """Per joint: the worst ratios, the drift and ``E`` there, the remainder and ``R``."""
    lines = [
        f"held-torque drift bound against a search of drift / E (margin {study.margin:g}, "
        f"seed {study.seed})",
        f"{'joint':<12}{'band':>6}{'ratio':>8}{'DOP853':>8}{'drift':>9}{'E':>9}"
        f"{'remainder':>11}{'R':>9}",
    ]
    for name, j in study.joints.items():
        lines.append(
            f"{name:<12}{j.speed_band:>6g}{j.ratio:>8.3f}{j.dense_ratio:>8.3f}{j.drift:>9.3f}{j.bound:>9.3f}"
            f"{j.remainder:>11.3f}{j.remainder_bound:>9.3f}"
        )
    return "\n".join(lines)
