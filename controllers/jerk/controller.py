"""The joint-space controller of Section V-A on a jerk-limited joint.

At step ``k`` the controller computes the PD acceleration (32) toward the reference of that
step and, for an :class:`~controllers.jerk.providers.IntervalMethod`, solves QP (31) within the
method's interval at the state ``(q, dq, ddq_prev)``; a
:class:`~controllers.jerk.providers.DirectMethod` computes the command itself. A method
without a position term tracks the reference clipped into the position limits. The previous
acceleration is the controller's own last command (the robot holds it over the step), so
the controller is stateful: one instance per run.
"""

from __future__ import annotations

import time

import numpy as np

from ..joint_space import JointSpaceQP, desired_acceleration
from ..simulation import ControlStep
from .providers import DirectMethod, IntervalMethod, JerkMethod


class JerkJointSpaceController:
    """(32) through (31) within a jerk method's bounds, remembering the last command.

    Args:
        method: The method (:func:`controllers.registry.jerk_method`).
        references: Reference positions of each step, shape ``(N, n)``; after the last
            step the last one is kept.
        kp, kd: Gains of (32).
        ddq0: The acceleration held before the first step (the initial ``ddq_prev``).
    """

    def __init__(self, method: JerkMethod, references, kp: float, kd: float, ddq0) -> None:
        n = method.limits.n_joints
        self.method = method
        self.references = np.array(references, dtype=float)
        if self.references.ndim != 2 or self.references.shape[1] != n:
            raise ValueError(f"references must have shape (N, {n}), got {self.references.shape}")
        self.kp, self.kd = kp, kd
        self.ddq_prev = np.array(ddq0, dtype=float)
        if self.ddq_prev.shape != (n,):
            raise ValueError(f"ddq0 must have shape ({n},), got {self.ddq_prev.shape}")
        self._bounded = method if isinstance(method, IntervalMethod) else None
        self._direct = method if isinstance(method, DirectMethod) else None
        self.qp = None if self._bounded is None else JointSpaceQP(n)
        self.step_index = 0
        #: Wall time of each step's interval alone (an interval method's), up to QP (31) [s].
        self.bounds_seconds: list[float] = []

    def __call__(self, q, dq) -> ControlStep:
        """One control step, timed from the PD acceleration (32) to the command; an interval
        method's interval is also timed alone (:attr:`bounds_seconds`)."""
        q_ref = self.references[min(self.step_index, len(self.references) - 1)]
        if not self.method.position_term:
            q_ref = np.clip(q_ref, self.method.limits.q_min, self.method.limits.q_max)
        start = time.perf_counter()
        desired = desired_acceleration(q, dq, q_ref, self.kp, self.kd)
        if self._bounded is not None and self.qp is not None:
            before = time.perf_counter()
            lb, ub, repaired = self._bounded.interval(q, dq, self.ddq_prev)
            self.bounds_seconds.append(time.perf_counter() - before)
            solution = self.qp.solve(desired, lb, ub)
            seconds = time.perf_counter() - start
            ddq, status, failed = solution.ddq, solution.status, solution.solver_failed
        else:
            assert self._direct is not None
            ddq = self._direct.command(q, dq, self.ddq_prev, q_ref, desired)
            seconds = time.perf_counter() - start
            lb, ub, repaired = self._unchanged(q, dq)
            status, failed = "direct", False
        self.ddq_prev = np.array(ddq, dtype=float)
        self.step_index += 1
        return ControlStep(ddq, lb, ub, repaired, status, failed, seconds)

    def _unchanged(self, q, dq):
        """A direct method's interval, recorded untimed; NaN for one without an interval."""
        interval = self.method.interval(q, dq, self.ddq_prev)
        if interval is None:
            nan = np.full(self.method.limits.n_joints, np.nan)
            return nan, nan, np.zeros(nan.shape, dtype=bool)
        return interval
