"""``joint_space.json`` and ``task_space.json``: what a simulated scenario measured.

``methods`` maps each bounds method to its metrics (violations in continuous time, impact
velocity, ...; ``{"error": ...}`` when the method raised), the contract of
``python -m verify simulate``. The trajectories are beside it, in the ``.npz`` files of
:mod:`verify.artifacts.registry`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from verify.artifacts import registry
from verify.artifacts.base import OMIT_NONE, Artifact, dataclass_from_plain


@dataclass(frozen=True)
class ScenarioResults(Artifact):
    """The metrics of every method of one scenario, and its configuration."""

    scenario: str
    quick: bool
    ok: bool
    methods: dict[str, dict[str, Any]]
    parameters: dict[str, Any]

    def metric(self, method: str, key: str) -> Any:
        """``methods[method][key]``, ``None`` where the method did not run or failed."""
        return self.methods.get(method, {}).get(key)

    def robust_methods(self) -> list[str]:
        """The robust providers among the methods (names starting with ``robust``)."""
        return [name for name in self.methods if name.startswith("robust")]


@dataclass(frozen=True)
class AccelerationErrorRun:
    """Fig. 4 with random acceleration errors ``|e(t)| <= bound`` (per joint), piecewise
    constant over ``pieces`` pieces of each step, seeded; ``methods`` as in
    :class:`ScenarioResults`, plus ``first_joint_gap`` (negative: beyond ``q_max``)."""

    bound: list[float]
    pieces: int
    seed: int
    methods: dict[str, dict[str, Any]]


@dataclass(frozen=True)
class JointSpaceResults(ScenarioResults):
    """Fig. 4: the joint-space acceleration controller (31)-(32), and the same loop with
    acceleration errors (nominal against robust bounds)."""

    SPEC = registry.JOINT_SPACE
    TRAJECTORIES = registry.JOINT_SPACE_TRAJECTORIES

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
    methods: dict[str, dict[str, Any]] = field(default_factory=dict)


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
class RobustDrift:
    """What a robust method of Fig. 5 measured, per joint by name: the largest per-step drift
    bound ``E(q, dq)``, the largest error its bounds used, the steps where it was lowered
    (no robust kernel for ``E``), the drift measured on the simulated steps and its largest
    ratio to the ``E`` used; and the elbow's closest approach and final margin [rad]."""

    drift_bound_max: dict[str, float]
    acc_error_max: dict[str, float]
    lowered_error_steps: dict[str, int]
    measured_drift_max: dict[str, float]
    measured_drift_ratio_max: dict[str, float]
    elbow_gap: float
    elbow_margin: float

    @property
    def lowered_joints(self) -> list[str]:
        """Joints whose error was lowered on at least one step."""
        return [name for name, steps in self.lowered_error_steps.items() if steps > 0]


@dataclass(frozen=True)
class TaskSpaceResults(ScenarioResults):
    """Fig. 5: the task-space inverse-dynamics controller (33)-(34), torque held per step;
    the robust methods against the held torque's drift (:meth:`robust_drift`)."""

    SPEC = registry.TASK_SPACE
    TRAJECTORIES = registry.TASK_SPACE_TRAJECTORIES
    #: 2: the drift estimate is searched (``margin``, ``search``), no longer sampled.
    SCHEMA_VERSION = 2

    algorithm4: dict[str, Algorithm4Run] = field(default_factory=dict)
    acceleration_hold: AccelerationHold | None = None
    drift: HeldTorqueDriftEstimate | None = field(default=None, metadata=OMIT_NONE)

    def robust_drift(self, method: str) -> RobustDrift | None:
        """The drift measurements of a robust ``method`` (``None``: absent or failed)."""
        entry = self.methods.get(method, {})
        if "drift_bound_max" not in entry:
            return None
        return dataclass_from_plain(RobustDrift, entry, f"{self.SPEC.file}.methods.{method}")
