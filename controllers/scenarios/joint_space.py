"""Fig. 4: joint-space acceleration control of the Baxter right arm (Section V-A).

The controller (31)-(32) drives the first joint toward a reference 0.1 rad above its upper
position limit, with the acceleration bounds of each method (naive (2), Algorithm 3, each
also with 2x, 5x and 20x the control step, the settling bounds and the braking-distance
heuristic). The first joint's arrival and rest at its limit are measured by
:mod:`controllers.settling` (``settling`` of each method's metrics).

Parameters are the paper's where it gives them: dt = 0.01 s, kp = 1000, kd = 2 sqrt(kp); first
joint (``right_s0``) q_max = 2 rad, dq_max = 2 rad/s, ddq_max = 12 rad/s^2; 4 s. Choices the
paper leaves open, made here:

* first joint ``q_min = -2`` rad, symmetric to the paper's ``q_max`` (the URDF's
  [-1.70, 1.70] cannot be used, since the paper's ``q_max = 2`` is beyond it);
* the other six joints keep their URDF position and velocity limits, with the same
  ``ddq_max = 12`` rad/s^2 (the paper does not give theirs);
* the arm starts at rest at the zero configuration clipped into the position limits (zero
  is inside every limit of the Baxter arm); the other joints' reference is that initial
  position, so (32) asks them to hold still.

The same scenario with acceleration errors: :mod:`controllers.scenarios.joint_space_errors`
(``acceleration_errors`` in the JSON).

``quick`` shortens the horizon to 1.5 s, which still contains the first joint's arrival at
its limit (about 1.1 s) and the naive methods' overshoot; the code path is the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import core
from core import JointLimits, satisfies_discretization_condition

from ..joint_space import JointSpaceController
from ..registry import JOINT_STATE, bounds_provider, parse_method, takes_error_model
from ..robot import arm_joint_names, arm_limits, baxter_arm
from ..settling import trajectory_settling
from ..simulation import AccelerationErrors, Trajectory, simulate, trajectory_metrics
from .joint_space_errors import format_errors, run_with_errors
from .metrics import (
    JointSpaceMetrics,
    MethodError,
    method_lines,
    methods_from_dict,
    methods_to_dict,
    none_failed,
)
from .outputs import ScenarioOutput, format_number, settling_lines

METHODS = (
    "naive",
    "naive_x2",
    "naive_x5",
    "naive_x20",
    "viability",
    "viability_x2",
    "viability_x5",
    "viability_x20",
    "viability_settle",
    "braking",
)
DT = 0.01
KP = 1000.0
KD = 2.0 * math.sqrt(KP)
DURATION = 4.0
QUICK_DURATION = 1.5
DDQ_MAX = 12.0
#: The paper's first-joint limits (Fig. 4 caption); q_min is this module's choice.
FIRST_JOINT_LIMITS = {"q_min": -2.0, "q_max": 2.0, "dq_max": 2.0}
REFERENCE_OFFSET = 0.1


def _vector(name: str, value, n: int) -> np.ndarray:
    array = np.array(value, dtype=float)
    if array.shape != (n,):
        raise ValueError(f"{name} must have one entry per joint ({n}), got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got {array}")
    array.setflags(write=False)
    return array


def _positive(name: str, value, *, strict: bool = True) -> float:
    value = float(value)
    if not (math.isfinite(value) and (value > 0.0 if strict else value >= 0.0)):
        relation = "positive" if strict else "non-negative"
        raise ValueError(f"{name} must be finite and {relation}, got {value}")
    return value


@dataclass(frozen=True)
class JointSpaceScenario:
    """A validated configuration of the joint-space scenario; invalid values raise ValueError.

    Attributes:
        limits: Joint limits (``n`` joints).
        q0: Initial positions, inside the position limits.
        q_ref: Reference positions of (32).
        dq0: Initial velocities (zero by default), within the velocity limits.
        dt: Control and integration time step [s].
        kp: Proportional gain of (32).
        kd: Derivative gain of (32).
        duration: Simulated time [s], at least one step.
        methods: Bounds methods to compare (names as in :func:`controllers.registry.parse_method`).
    """

    limits: JointLimits
    q0: np.ndarray
    q_ref: np.ndarray
    dq0: np.ndarray | None = None
    dt: float = DT
    kp: float = KP
    kd: float = KD
    duration: float = DURATION
    methods: tuple[str, ...] = METHODS

    def __post_init__(self) -> None:
        n = self.limits.n_joints
        dq0 = np.zeros(n) if self.dq0 is None else self.dq0
        dq0 = _vector("dq0", dq0, n)
        checked = {
            "q0": _vector("q0", self.q0, n),
            "q_ref": _vector("q_ref", self.q_ref, n),
            "dq0": dq0,
            "dt": _positive("dt", self.dt),
            "kp": _positive("kp", self.kp, strict=False),
            "kd": _positive("kd", self.kd, strict=False),
            "duration": _positive("duration", self.duration),
            "methods": tuple(self.methods),
        }
        for name, value in checked.items():
            object.__setattr__(self, name, value)
        outside = (self.q0 < self.limits.q_min) | (self.q0 > self.limits.q_max)
        if outside.any():
            raise ValueError(
                f"q0 is outside the position limits at joints {np.flatnonzero(outside)}"
            )
        if (np.abs(dq0) > self.limits.dq_max).any():
            raise ValueError("dq0 exceeds the velocity limits")
        if self.duration < self.dt:
            raise ValueError(f"duration ({self.duration}) is shorter than one step ({self.dt})")
        if not self.methods or len(set(self.methods)) != len(self.methods):
            raise ValueError(f"methods must be non-empty and distinct, got {self.methods}")
        for method in self.methods:
            parse_method(method, JOINT_STATE)

    @property
    def n_steps(self) -> int:
        """Number of control steps in ``duration``."""
        return round(self.duration / self.dt)

    def controller(
        self, method: str, errors: AccelerationErrors | None = None
    ) -> JointSpaceController:
        """The controller (31)-(32) with ``method``'s bounds; under ``errors``, a method that
        takes an error model (:func:`~controllers.registry.takes_error_model`) protects against
        their bound and the others do not know it."""
        model = None
        if errors is not None and takes_error_model(method):
            model = core.ErrorBounds(ddq=np.asarray(errors.bound))
        provider = bounds_provider(method, self.limits, self.dt, model)
        return JointSpaceController(provider, self.q_ref, self.kp, self.kd)

    def simulate(self, method: str, errors: AccelerationErrors | None = None) -> Trajectory:
        """Run the scenario with ``method``'s bounds (and the acceleration ``errors``, if any,
        added to every command: :func:`controllers.simulation.simulate`)."""
        controller = self.controller(method, errors)
        return simulate(controller, self.q0, self.dq0, self.dt, self.n_steps, errors)

    def parameters(self) -> dict:
        """JSON-ready description of the configuration."""
        return {
            "dt": self.dt,
            "kp": self.kp,
            "kd": self.kd,
            "duration": self.duration,
            "n_steps": self.n_steps,
            "q0": self.q0.tolist(),
            "dq0": np.asarray(self.dq0).tolist(),
            "q_ref": self.q_ref.tolist(),
            "limits": self.limits.as_dict(),
            "methods": list(self.methods),
            "condition_11": {
                method: satisfies_discretization_condition(
                    self.limits, parse_method(method)[1] * self.dt
                ).tolist()
                for method in self.methods
            },
        }


def fig4_limits() -> JointLimits:
    """URDF limits of the Baxter right arm with the paper's first joint and ddq_max = 12."""
    urdf = arm_limits(baxter_arm("right"), DDQ_MAX)
    fields = {name: np.array(getattr(urdf, name)) for name in FIRST_JOINT_LIMITS}
    for name, value in FIRST_JOINT_LIMITS.items():
        fields[name][0] = value
    ddq_max = np.full(urdf.n_joints, DDQ_MAX)
    return JointLimits(fields["q_min"], fields["q_max"], fields["dq_max"], ddq_max)


