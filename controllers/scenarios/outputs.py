"""What a scenario returns: its summary (JSON-ready) and its trajectories (for ``.npz``), and
the record of one simulated Fig. 5 method that the scenario's measurements read."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics_simulation import TorqueTrajectory
from ..task_space import TaskSpaceStep


@dataclass(frozen=True)
class ScenarioOutput:
    """A scenario's results: ``summary`` holds ``ok``, ``scenario``, ``quick``, ``methods``
    (the metrics of each bounds method, in the JSON form of
    :mod:`controllers.scenarios.metrics`) and ``parameters``; ``arrays`` the trajectories as
    ``f"{method}/{field}"``. Writing them is the caller's job (``python -m verify simulate``).
    """

    summary: dict
    arrays: dict[str, np.ndarray]


def format_number(value, spec: str) -> str:
    """``value`` formatted with ``spec``, or ``-`` where it was not measured (``None``)."""
    return "-" if value is None else format(value, spec)


@dataclass(frozen=True)
class TaskSpaceRun:
    """One simulated method: the trajectory, the controller's per-step records and the time
    step its bounds were computed with."""

    trajectory: TorqueTrajectory
    steps: tuple[TaskSpaceStep, ...]
    bounds_dt: float

    def arrays(self) -> dict[str, np.ndarray]:
        """Numeric fields by name, for ``np.savez``."""
        steps = self.steps
        return {
            "t": self.trajectory.t,
            "q": self.trajectory.q,
            "dq": self.trajectory.dq,
            "ddq": np.array([step.ddq for step in steps]),
            "tau": self.trajectory.tau,
            "ee_error": np.array([step.ee_error for step in steps]),
            "lb": np.array([step.lb for step in steps]),
            "ub": np.array([step.ub for step in steps]),
            "step_time": np.array([step.seconds for step in steps]),
            "t_sub": self.trajectory.t_sub,
            "q_sub": self.trajectory.q_sub,
            "dq_sub": self.trajectory.dq_sub,
        }
