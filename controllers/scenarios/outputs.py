"""What a scenario returns: its summary (JSON-ready) and its trajectories (for ``.npz``), and
the record of one simulated Fig. 5 method that the scenario's measurements read."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..dynamics_simulation import TorqueTrajectory
from ..task_space import TaskSpaceStep
from .metrics import MethodError, Metrics, method_lines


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


def settling_lines(methods: Mapping[str, Metrics | MethodError], width: int, what: str) -> list:
    """The printed settling table (:class:`~controllers.scenarios.metrics.SettlingMetrics`,
    each method's ``settling``): acceleration jumps, RMS after the first contact, time to
    rest ("never" where a joint does not come to rest) and the rest gap."""
    title = f"settling, {what} (contact: within 1e-6 of the range; rest: 1e-9 of dq_max, ddq_max)"
    header = (
        f"{'method':<{width}}{'jumps':>8}{'rms after contact':>19}"
        f"{'rest time':>11}{'rest gap':>12}{'gap/range':>11}"
    )

    def row(m) -> str:
        s = m.settling
        rest = "never" if s.rest_time is None else format(s.rest_time, ".3f")
        return (
            f"{s.acceleration_jumps:>8d}"
            f"{format_number(s.acceleration_rms_after_contact, '.4g'):>19}{rest:>11}"
            f"{format_number(s.rest_gap, '.3g'):>12}{format_number(s.rest_gap_relative, '.3g'):>11}"
        )

    return [title, header, *method_lines(methods, width, row)]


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
