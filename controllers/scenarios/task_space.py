"""Fig. 5: task-space torque control of the Baxter right arm (Section V-B).

The inverse-dynamics QP (33)-(34) moves the end effector (frame ``right_gripper``) to a
pose that drives the elbow ``right_e1`` toward its lower position limit (-0.05 rad), within
the acceleration bounds of each method (naive (2) and Algorithm 3, both with 2x the control
step as in the paper, naive with 20x, Algorithm 3 with 1x and the braking-distance
heuristic). The torque is held over each control step and the arm simulated with
:class:`~controllers.dynamics_simulation.TorqueSimulator` (RK4, 10 sub-steps).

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
  paper's three methods also run with the acceleration held instead
  (``acceleration_hold`` in the JSON), which makes Section IV's approximation "constant
  torque gives constant acceleration" exact: the difference between both runs is the
  effect of that approximation, not of the bounds;
* robust methods (``robust_viability``, ``robust_viability_x2``): the robust bounds against
  the drift of the held torque, with the per-step drift bound; the choices and their
  measurements are in :mod:`controllers.scenarios.task_space_robust`.

Algorithm 4 runs through :mod:`controllers.scenarios.algorithm4`. ``quick`` uses 50 000
samples and a 1.5 s horizon (the elbow reaches its limit at about 0.7 s); the code path is
the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from core import JointLimits
from core.torque import TorqueAccBounds

from ..bounds import bounds_provider, parse_method
from ..dynamics_simulation import TorqueSimulator, rollout
from ..robot import arm_joint_names, arm_limits, baxter_arm
from ..simulation import impact_velocity as upper_impact_velocity
from ..simulation import position_extrema, position_violation, velocity_violation
from ..task_space import TaskSpaceController, TaskSpaceGains, TaskSpaceStep
from ..torque_drift import DriftEstimate
from .algorithm4 import (
    N_SAMPLES,
    QUICK_N_SAMPLES,
    SEED,
    TORQUE_LIMIT_OVERRIDES,
    algorithm4,
    algorithm4_summary,
    torque_limits,
)
from .outputs import ScenarioOutput, TaskSpaceRun, format_number
from .task_space_robust import (
    ROBUST_METHODS,
    drift_errors,
    drift_estimate,
    drift_summary,
    format_drift,
    robust_metrics,
)

METHODS = ("naive_x2", "naive_x20", "viability_x2", "viability", "braking", *ROBUST_METHODS)
DT = 0.01
GAINS = TaskSpaceGains(kp=10.0, kd=2.0 * math.sqrt(10.0), w=1e-3)
FRAME = "right_gripper"
ELBOW = "right_e1"
Q0 = (0.07, -0.05, -1.13, 0.8, -1.16, 0.54, -1.2)
Q_DESIRED = (0.16, -0.48, 0.58, -0.13, 0.89, 0.58, 0.67)
DURATION = 4.0
QUICK_DURATION = 1.5
N_SUBSTEPS = 10
#: The paper's three methods, also run with the acceleration held over each step.
ACCELERATION_HOLD_METHODS = ("naive_x2", "naive_x20", "viability_x2")


def lower_impact_velocity(q, dq, ddq, dt, q_limit: float) -> float | None:
    """:func:`controllers.simulation.impact_velocity` at a lower limit, by mirroring q -> -q."""
    q, dq, ddq = (np.asarray(x, dtype=float) for x in (q, dq, ddq))
    return upper_impact_velocity(-q, -dq, -ddq, dt, -q_limit)


@dataclass(frozen=True)
class TaskSpaceScenario:
    """A configuration of the Fig. 5 scenario.

    Attributes:
        model: The 7-DoF arm.
        limits: Position and velocity limits (URDF) with Algorithm 4's acceleration bounds.
        tau_max: Torque limits of the QP.
        algorithm4: The Algorithm 4 result behind ``limits``.
        q0: Initial configuration (at rest).
        q_desired: Configuration whose end-effector pose is ``H_d``; also ``q_r``.
        dt: Control step [s].
        duration: Simulated time [s].
        methods: Bounds methods to compare.
        algorithm4_from_cache: Whether ``algorithm4`` was read from the cache.
        drift: The held-torque drift estimate of the robust methods (over Algorithm 4's
            box and ``dt``).
        drift_from_cache: Whether ``drift`` was read from the cache.
    """

    model: pin.Model
    limits: JointLimits
    tau_max: np.ndarray
    algorithm4: TorqueAccBounds
    q0: np.ndarray
    q_desired: np.ndarray
    dt: float = DT
    duration: float = DURATION
    methods: tuple[str, ...] = METHODS
    algorithm4_from_cache: bool = False
    drift: DriftEstimate | None = None
    drift_from_cache: bool = False

    @property
    def held_torque_drift(self) -> DriftEstimate:
        """``drift``, which the robust methods need."""
        if self.drift is None:
            raise ValueError("the robust methods need the scenario's drift estimate")
        return self.drift

    @property
    def n_steps(self) -> int:
        """Number of control steps in ``duration``."""
        return round(self.duration / self.dt)

    @property
    def elbow(self) -> int:
        """Index of the elbow joint in ``q``."""
        return self.model.joints[self.model.getJointId(ELBOW)].idx_q

    def target(self) -> pin.SE3:
        """``H_d``: the end-effector pose at ``q_desired``."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, self.q_desired)
        return pin.SE3(data.oMf[self.model.getFrameId(FRAME)])

    def pose_error(self, q) -> np.ndarray:
        """``log(H(q)^-1 H_d)`` (linear part first, in the end-effector frame)."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, q)
        return pin.log6(data.oMf[self.model.getFrameId(FRAME)].actInv(self.target())).vector

    def controller(self, method: str) -> TaskSpaceController:
        """The controller (33)-(34) with ``method``'s bounds (robust: against the drift)."""
        errors = (
            drift_errors(self.model, self.held_torque_drift)
            if method.startswith("robust")
            else None
        )
        bounds = bounds_provider(method, self.limits, self.dt, errors)
        return TaskSpaceController(
            self.model, FRAME, self.target(), self.q_desired, self.tau_max, bounds, GAINS
        )

    def simulate(self, method: str, hold: str = "torque") -> TaskSpaceRun:
        """Run the scenario with ``method``'s bounds (``hold``: see :class:`TorqueSimulator`)."""
        controller = self.controller(method)
        steps: list[TaskSpaceStep] = []

        def policy(q, dq):
            steps.append(controller(q, dq))
            return steps[-1].tau

        simulator = TorqueSimulator(self.model, self.dt, N_SUBSTEPS, hold)
        trajectory = rollout(simulator, policy, self.q0, np.zeros(self.model.nv), self.n_steps)
        return TaskSpaceRun(trajectory, tuple(steps), controller.bounds.dt)

    def metrics(self, run: TaskSpaceRun) -> dict:
        """Continuous-time violations, the elbow's impact and the end-effector error."""
        trajectory, limits, e = run.trajectory, self.limits, self.elbow
        q, dq, ddq, h = (
            trajectory.q_sub[:-1],
            trajectory.dq_sub[:-1],
            trajectory.ddq_sub,
            trajectory.h,
        )
        position = position_violation(q, dq, ddq, h, limits)
        velocity = velocity_violation(dq, ddq, h, limits)
        low, _ = position_extrema(q[:, e], dq[:, e], ddq[:, e], h)
        contact = np.flatnonzero(low <= limits.q_min[e] + 1e-9)
        final = self.pose_error(trajectory.q[-1])
        step_time = np.array([step.seconds for step in run.steps])
        return {
            "elbow_impact_velocity": lower_impact_velocity(
                q[:, e], dq[:, e], ddq[:, e], h, float(limits.q_min[e])
            ),
            "elbow_contact_time": float(trajectory.t_sub[contact[0]]) if contact.size else None,
            "elbow_min_position": float(low.min()),
            "max_position_violation": float(position.max(initial=0.0)),
            "max_velocity_violation": float(velocity.max(initial=0.0)),
            "position_violation_per_joint": position.max(axis=0).tolist(),
            "final_ee_error": float(np.linalg.norm(final)),
            "final_ee_position_error": float(np.linalg.norm(final[:3])),
            "final_ee_rotation_error": float(np.linalg.norm(final[3:])),
            "max_torque_ratio": float(np.max(np.abs(trajectory.tau) / self.tau_max)),
            "repaired_bounds": int(sum(np.count_nonzero(s.repaired) for s in run.steps)),
            "solver_failures": sum(s.solver_failed for s in run.steps),
            "step_time_median_ms": 1e3 * float(np.median(step_time)),
            "step_time_p90_ms": 1e3 * float(np.percentile(step_time, 90)),
            "elbow_gap": float(low.min() - limits.q_min[e]),
            **robust_metrics(self, run),
        }


