"""Differential IK on a velocity-commanded Panda: pink's and mink's limits against the exact ones.

Franka's Panda (example-robot-data's URDF: pinocchio's model for pink, the MuJoCo model compiled
from the same URDF for mink), its position and velocity limits from the model and Franka's
acceleration limits :data:`ACCELERATION_LIMIT`. Each step an IK method solves its library's
QP and commands the velocity ``v_k``, held over the step: ``q_{k+1} = q_k + dt v_k``
(:mod:`controllers.scenarios.ik_measure`; on a QP failure the configuration is held with zero
velocity). Tasks, each at every rate of :data:`RATES` for :data:`STEPS` steps:

* ``reach``: from the ready posture :data:`Q_READY`, the position of the tool frame
  (:data:`~controllers.scenarios.ik_steps.EE_FRAME`) driven to targets out of reach
  (:data:`REACH_TARGETS`), moved every :data:`TARGET_PERIOD` steps;
* ``limits``: every joint starts :data:`PATH_START` inside one limit (the upper one for
  ``panda_joint1``, 3, 5, 7, the lower one for the others) and its posture reference follows
  a sine about the start of amplitude :data:`PATH_AMPLITUDE` (0.7 rad inside to 0.3 rad
  beyond the limit), period :data:`PATH_PERIOD` steps: a path into the limits, again and again.

Methods (:data:`~controllers.scenarios.ik_methods.METHODS`; both libraries' QPs by daqp
through qpsolvers, :data:`~controllers.scenarios.ik_steps.SOLVER_SETTINGS`):

* ``pink_defaults``: pink's ``ConfigurationLimit`` + ``VelocityLimit``;
* ``pink_acceleration``: the same + pink's ``AccelerationLimit`` (its braking distance),
  ``set_last_integration`` every step;
* ``mink_defaults``: mink's ``ConfigurationLimit`` (its default gain 0.95) + ``VelocityLimit``;
* ``boxes``: the three independent boxes of Drake's ``DoDifferentialInverseKinematics``
  (one-step position, velocity, acceleration), re-implemented as a pink limit
  (:mod:`controllers.scenarios.ik_boxes`);
* ``pink_exact`` and ``mink_exact``: :class:`controllers.ik.PinkViabilityLimit` and
  :class:`controllers.ik.MinkViabilityLimit` alone (the exact velocity bounds,
  ``core.velocity_bounds``).

Per method and run :class:`~controllers.scenarios.metrics.IKRunMetrics`, per method their
pool :class:`~controllers.scenarios.metrics.IKMetrics`. ``quick``: :data:`QUICK_STEPS` steps
per run, the same code path. The peers (pink, mink, MuJoCo, the QP solvers) are checked
first (:func:`~controllers.scenarios.ik_methods.require_peers`): a missing one is one line
naming the methods that need it.
"""

from __future__ import annotations

import importlib.metadata
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from functools import partial

import numpy as np

from core import JointLimits

from ..franka_limits import PANDA
from ..panda import ARM_JOINTS, panda_arm
from .ik_measure import IKRecord, ik_run_metrics, simulate_ik
from .ik_methods import LIBRARIES, METHODS, STEP_CLASSES, IKLimits, library_model, require_peers
from .ik_steps import EE_FRAME
from .metrics import (
    IKMetrics,
    IKRunMetrics,
    MethodError,
    method_lines,
    methods_from_dict,
    methods_to_dict,
    none_failed,
)
from .outputs import ScenarioOutput, format_number

#: Franka's Panda acceleration limits [rad/s^2] (a URDF cannot carry them).
ACCELERATION_LIMIT = np.array(PANDA.ddq_max)
#: The control periods [s] by name.
RATES = {"1khz": 1e-3, "100hz": 1e-2}
STEPS = 3000
QUICK_STEPS = 600
#: Franka's "ready" posture [rad].
Q_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
#: End-effector targets [m] in the base frame, each beyond the arm's reach (about 0.8 m from
#: the shoulder at 0.333 m height), in turn.
REACH_TARGETS = np.array(
    [
        [1.2, 0.0, 0.5],
        [0.0, 1.2, 0.8],
        [-0.9, -0.9, 0.3],
        [0.8, -0.8, 1.2],
        [0.0, 0.0, 1.6],
        [1.0, 0.6, -0.3],
    ]
)
TARGET_PERIOD = 500
#: The ``limits`` path [rad, steps]: start inside the limit, amplitude, period.
PATH_START = 0.2
PATH_AMPLITUDE = 0.5
PATH_PERIOD = 1000


