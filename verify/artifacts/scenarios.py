"""``joint_space.json``, ``task_space.json``, ``joint_space_jerk.json``, ``fr3.json`` and
``ik.json``: what a simulated scenario measured.

``methods`` maps each bounds method to its metrics (violations in continuous time, impact
velocity, ...; ``{"error": ...}`` when the method raised), the contract of
``python -m verify simulate``; they are read into the typed metrics of
:mod:`controllers.scenarios.metrics` (a :class:`~controllers.scenarios.metrics.MethodError`
for a failed method), and a metric asked for by a name they do not have raises. The
trajectories are beside it, in the ``.npz`` files of :mod:`verify.artifacts.registry`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar, Generic, Self, TypeVar

from controllers.scenarios.metrics import (
    AccelerationErrorRun,
    Fig4JerkMetrics,
    FR3ScenarioMetrics,
    IKMetrics,
    JerkScenarioMetrics,
    JointSpaceMetrics,
    MethodError,
    Metrics,
    MetricsFormatError,
    RobustTaskSpaceMetrics,
    TaskSpaceMetrics,
    check_field,
    completed_run,
    read_methods,
)
from verify.artifacts import registry
from verify.artifacts.base import OMIT_NONE, Artifact, ArtifactError

M = TypeVar("M", bound=Metrics)


#: Re-exported: the Fig. 4 run with acceleration errors, part of ``joint_space.json``.
__all__ = [
    "AccelerationErrorRun",
    "AccelerationHold",
    "Algorithm4Run",
    "FR3Results",
    "Fig4JerkRun",
    "HeldTorqueDriftEstimate",
    "IKResults",
    "JointSpaceJerkResults",
    "JointSpaceResults",
    "ScenarioResults",
    "TaskSpaceResults",
]


@dataclass(frozen=True)
class ScenarioResults(Artifact, Generic[M]):
    """The metrics of every method of one scenario (typed, :data:`METRICS`), and its
    configuration."""

    #: The metrics types of the scenario's methods.
    METRICS: ClassVar[tuple[type[Metrics], ...]] = ()

    scenario: str
    quick: bool
    ok: bool
    methods: dict[str, M | MethodError]
    parameters: dict[str, Any]

    def __post_init__(self) -> None:
        object.__setattr__(self, "methods", read_methods(self.methods, *self.METRICS))

    @classmethod
    def from_json(cls, data: dict) -> Self:
        """:meth:`Artifact.from_json`; a method entry matching no metrics type is an
        :class:`ArtifactError` naming the file and the command that rewrites it."""
        try:
            return super().from_json(data)
        except MetricsFormatError as error:
            raise ArtifactError(f"{cls.SPEC.file}: {error}: rerun `{cls.SPEC.hint()}`") from None

    def completed(self, method: str) -> M | None:
        """The metrics of ``method``, ``None`` where it did not run or failed."""
        return completed_run(self.methods, method)

    def metric(self, method: str, key: str) -> Any:
        """The metric ``key`` of ``method``, ``None`` where the method did not run, failed or
        does not measure it (a robust metric of a nominal method); a ``key`` no metrics type
        of the scenario has raises :class:`~controllers.scenarios.metrics.UnknownMetricError`."""
        check_field(key, *self.METRICS)
        return getattr(self.completed(method), key, None)

    def robust_methods(self) -> list[str]:
        """The robust providers among the methods (names starting with ``robust``)."""
        return [name for name in self.methods if name.startswith("robust")]


@dataclass(frozen=True)
class JointSpaceResults(ScenarioResults[JointSpaceMetrics]):
    """Fig. 4: the joint-space acceleration controller (31)-(32), and the same loop with
    acceleration errors (nominal against robust bounds)."""

    METRICS = (JointSpaceMetrics,)
    SPEC = registry.JOINT_SPACE
    TRAJECTORIES = registry.JOINT_SPACE_TRAJECTORIES
    #: 2: every method's ``settling`` (arrival and rest at the limit).
    SCHEMA_VERSION = 2

    acceleration_errors: AccelerationErrorRun | None = field(default=None, metadata=OMIT_NONE)


@dataclass(frozen=True)
class Algorithm4Run:
    """One run of Algorithm 4 on the arm, per joint by name."""

    tau_max: dict[str, float]
    lb: dict[str, float]
    ub: dict[str, float]
    lb_sample: dict[str, float]
    ub_sample: dict[str, float]
    empty_joints: list[str]
    samples: int
    seed: int
    seconds: float
    workers: int
    from_cache: bool


@dataclass(frozen=True)
class AccelerationHold:
    """The same controllers with the acceleration held over each step instead of the torque."""

    note: str
    methods: dict[str, TaskSpaceMetrics | MethodError] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "methods", read_methods(self.methods, *TaskSpaceResults.METRICS))


@dataclass(frozen=True)
class HeldTorqueDriftEstimate:
    """The bound on the acceleration drift of a torque held over one step, per joint by name
    [rad/s^2]: first order over Algorithm 4's box, the searched remainder (times
    ``margin``), their box-wide sum ``offline_bound``, the braking capability
    ``min(|ddq_min|, ddq_max)`` and whether a robust kernel exists for ``offline_bound``;
    ``search``: the budget of the search and the held-torque steps it integrated;
    ``remainder_bound_by_speed``: ``R`` per band of initial speeds ``speed_bands``
    (fractions of the velocity limits, the last the whole box)."""

    model: str
    margin: float
    remainder_bound: dict[str, float]
    speed_bands: list[float]
    remainder_bound_by_speed: dict[str, list[float]]
    first_order_box_wide: dict[str, float]
    offline_bound: dict[str, float]
    braking_capability: dict[str, float]
    offline_kernel_exists: dict[str, bool]
    search: dict[str, int]
    seed: int
    seconds: float
    from_cache: bool


@dataclass(frozen=True)
class TaskSpaceResults(ScenarioResults[TaskSpaceMetrics]):
    """Fig. 5: the task-space inverse-dynamics controller (33)-(34), torque held per step;
    the robust methods against the held torque's drift (:meth:`robust_drift`)."""

    METRICS = (TaskSpaceMetrics, RobustTaskSpaceMetrics)
    SPEC = registry.TASK_SPACE
    TRAJECTORIES = registry.TASK_SPACE_TRAJECTORIES
    #: 2: the drift estimate is searched (``margin``, ``search``), no longer sampled;
    #: 3: every method's ``settling`` (the elbow's arrival and rest at its limit).
    SCHEMA_VERSION = 3

    algorithm4: dict[str, Algorithm4Run] = field(default_factory=dict)
    acceleration_hold: AccelerationHold | None = None
    drift: HeldTorqueDriftEstimate | None = field(default=None, metadata=OMIT_NONE)

    def robust_drift(self, method: str) -> RobustTaskSpaceMetrics | None:
        """The metrics of a robust ``method``, with its drift measurements (``None``: absent,
        failed or not robust)."""
        entry = self.completed(method)
        return entry if isinstance(entry, RobustTaskSpaceMetrics) else None