def fig5_scenario(quick: bool = False, cache_dir=None) -> TaskSpaceScenario:
    """The Fig. 5 configuration (module docstring); ``quick``: fewer samples, shorter run."""
    model = baxter_arm("right")
    tau_max = torque_limits(model)
    result, cached = algorithm4(model, tau_max, QUICK_N_SAMPLES if quick else N_SAMPLES, cache_dir)
    if result.empty.any():
        raise ValueError(f"Algorithm 4 interval empty at joints {result.empty_joints}")
    drift, drift_cached = drift_estimate(model, result.lb, result.ub, DT, quick, SEED, cache_dir)
    return TaskSpaceScenario(
        model=model,
        drift=drift,
        drift_from_cache=drift_cached,
        limits=arm_limits(model, result.ub, result.lb),
        tau_max=tau_max,
        algorithm4=result,
        q0=np.array(Q0),
        q_desired=np.array(Q_DESIRED),
        duration=QUICK_DURATION if quick else DURATION,
        algorithm4_from_cache=cached,
    )


def _run_methods(scenario: TaskSpaceScenario, names, hold: str, arrays: dict) -> dict:
    """Metrics per method (or its error); trajectories go to ``arrays`` as
    ``f"{method}/{field}"`` (``f"{method}@{hold}/{field}"`` for the acceleration hold)."""
    methods: dict[str, dict] = {}
    prefix = "" if hold == "torque" else f"@{hold}"
    for method in names:
        try:
            result = scenario.simulate(method, hold)
        except Exception as error:  # recorded in the summary, not hidden: ok becomes false
            methods[method] = {"error": f"{type(error).__name__}: {error}"}
            continue
        methods[method] = {
            **scenario.metrics(result),
            "bounds_dt": parse_method(method)[1] * scenario.dt,
        }
        arrays.update({f"{method}{prefix}/{k}": v for k, v in result.arrays().items()})
    return methods


