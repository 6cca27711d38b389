"""Fig. 5: task-space torque control of the Baxter right arm (Section V-B).

The inverse-dynamics QP (33)-(34) moves the end effector (frame ``right_gripper``) to a
pose that drives the elbow ``right_e1`` toward its lower position limit (-0.05 rad), within
the acceleration bounds of each method (naive (2) and Algorithm 3, both with 2x the control
step as in the paper, naive with 20x, Algorithm 3 with 1x, the settling bounds beside it
and the braking-distance heuristic). The torque is held over each control step and the arm
simulated with :class:`~controllers.dynamics_simulation.TorqueSimulator` (RK4, 10 sub-steps).

Parameters are the paper's where it gives them: dt = 0.01 s, kp = 10, kd = 2 sqrt(kp),
w = 1e-3, acceleration bounds from Algorithm 4 with N = 1e6 samples. Choices the paper
leaves open, made here:

* poses: the desired configuration ``Q_DESIRED`` has the elbow at -0.13 rad, beyond its
  lower limit; ``H_d`` is its forward kinematics and it is also the postural reference
  ``q_r``. The arm starts at rest at ``Q0``, elbow bent (0.8 rad). The target is thus not
  exactly reachable: the elbow is pushed onto its limit and the other joints get the end
  effector as close as they can (``final_ee_error``). Both configurations were picked among
  random ones for a fast elbow approach (the elbow runs at its 1.5 rad/s velocity limit
  before it reaches the bound, as the paper's 1.4 rad/s impact suggests);
* torque limits: the URDF effort limits, except ``right_s1`` raised from 50 to 100 N m.
  With 50 N m, gravity at the shoulder exceeds the limit in part of the state box
  (``docs/design.md``, "Algorithm 4 on Baxter"): Algorithm 4 returns an empty interval for
  ``right_s1``, and the arm cannot even hold itself still in those configurations. The real
  Baxter balances that joint with springs that the URDF does not model; 100 N m stands in
  for them (:mod:`controllers.scenarios.algorithm4`). The same limits enter
  Algorithm 4 and the QP's ``|tau| <= tau_max``. The JSON also reports Algorithm 4 with
  the URDF limits;
* acceleration limits: Algorithm 4's ``[lb, ub]`` per joint (asymmetric), with the URDF
  position and velocity limits;
* the elbow impact velocity is :func:`controllers.simulation.impact_velocity` (mirrored for
  a lower limit) on the sub-step samples: the speed when the elbow first comes within
  ``1e-9`` rad of its limit, 0 if it arrives there at rest, ``None`` if it never does;
* the simulation holds the torque over each step (the physical zero-order hold). The
  paper's three methods, Algorithm 3 and the settling bounds (both at dt) also run with the
  acceleration held instead
  (``acceleration_hold`` in the JSON), which makes Section IV's approximation "constant
  torque gives constant acceleration" exact: the difference between both runs is the
  effect of that approximation, not of the bounds;
* robust methods (``robust_viability``, ``robust_viability_x2``): the robust bounds against
  the drift of the held torque, with the per-step drift bound; the choices and their
  measurements are in :mod:`controllers.scenarios.task_space_robust`.

The configuration is :mod:`controllers.scenarios.task_space_config`, its simulation
:mod:`controllers.scenarios.task_space_simulation`, the metrics of a run
:mod:`controllers.scenarios.task_space_measurement`; Algorithm 4 runs through
:mod:`controllers.scenarios.algorithm4`. ``quick`` uses 50 000 samples and a 1.5 s horizon
(the elbow reaches its limit at about 0.7 s); the code path is the same.
"""

from __future__ import annotations

import numpy as np

from ..robot import arm_joint_names
from .algorithm4 import TORQUE_LIMIT_OVERRIDES, algorithm4, algorithm4_summary
from .metrics import (
    MethodError,
    RobustTaskSpaceMetrics,
    TaskSpaceMetrics,
    method_lines,
    methods_from_dict,
    methods_to_dict,
    none_failed,
)
from .outputs import ScenarioOutput, format_number, settling_lines
from .task_space_config import (
    DT,
    ELBOW,
    FRAME,
    GAINS,
    METHODS,
    N_SUBSTEPS,
    Q0,
    Q_DESIRED,
    QUICK_DURATION,
    TaskSpaceScenario,
    fig5_scenario,
    fig5_setup,
)
from .task_space_measurement import measure
from .task_space_robust import drift_summary, format_drift
from .task_space_simulation import simulate

#: Re-exported: the configuration's names that users of the scenario read from here.
__all__ = [
    "ACCELERATION_HOLD_METHODS",
    "DT",
    "ELBOW",
    "FRAME",
    "GAINS",
    "METHODS",
    "N_SUBSTEPS",
    "Q0",
    "QUICK_DURATION",
    "Q_DESIRED",
    "TaskSpaceScenario",
    "fig5_scenario",
    "format_summary",
    "run",
]

#: The paper's three methods, and Algorithm 3 and the settling bounds at the controller's dt,
#: also run with the acceleration held over each step.
ACCELERATION_HOLD_METHODS = (
    "naive_x2",
    "naive_x20",
    "viability_x2",
    "viability",
    "viability_settle",
)