def panda_ik_limits() -> JointLimits:
    """The Panda's position and velocity limits from the model, Franka's accelerations."""
    model = panda_arm()
    return JointLimits(
        model.lowerPositionLimit, model.upperPositionLimit, model.velocityLimit, ACCELERATION_LIMIT
    )


@dataclass(frozen=True)
class IKRun:
    """One run: ``task`` at ``rate`` (``dt`` [s]), from ``q0`` at rest, with the target of
    each step ``(N, 3)`` (``reach``) or ``(N, n)`` (``limits``)."""

    task: str
    rate: str
    dt: float
    q0: np.ndarray
    targets: np.ndarray

    @property
    def name(self) -> str:
        return f"{self.task}_{self.rate}"


def reach_targets(n_steps: int) -> np.ndarray:
    """:data:`REACH_TARGETS` in turn, each for :data:`TARGET_PERIOD` steps."""
    index = (np.arange(n_steps) // TARGET_PERIOD) % len(REACH_TARGETS)
    return REACH_TARGETS[index]


def limits_path(limits: JointLimits, n_steps: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``limits`` task's start and posture references (module docstring)."""
    upper = np.arange(limits.n_joints) % 2 == 0
    near = np.where(upper, limits.q_max, limits.q_min)
    side = np.where(upper, 1.0, -1.0)
    phase = np.sin(2.0 * np.pi * np.arange(n_steps) / PATH_PERIOD)[:, None]
    references = near + side * (PATH_AMPLITUDE * phase - PATH_START)
    return near - side * PATH_START, references


def runs(limits: JointLimits, n_steps: int) -> tuple[IKRun, ...]:
    """Every task at every rate."""
    q0, path = limits_path(limits, n_steps)
    found = []
    for rate, dt in RATES.items():
        found.append(IKRun("reach", rate, dt, Q_READY, reach_targets(n_steps)))
        found.append(IKRun("limits", rate, dt, q0, path))
    return tuple(found)


class Tracking:
    """The tracking error of a run (:class:`~controllers.scenarios.metrics.IKRunMetrics`):
    the end effector's mean distance to its target by pinocchio's forward kinematics, or the
    posture's RMS error to its reference clipped into the limits."""

    def __init__(self, limits: JointLimits) -> None:
        import pinocchio as pin

        self._pin = pin
        self._model = panda_arm()
        self._data = self._model.createData()
        self._frame = self._model.getFrameId(EE_FRAME)
        self._limits = limits

    def __call__(self, run: IKRun, record: IKRecord) -> float:
        q = record.q[1:]
        if run.task == "reach":
            positions = np.array([self._position(qk) for qk in q])
            return float(np.linalg.norm(positions - run.targets, axis=1).mean())
        reference = np.clip(run.targets, self._limits.q_min, self._limits.q_max)
        return float(np.sqrt(np.mean((q - reference) ** 2)))

    def _position(self, q: np.ndarray) -> np.ndarray:
        self._pin.framesForwardKinematics(self._model, self._data, q)
        return np.array(self._data.oMf[self._frame].translation)


def evaluate(
    name: str, scenario_runs: tuple[IKRun, ...], limits: JointLimits, arrays: dict
) -> IKMetrics:
    """Every run of method ``name``; its trajectories go into ``arrays`` as
    ``f"{run}/{method}/{field}"``."""
    method = METHODS[name]
    ik = IKLimits(library_model(method.library), limits, ARM_JOINTS)
    tracking = Tracking(limits)
    measured: dict[str, IKRunMetrics] = {}
    for run in scenario_runs:
        step = STEP_CLASSES[method.library](ik.model, run.task, method.limits(ik), method.solver)
        with warnings.catch_warnings():  # qpsolvers' conversions, the solver's failures
            warnings.simplefilter("ignore")
            record = simulate_ik(step, run.q0, run.targets, run.dt)
        arrays.update({f"{run.name}/{name}/{f}": v for f, v in record.arrays().items()})
        measured[run.name] = ik_run_metrics(record, limits, run.dt, tracking(run, record))
    return IKMetrics.pooled(method.library, method.solver, measured)


def _version(distribution: str) -> str | None:
    try:
        return importlib.metadata.version(distribution)
    except importlib.metadata.PackageNotFoundError:
        return None


def run(quick: bool = False, methods: Iterable[str] = tuple(METHODS)) -> ScenarioOutput:
    """Run ``methods`` (every one by default) on every task and rate.

    The peers are checked first
    (:func:`~controllers.scenarios.ik_methods.require_peers`). A method that raises is recorded
    with its error (and ``ok`` becomes false); the others still run.
    """
    methods = tuple(methods)
    require_peers(methods)
    limits = panda_ik_limits()
    n_steps = QUICK_STEPS if quick else STEPS
    scenario_runs = runs(limits, n_steps)
    results: dict[str, IKMetrics | MethodError] = {}
    arrays: dict[str, np.ndarray] = {}
    for run_ in scenario_runs:
        arrays[f"{run_.name}/targets"] = run_.targets
    for name in methods:
        try:
            results[name] = evaluate(name, scenario_runs, limits, arrays)
        except Exception as error:  # recorded in the summary, not hidden: ok becomes false
            results[name] = MethodError.from_exception(error)
    summary = {
        "ok": none_failed(results),
        "scenario": "differential IK of a velocity-commanded Panda, pink and mink",
        "quick": quick,
        "methods": methods_to_dict(results),
        "parameters": {
            "robot": "panda (example-robot-data URDF; MuJoCo model compiled from it for mink)",
            "joint_names": list(ARM_JOINTS),
            "limits": limits.as_dict(),
            "rates": dict(RATES),
            "steps": n_steps,
            "ee_frame": EE_FRAME,
            "reach_targets": REACH_TARGETS.tolist(),
            "target_period": TARGET_PERIOD,
            "path": {"start": PATH_START, "amplitude": PATH_AMPLITUDE, "period": PATH_PERIOD},
            "runs": {r.name: {"dt": r.dt, "q0": r.q0.tolist()} for r in scenario_runs},
            "methods": {n: METHODS[n].library for n in methods},
            "qp_solvers": {lib: solver for lib, (solver, _) in LIBRARIES.items()},
            "versions": {
                d: _version(d) for d in ("pin-pink", "mink", "mujoco", "qpsolvers", "daqp")
            },
        },
    }
    return ScenarioOutput(summary, arrays)


def format_summary(summary: dict) -> str:
    """One table per run: a row per method."""
    methods = methods_from_dict(summary["methods"], IKMetrics)
    header = (
        f"{'method':<20}{'QP fail':>8}{'first':>7}{'pos viol':>10}{'vel viol':>10}"
        f"{'acc viol':>10}{'acc/limit':>10}{'chatter':>8}{'track':>8}{'ms':>7}"
    )
    lines = [f"Differential IK, Panda ({'quick' if summary['quick'] else 'full'})"]
    for run_name in summary["parameters"]["runs"]:
        lines += [f"run {run_name}", header]
        lines += method_lines(methods, 20, partial(_run_row, run_name))
    return "\n".join(lines)


def _run_row(run_name: str, m: IKMetrics) -> str:
    r = m.runs[run_name]
    return (
        f"{r.qp_failures:>8d}{format_number(r.first_failure_step, 'd'):>7}"
        f"{r.max_position_violation:>10.3g}{r.max_velocity_violation:>10.3g}"
        f"{r.max_acceleration_violation:>10.3g}{r.max_acceleration_ratio:>10.3g}"
        f"{r.chattering:>8d}{r.tracking_error:>8.3f}{r.step_time_median_ms:>7.3f}"
    )
