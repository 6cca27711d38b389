"""One differential-IK step in pink and in mink, as each library's users write it.

A step takes the configuration ``q`` and the last velocity command ``v_prev``, hands
``v_prev`` to the limits that need it (``set_last_integration(v_prev, dt)``, as pink's
``AccelerationLimit`` takes it), builds the library's QP (``build_ik``: the tasks' cost,
the limits as ``G dq <= h`` on the displacement ``dq = dt v``) and solves it through
qpsolvers. It returns the velocity ``dq / dt``, or ``None`` where the solver found no
solution. The tasks (:class:`IKTask`): ``reach``, the position of :data:`EE_FRAME` (no
orientation), and ``limits``, a joint posture. pink and mink are imported by the caller's
factories (:mod:`controllers.scenarios.ik`), after :mod:`controllers.peers` checked them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..ik.robot_models import TOOL_FRAME

#: The frame whose position the ``reach`` task drives: the tool frame, a frame of the
#: pinocchio model and a body of the MuJoCo model.
EE_FRAME = TOOL_FRAME
#: The tasks: the end-effector position, or the joint posture.
TASKS = ("reach", "limits")
#: Tikhonov damping of both libraries' QPs (their default).
DAMPING = 1e-12
#: Settings of each QP solver (by qpsolvers name). daqp's primal tolerance: at its default
#: 1e-6 on ``G dq <= h`` a displacement may pass a row by up to 1e-6 rad, a command change
#: up to 1e-4 rad/s past its bound at 100 Hz. Measured on this scenario (docs/ik_scenario.md):
#: 1e-8 still lets 7.4e-5 rad/s^2 through at 100 Hz, 1e-12 makes daqp fail on steps the
#: exact limit leaves feasible, 1e-9 holds every row to 3e-10.
SOLVER_SETTINGS: dict[str, dict[str, Any]] = {"daqp": {"primal_tol": 1e-9}}


def _with_last_integration(limits: list) -> list:
    """The limits that take the last command (``set_last_integration``)."""
    return [limit for limit in limits if callable(getattr(limit, "set_last_integration", None))]


@dataclass
class IKStep:
    """One library's IK step (module docstring) on its ``model`` for ``task``: ``limits`` the
    library's limits, ``solver`` a qpsolvers name. Subclasses give the library's pieces
    (:meth:`_library`)."""

    model: Any
    task: str
    limits: list
    solver: str
    _stateful: list = field(init=False)

    def __post_init__(self) -> None:
        self._configuration, self._task, self._build_ik, self._pose = self._library()
        self._stateful = _with_last_integration(self.limits)

    def _library(self) -> tuple[Any, Any, Callable, Callable]:
        """The configuration, the task, ``build_ik`` and the pose of a position target."""
        raise NotImplementedError

    def set_target(self, target: np.ndarray) -> None:
        """An end-effector position ``(3,)`` (``reach``) or a posture ``(nq,)`` (``limits``)."""
        target = np.asarray(target, dtype=float)
        self._task.set_target(self._pose(target) if self.task == "reach" else target)

    def __call__(self, q: np.ndarray, v_prev: np.ndarray, dt: float) -> np.ndarray | None:
        """The velocity command at ``q`` after ``v_prev``; ``None``: the QP has no solution."""
        import qpsolvers

        for limit in self._stateful:
            limit.set_last_integration(v_prev, dt)
        self._configuration.update(q)
        problem = self._build_ik(
            self._configuration, [self._task], dt, damping=DAMPING, limits=self.limits
        )
        settings = SOLVER_SETTINGS.get(self.solver, {})
        result = qpsolvers.solve_problem(problem, solver=self.solver, **settings)
        if not result.found or result.x is None:
            return None
        return result.x / dt


class PinkStep(IKStep):
    """pink's IK step on a ``pinocchio.Model``, ``limits`` a list of ``pink.limits.Limit``."""

    def _library(self) -> tuple[Any, Any, Callable, Callable]:
        import pink
        import pinocchio as pin

        configuration = pink.Configuration(
            self.model, self.model.createData(), pin.neutral(self.model)
        )
        if self.task == "reach":
            task = pink.tasks.FrameTask(EE_FRAME, position_cost=1.0, orientation_cost=0.0)
        else:
            task = pink.tasks.PostureTask(cost=1.0)
        return configuration, task, pink.build_ik, lambda p: pin.SE3(np.eye(3), p)


class MinkStep(IKStep):
    """mink's IK step on a ``mujoco.MjModel``, ``limits`` a list of ``mink.Limit``."""

    def _library(self) -> tuple[Any, Any, Callable, Callable]:
        import mink

        configuration = mink.Configuration(self.model)
        task: mink.Task
        if self.task == "reach":
            task = mink.FrameTask(EE_FRAME, "body", position_cost=1.0, orientation_cost=0.0)
        else:
            task = mink.PostureTask(self.model, cost=1.0)
        return configuration, task, mink.build_ik, mink.SE3.from_translation