@dataclass(frozen=True)
class Fig4JerkRun:
    """Fig. 4 rerun with a jerk limit ``dddq_max`` [rad/s^3] on every joint (control step
    ``dt``; ``limits`` as lists per joint): per method its
    :class:`~controllers.scenarios.metrics.Fig4JerkMetrics`, the jerk metrics and
    ``acceleration_jumps``."""

    dddq_max: float
    dt: float
    limits: dict[str, list[float]]
    methods: dict[str, Fig4JerkMetrics | MethodError]

    def __post_init__(self) -> None:
        object.__setattr__(self, "methods", read_methods(self.methods, Fig4JerkMetrics))


@dataclass(frozen=True)
class JointSpaceJerkResults(ScenarioResults[JerkScenarioMetrics]):
    """The jerk-limited Panda at 1 kHz: per method the pooled jerk metrics (violations of the
    four limits, jerk steps, impact, tracking, step time), ``admitted_share`` and
    ``unsafe_share`` against the exact interval, per joint and per run; and Fig. 4 with a jerk
    limit."""

    METRICS = (JerkScenarioMetrics,)
    SPEC = registry.JOINT_SPACE_JERK
    TRAJECTORIES = registry.JOINT_SPACE_JERK_TRAJECTORIES
    #: 2: every method's ``settling`` (the ``limits`` run, and the first joint of
    #: ``fig4_jerk``); 3: every method's ``reference``, ``bounds_time_median_ms`` and
    #: ``linear_plant``.
    SCHEMA_VERSION = 3

    fig4_jerk: Fig4JerkRun | None = field(default=None, metadata=OMIT_NONE)


@dataclass(frozen=True)
class FR3Results(ScenarioResults[FR3ScenarioMetrics]):
    """The FR3 at 1 kHz with its velocity envelope (:mod:`controllers.scenarios.fr3`): per
    method the jerk scenario's metrics, the velocities against the envelope and the libfranka
    errors the robot would raise; the envelope (lists per joint), the error of each violation
    kind and the tolerance beyond which a violation counts."""

    METRICS = (FR3ScenarioMetrics,)
    SPEC = registry.FR3
    TRAJECTORIES = registry.FR3_TRAJECTORIES
    SCHEMA_VERSION = 1

    velocity_envelope: dict[str, Any] = field(default_factory=dict)
    franka_errors: dict[str, str] = field(default_factory=dict)
    violation_tolerance: float = 0.0


@dataclass(frozen=True)
class IKResults(ScenarioResults[IKMetrics]):
    """Differential IK of a velocity-commanded Panda (:mod:`controllers.scenarios.ik`): per
    method its library and QP solver, the worst over its runs and each run's
    :class:`~controllers.scenarios.metrics.IKRunMetrics` (QP failures, violations of the
    position, velocity and acceleration limits, chattering, tracking, step time)."""

    METRICS = (IKMetrics,)
    SPEC = registry.IK
    TRAJECTORIES = registry.IK_TRAJECTORIES
    SCHEMA_VERSION = 1
