"""Simulating the Fig. 5 configuration: the controller (33)-(34) of one bounds method, its
torque (or acceleration) held over each step, the arm integrated by
:class:`~controllers.dynamics_simulation.TorqueSimulator` (RK4, ``N_SUBSTEPS`` sub-steps)."""

from __future__ import annotations

import numpy as np

from ..dynamics_simulation import TorqueSimulator, rollout
from ..registry import bounds_provider, takes_error_model
from ..task_space import TaskSpaceController, TaskSpaceStep
from .outputs import TaskSpaceRun
from .task_space_config import FRAME, GAINS, N_SUBSTEPS, TaskSpaceScenario
from .task_space_robust import drift_errors


def controller(scenario: TaskSpaceScenario, method: str) -> TaskSpaceController:
    """The controller (33)-(34) with ``method``'s bounds (a method that takes an error model,
    :func:`~controllers.registry.takes_error_model`: against the drift)."""
    errors = (
        drift_errors(scenario.model, scenario.held_torque_drift)
        if takes_error_model(method)
        else None
    )
    bounds = bounds_provider(method, scenario.limits, scenario.dt, errors)
    return TaskSpaceController(
        scenario.model,
        FRAME,
        scenario.target(),
        scenario.q_desired,
        scenario.tau_max,
        bounds,
        GAINS,
    )


def simulate(scenario: TaskSpaceScenario, method: str, hold: str = "torque") -> TaskSpaceRun:
    """Run ``scenario`` with ``method``'s bounds (``hold``: see :class:`TorqueSimulator`)."""
    control = controller(scenario, method)
    steps: list[TaskSpaceStep] = []

    def policy(q, dq):
        steps.append(control(q, dq))
        return steps[-1].tau

    simulator = TorqueSimulator(scenario.model, scenario.dt, N_SUBSTEPS, hold)
    model = scenario.model
    trajectory = rollout(simulator, policy, scenario.q0, np.zeros(model.nv), scenario.n_steps)
    return TaskSpaceRun(trajectory, tuple(steps), control.bounds.dt)
