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
from verify.artifacts.base import Artifact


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


@dataclass(frozen=True)
class JointSpaceResults(ScenarioResults):
    """Fig. 4: the joint-space acceleration controller (31)-(32)."""

    SPEC = registry.JOINT_SPACE
    TRAJECTORIES = registry.JOINT_SPACE_TRAJECTORIES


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
class TaskSpaceResults(ScenarioResults):
    """Fig. 5: the task-space inverse-dynamics controller (33)-(34), torque held per step."""

    SPEC = registry.TASK_SPACE
    TRAJECTORIES = registry.TASK_SPACE_TRAJECTORIES

    algorithm4: dict[str, Algorithm4Run] = field(default_factory=dict)
    acceleration_hold: AccelerationHold | None = None