def fig4_scenario(quick: bool = False) -> JointSpaceScenario:
    """The Fig. 4 configuration (module docstring); ``quick`` shortens the horizon only."""
    limits = fig4_limits()
    q0 = np.clip(np.zeros(limits.n_joints), limits.q_min, limits.q_max)
    q_ref = q0.copy()
    q_ref[0] = limits.q_max[0] + REFERENCE_OFFSET
    return JointSpaceScenario(limits, q0, q_ref, duration=QUICK_DURATION if quick else DURATION)


def run(quick: bool = False) -> ScenarioOutput:
    """Run every method of the Fig. 4 scenario.

    A method that raises is recorded with its error (and ``ok`` becomes false); the others
    still run. Trajectory arrays are stored as ``f"{method}/{field}"`` with the fields of
    :meth:`controllers.simulation.Trajectory.arrays`.
    """
    scenario = fig4_scenario(quick)
    methods: dict[str, JointSpaceMetrics | MethodError] = {}
    arrays: dict[str, np.ndarray] = {}
    for method in scenario.methods:
        try:
            trajectory = scenario.simulate(method)
        except Exception as error:  # recorded in the summary, not hidden: ok becomes false
            methods[method] = MethodError.from_exception(error)
            continue
        _, multiple = parse_method(method)
        methods[method] = JointSpaceMetrics(
            **trajectory_metrics(trajectory, scenario.limits),
            bounds_dt=multiple * scenario.dt,
            settling=trajectory_settling(trajectory, scenario.limits, [0]),
        )
        arrays.update({f"{method}/{name}": value for name, value in trajectory.arrays().items()})
    with_errors = run_with_errors(scenario, arrays)
    summary = {
        "ok": none_failed(methods, with_errors.methods),
        "scenario": "joint-space acceleration control, Fig. 4",
        "quick": quick,
        "methods": methods_to_dict(methods),
        "parameters": {**scenario.parameters(), "joint_names": arm_joint_names("right")},
        "acceleration_errors": with_errors.to_dict(),
    }
    return ScenarioOutput(summary, arrays)


def format_summary(summary: dict) -> str:
    """A compact table: one row per method, then the first joint's settling at its limit."""
    header = (
        f"{'method':<18}{'max pos viol':>14}{'max vel viol':>14}{'impact vel':>12}"
        f"{'repaired':>10}{'solver fail':>12}{'median ms':>11}"
    )
    methods = methods_from_dict(summary["methods"], JointSpaceMetrics)
    lines = [f"Fig. 4 joint-space ({'quick' if summary['quick'] else 'full'})", header]
    lines += method_lines(
        methods,
        18,
        lambda m: (
            f"{m.max_position_violation:>14.3g}{m.max_velocity_violation:>14.3g}"
            f"{format_number(m.impact_velocity, '.3g'):>12}{m.repaired_bounds:>10d}"
            f"{m.solver_failures:>12d}{m.step_time_median_ms:>11.3f}"
        ),
    )
    lines += settling_lines(methods, 18, "first joint at its limit")
    return "\n".join([*lines, *format_errors(summary["acceleration_errors"])])