def run(quick: bool = False, cache_dir=None) -> ScenarioOutput:
    """Run every method of the Fig. 5 scenario.

    Every method runs with the torque held over each step (``methods``); the paper's three
    also with the acceleration held (``acceleration_hold``). A method that raises is recorded
    with its error (and ``ok`` becomes false); the others still run. Trajectory arrays are
    stored as ``f"{method}/{field}"`` with the fields of :meth:`TaskSpaceRun.arrays`.
    """
    scenario = fig5_scenario(quick, cache_dir)
    urdf, urdf_cached = algorithm4(scenario.model, None, scenario.algorithm4.n_samples, cache_dir)
    arrays: dict[str, np.ndarray] = {}
    methods = _run_methods(scenario, scenario.methods, "torque", arrays)
    acceleration_hold = _run_methods(scenario, ACCELERATION_HOLD_METHODS, "acceleration", arrays)
    step_times = [m["step_time_median_ms"] for m in methods.values() if "error" not in m]
    summary = {
        "ok": all("error" not in m for m in (*methods.values(), *acceleration_hold.values())),
        "scenario": "task-space torque control, Fig. 5",
        "quick": quick,
        "methods": methods,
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
            "used": algorithm4_summary(scenario.algorithm4, scenario.algorithm4_from_cache),
            "urdf_effort_limits": algorithm4_summary(urdf, urdf_cached),
        },
        "drift": drift_summary(scenario),
        "acceleration_hold": {
            "note": "the same controllers with the acceleration aba(q_k, dq_k, tau_k) held over "
            "each step (Section IV's approximation) instead of the torque",
            "methods": acceleration_hold,
        },
    }
    return ScenarioOutput(summary, arrays)


def _rows(methods: dict) -> list[str]:
    rows = []
    for name, m in methods.items():
        if "error" in m:
            rows.append(f"{name:<14}ERROR {m['error']}")
            continue
        rows.append(
            f"{name:<14}{format_number(m['elbow_impact_velocity'], '.3f'):>11}"
            f"{m['max_position_violation']:>14.3g}{m['max_velocity_violation']:>14.3g}"
            f"{m['final_ee_error']:>14.3g}{m['solver_failures']:>12d}"
            f"{m['step_time_median_ms']:>11.3f}"
        )
    return rows


def format_summary(summary: dict) -> str:
    """A compact table: one row per method (torque held, then acceleration held), then
    Algorithm 4."""
    header = (
        f"{'method':<14}{'impact vel':>11}{'max pos viol':>14}"
        f"{'max vel viol':>14}{'final ee err':>14}{'solver fail':>12}{'median ms':>11}"
    )
    held = summary["acceleration_hold"]
    lines = [
        f"Fig. 5 task-space ({'quick' if summary['quick'] else 'full'}), torque held per step",
        header,
        *_rows(summary["methods"]),
        "acceleration held per step (Section IV's approximation)",
        *_rows(held["methods"]),
    ]
    for label, entry in summary["algorithm4"].items():
        lines.append(
            f"Algorithm 4 ({label}): N={entry['samples']}, {entry['seconds']:.2f} s"
            f"{' (cached)' if entry['from_cache'] else ''}, empty: {entry['empty_joints'] or '-'}"
        )
    return "\n".join([*lines, *format_drift(summary)])
