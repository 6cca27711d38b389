"""Fig. 5 with robust bounds: the elbow's limit kept against the drift of the held torque.

The task-space scenario (:mod:`controllers.scenarios.task_space`) holds the torque over each
control step, so the applied acceleration drifts away from the commanded one within the step
(:mod:`controllers.robust.torque_drift`). The robust methods ``robust_viability`` and
``robust_viability_x2`` give the QP the robust bounds (:func:`core.robust_acc_bounds`)
against that drift, with the acceleration error bound

    E(q, dq) = dt J(q, dq) + R,

computed at every step from the measured state over every command in Algorithm 4's
acceleration box (which contains the bounds the QP gets), ``R`` the searched second-order
remainder (:data:`DRIFT_BUDGET`, times the margin; estimated, not proved). Choices, from the
measurements this module reports:

* per step, not offline: the single box-wide worst case (``offline_bound``) exceeds the
  braking capability of every joint but the last two wrist joints, the elbow's included
  (about 40 rad/s^2 against 30): no robust kernel would protect the elbow. Along the run its
  per-step ``E`` stays below 8 rad/s^2 (``drift_bound_max``), well inside its kernel;
* joints whose per-step ``E`` leaves them without a robust kernel (``right_e0`` while it
  moves fast) keep the largest error the core accepts
  (:func:`controllers.robust.providers.admissible_errors`); the steps are counted per joint
  (``lowered_error_steps``), and the drift measured on the simulated steps is compared
  with the ``E`` actually used (``measured_drift_ratio_max``, at most 1 where the error
  model held);
* ``E`` is the drift over one control step; ``_x2`` computes the bounds with ``2 dt`` as
  the paper's trick: more conservative, but outside the derivation, which takes the step
  to be the bounds' time step;
* the robust bounds hold a joint at rest about ``E dt_b^2 / 2`` short of its limit (their
  position margin against an error ``-E``, ``dt_b`` the bounds' time step): the elbow never
  touches its limit, so its impact velocity is ``None``; ``elbow_gap`` is its closest
  approach and ``elbow_margin`` that margin at the last step.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import pinocchio as pin

import core

from ..robot import arm_joint_names
from ..robust.drift_search import SearchBudget
from ..robust.providers import admissible_errors
from ..robust.torque_drift import (
    MARGIN,
    SPEED_BANDS,
    DriftEstimate,
    HeldTorqueDrift,
    cached_drift_estimate,
)
from .outputs import TaskSpaceRun, format_number


class RobustSetup(Protocol):
    """What these measurements need of a
    :class:`~controllers.scenarios.task_space.TaskSpaceScenario` (named structurally, so that
    the scenario module can call this one without a cycle)."""

    @property
    def model(self) -> pin.Model: ...

    @property
    def limits(self) -> core.JointLimits: ...

    @property
    def dt(self) -> float: ...

    @property
    def elbow(self) -> int: ...

    @property
    def held_torque_drift(self) -> DriftEstimate: ...


#: The robust methods of the scenario (names starting with ``robust``).
ROBUST_METHODS = ("robust_viability_x2", "robust_viability")
#: The search of the drift estimate (:mod:`controllers.robust.drift_search`), full and quick.
DRIFT_BUDGET = SearchBudget(points=20_000, starts=8, evaluations=2_000)
QUICK_DRIFT_BUDGET = SearchBudget(points=2_000, starts=1, evaluations=600)


def drift_estimate(
    model: pin.Model, ddq_lb, ddq_ub, dt: float, quick: bool, seed: int, cache_dir=None
) -> tuple[DriftEstimate, bool]:
    """The drift estimate over the acceleration box, through the on-disk cache."""
    budget = QUICK_DRIFT_BUDGET if quick else DRIFT_BUDGET
    return cached_drift_estimate(model, ddq_lb, ddq_ub, dt, budget, seed, cache_dir)


def drift_errors(model: pin.Model, estimate: DriftEstimate):
    """The error model of the robust methods: ``(q, dq) -> ErrorBounds(ddq=E(q, dq))``."""
    drift = HeldTorqueDrift(model, estimate)
    return lambda q, dq: core.ErrorBounds(ddq=drift(q, dq))


def _by_name(values) -> dict:
    return dict(zip(arm_joint_names("right"), np.asarray(values).tolist(), strict=True))


def measured_drift(scenario: RobustSetup, run: TaskSpaceRun) -> np.ndarray:
    """Per step and joint, ``max |aba(q(t), dq(t), tau_k) - ddq_k|`` over the step's
    sub-step instants (both ends included): the drift that actually occurred."""
    model, trajectory = scenario.model, run.trajectory
    data = model.createData()
    m = (len(trajectory.q_sub) - 1) // (len(trajectory.q) - 1)
    drift = np.empty((len(run.steps), model.nv))
    for k, step in enumerate(run.steps):
        states = zip(
            trajectory.q_sub[k * m : (k + 1) * m + 1],
            trajectory.dq_sub[k * m : (k + 1) * m + 1],
            strict=True,
        )
        tau = trajectory.tau[k]
        accelerations = np.array([pin.aba(model, data, q, dq, tau).copy() for q, dq in states])
        drift[k] = np.abs(accelerations - step.ddq).max(axis=0)
    return drift


def robust_metrics(scenario: RobustSetup, run: TaskSpaceRun) -> dict:
    """For a robust method, per joint: the largest ``E(q, dq)`` of the run
    (``drift_bound_max``), the largest the bounds used (``acc_error_max``), the steps where it
    was lowered, the measured drift and its ratio to the ``E`` used; and the elbow's margin
    (module docstring). Empty for the other methods."""
    if run.steps[0].acc_error is None:
        return {}
    drift, trajectory = HeldTorqueDrift(scenario.model, scenario.held_torque_drift), run.trajectory
    requested = np.array([drift(q, dq) for q, dq in zip(trajectory.q, trajectory.dq, strict=True)])
    used = np.array([step.acc_error for step in run.steps])
    lowered = np.array([step.lowered for step in run.steps])
    measured = measured_drift(scenario, run)
    ratio = np.divide(measured, used, out=np.full_like(used, np.inf), where=used > 0.0)
    ratio[(measured == 0.0) & (used == 0.0)] = 0.0
    return {
        "drift_bound_max": _by_name(requested.max(axis=0)),
        "acc_error_max": _by_name(used.max(axis=0)),
        "lowered_error_steps": _by_name(lowered.sum(axis=0)),
        "elbow_margin": float(used[-1, scenario.elbow]) * run.bounds_dt**2 / 2.0,
        "measured_drift_max": _by_name(measured.max(axis=0)),
        "measured_drift_ratio_max": _by_name(ratio.max(axis=0)),
    }


def drift_summary(scenario: RobustSetup, from_cache: bool) -> dict:
    """The drift estimate per joint by name (``from_cache``: read from the on-disk cache), the
    braking capabilities and, per joint, whether a robust kernel exists for the box-wide
    (offline) ``E`` (decided by the core)."""
    estimate, limits = scenario.held_torque_drift, scenario.limits
    offline = estimate.offline_bound
    middle = 0.5 * (limits.q_min + limits.q_max)
    _, missing = admissible_errors(
        limits, scenario.dt, core.ErrorBounds(ddq=offline), middle, np.zeros_like(middle)
    )
    return {
        "model": "per step: E(q, dq) = dt max_box |c + D ddq| + R (controllers.torque_drift)",
        "margin": MARGIN,
        "remainder_bound": _by_name(estimate.remainder_bound),
        "speed_bands": list(SPEED_BANDS),
        "remainder_bound_by_speed": _by_name(estimate.remainder_bounds.T.tolist()),
        "first_order_box_wide": _by_name(estimate.first_order),
        "offline_bound": _by_name(offline),
        "braking_capability": _by_name(np.minimum(-np.asarray(limits.ddq_min), limits.ddq_max)),
        "offline_kernel_exists": _by_name(~missing),
        "search": {
            "points": estimate.budget.points,
            "starts": estimate.budget.starts,
            "evaluations_per_start": estimate.budget.evaluations,
            "evaluations": estimate.evaluations,
        },
        "seed": estimate.seed,
        "seconds": estimate.seconds,
        "from_cache": from_cache,
    }


def format_drift(summary: dict) -> list[str]:
    """Per joint: the drift bounds, the braking capability, the robust kernel's existence,
    and for each robust method the per-step bound, its lowered steps and the elbow gap."""
    drift = summary["drift"]
    names = list(drift["braking_capability"])
    by_speed = drift["remainder_bound_by_speed"]
    lines = [
        f"held-torque drift E [rad/s^2], searched ({drift['search']['evaluations']} steps), "
        f"{drift['seconds']:.1f} s{' (cached)' if drift['from_cache'] else ''}, "
        f"margin {drift['margin']:g}",
        f"{'':<34}" + "".join(f"{name:>10}" for name in names),
    ]
    table = {
        "first order, box-wide": drift["first_order_box_wide"],
        **{
            f"R, |dq| <= {band:g} dq_max": {n: r[k] for n, r in by_speed.items()}
            for k, band in enumerate(drift["speed_bands"][:-1])
        },
        "remainder bound R": drift["remainder_bound"],
        "offline E": drift["offline_bound"],
        "braking capability": drift["braking_capability"],
    }
    robust = {name: m for name, m in summary["methods"].items() if "drift_bound_max" in m}
    for method, m in robust.items():
        table[f"{method} max E(q,dq)"] = m["drift_bound_max"]
        table[f"{method} measured/E"] = m["measured_drift_ratio_max"]
    for label, row in table.items():
        lines.append(f"{label:<34}" + "".join(f"{row[name]:>10.3g}" for name in names))
    kernel = drift["offline_kernel_exists"]
    lines.append(f"{'offline kernel exists':<34}" + "".join(f"{kernel[n]!s:>10}" for n in names))
    for method, m in robust.items():
        steps = m["lowered_error_steps"]
        lines.append(f"{method + ' lowered steps':<34}" + "".join(f"{steps[n]:>10}" for n in names))
        lines.append(
            f"{method}: elbow gap {m['elbow_gap']:.3g} rad (margin E dt_b^2/2 at the end "
            f"{m['elbow_margin']:.3g}), impact {format_number(m['elbow_impact_velocity'], '.3g')}"
        )
    return lines