def _run_methods(
    scenario: TaskSpaceScenario, names, hold: str, arrays: dict
) -> dict[str, TaskSpaceMetrics | MethodError]:
    """Metrics per method (or its error); trajectories go to ``arrays`` as
    ``f"{method}/{field}"`` (``f"{method}@{hold}/{field}"`` for the acceleration hold)."""
    methods: dict[str, TaskSpaceMetrics | MethodError] = {}
    prefix = "" if hold == "torque" else f"@{hold}"
    for method in names:
        try:
            result = simulate(scenario, method, hold)
        except Exception as error:  # recorded in the summary, not hidden: ok becomes false
            methods[method] = MethodError.from_exception(error)
            continue
        methods[method] = measure(scenario, result)
        arrays.update({f"{method}{prefix}/{k}": v for k, v in result.arrays().items()})
    return methods


def run(quick: bool = False, cache_dir=None) -> ScenarioOutput:
    """Run every method of the Fig. 5 scenario.

    Every method runs with the torque held over each step (``methods``); those of
    :data:`ACCELERATION_HOLD_METHODS` also with the acceleration held
    (``acceleration_hold``). A method that raises is recorded with its error (and ``ok``
    becomes false); the others still run. Trajectory arrays are stored as
    ``f"{method}/{field}"`` with the fields of :meth:`TaskSpaceRun.arrays`.
    """
    scenario, cached = fig5_setup(quick, cache_dir)
    urdf, urdf_cached = algorithm4(scenario.model, None, scenario.algorithm4.n_samples, cache_dir)
    arrays: dict[str, np.ndarray] = {}
    methods = _run_methods(scenario, scenario.methods, "torque", arrays)
    acceleration_hold = _run_methods(scenario, ACCELERATION_HOLD_METHODS, "acceleration", arrays)
    step_times = [m.step_time_median_ms for m in methods.values() if not isinstance(m, MethodError)]
    summary = {
        "ok": none_failed(methods, acceleration_hold),
        "scenario": "task-space torque control, Fig. 5",
        "quick": quick,
        "methods": methods_to_dict(methods),
        "parameters": {
            "dt": scenario.dt,
            "kp": GAINS.kp,
            "kd": GAINS.damping,
            "w": GAINS.w,
            "duration": scenario.duration,
            "n_substeps": N_SUBSTEPS,
            "frame": FRAME,
            "jacobian_frame": "LOCAL",
            "elbow": ELBOW,
            "joint_names": arm_joint_names("right"),
            "q0": scenario.q0.tolist(),
            "q_desired": scenario.q_desired.tolist(),
            "target_translation": scenario.target().translation.tolist(),
            "tau_max": scenario.tau_max.tolist(),
            "torque_limit_overrides": TORQUE_LIMIT_OVERRIDES,
            "limits": scenario.limits.as_dict(),
            "methods": list(scenario.methods),
            "step_time_median_ms": float(np.median(step_times)) if step_times else None,
        },
        "algorithm4": {
            "used": algorithm4_summary(scenario.algorithm4, cached.algorithm4),
            "urdf_effort_limits": algorithm4_summary(urdf, urdf_cached),
        },
        "drift": drift_summary(scenario, cached.drift),
        "acceleration_hold": {
            "note": "the same controllers with the acceleration aba(q_k, dq_k, tau_k) held over "
            "each step (Section IV's approximation) instead of the torque",
            "methods": methods_to_dict(acceleration_hold),
        },
    }
    return ScenarioOutput(summary, arrays)


def _typed(methods: dict) -> dict[str, TaskSpaceMetrics | MethodError]:
    return methods_from_dict(methods, TaskSpaceMetrics, RobustTaskSpaceMetrics)


def _rows(methods: dict) -> list[str]:
    return method_lines(
        _typed(methods),
        20,
        lambda m: (
            f"{format_number(m.elbow_impact_velocity, '.3f'):>11}"
            f"{m.max_position_violation:>14.3g}{m.max_velocity_violation:>14.3g}"
            f"{m.final_ee_error:>14.3g}{m.solver_failures:>12d}"
            f"{m.step_time_median_ms:>11.3f}"
        ),
    )


def format_summary(summary: dict) -> str:
    """A compact table: one row per method (torque held, then acceleration held), then
    Algorithm 4."""
    header = (
        f"{'method':<20}{'impact vel':>11}{'max pos viol':>14}"
        f"{'max vel viol':>14}{'final ee err':>14}{'solver fail':>12}{'median ms':>11}"
    )
    held = summary["acceleration_hold"]
    lines = [
        f"Fig. 5 task-space ({'quick' if summary['quick'] else 'full'}), torque held per step",
        header,
        *_rows(summary["methods"]),
        "acceleration held per step (Section IV's approximation)",
        *_rows(held["methods"]),
        *settling_lines(_typed(summary["methods"]), 20, "elbow, torque held"),
        *settling_lines(_typed(held["methods"]), 20, "elbow, acceleration held"),
    ]
    for label, entry in summary["algorithm4"].items():
        lines.append(
            f"Algorithm 4 ({label}): N={entry['samples']}, {entry['seconds']:.2f} s"
            f"{' (cached)' if entry['from_cache'] else ''}, empty: {entry['empty_joints'] or '-'}"
        )
    return "\n".join([*lines, *format_drift(summary)])
