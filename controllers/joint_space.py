"""Joint-space acceleration control, Section V-A: the QP (31) with the PD reference (32).

At every step the controller computes the desired acceleration (32),
``ddq_d = kp (q_r - q) - kd dq``, asks its :class:`~controllers.bounds.BoundsProvider` for
``ddq_lb <= ddq <= ddq_ub`` and solves

    minimize_ddq  ||ddq_d - ddq||^2   subject to  ddq_lb <= ddq <= ddq_ub        (31)

with Clarabel. (31) is the Euclidean projection of ``ddq_d`` onto a box, i.e.
``clip(ddq_d, lb, ub)``; the controller nevertheless solves the QP, as in the paper, and the
clip only serves as the safe action when the solver fails.

The problem is defined once in cvxpy; it is solved on the fast path of
:class:`controllers.qp.DirectQP` (Clarabel on the data cvxpy compiles, updated in place) by
default, or by ``Problem.solve`` (``path="cvxpy"``, the reference).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from .bounds import BoundsProvider
from .qp import DirectQP, check_qp_path, default_qp_path
from .simulation import ControlStep

#: Clarabel's default gap tolerances are relative to the objective and leave errors of
#: ~1e-4 rad/s^2 on (31); these solve it to ~1e-8 in about as many iterations.
CLARABEL_SETTINGS = {
    "tol_gap_abs": 1e-12,
    "tol_gap_rel": 1e-12,
    "tol_feas": 1e-12,
    "tol_ktratio": 1e-10,
}


def desired_acceleration(q, dq, q_ref, kp: float, kd: float) -> np.ndarray:
    """Eq. (32): ``ddq_d = kp (q_r - q) - kd dq``."""
    return kp * (np.asarray(q_ref) - q) - kd * np.asarray(dq)


@dataclass(frozen=True)
class QPSolution:
    """Solution of (31).

    Attributes:
        ddq: The acceleration, inside ``[lb, ub]``.
        status: cvxpy status (``"optimal"``, ...) or ``"solver_error"``.
        solver_failed: The solver failed and ``ddq`` is the safe action ``clip(ddq_d, lb, ub)``.
        residual: Largest distance of the solver's answer from the box, removed by
            projecting it onto the box (0 when ``solver_failed``).
    """

    ddq: np.ndarray
    status: str
    solver_failed: bool
    residual: float


class JointSpaceQP:
    """Problem (31) for ``n`` joints, DPP-parametrised: compiled once at construction and
    re-solved every step with new parameter values.

    Args:
        n_joints: Number of joints.
        path: ``"direct"`` (:class:`~controllers.qp.DirectQP`) or ``"cvxpy"``
            (``Problem.solve``); :func:`~controllers.qp.default_qp_path` when ``None``.
    """

    def __init__(self, n_joints: int, path: str | None = None) -> None:
        self.n_joints = n_joints
        self.path = check_qp_path(path or default_qp_path())
        self._ddq = cp.Variable(n_joints, name="ddq")
        self._desired = cp.Parameter(n_joints, name="ddq_desired")
        self._lb = cp.Parameter(n_joints, name="ddq_lb")
        self._ub = cp.Parameter(n_joints, name="ddq_ub")
        self.problem = cp.Problem(
            cp.Minimize(cp.sum_squares(self._desired - self._ddq)),
            [self._lb <= self._ddq, self._ddq <= self._ub],
        )
        if not self.problem.is_dcp(dpp=True):  # type: ignore[call-arg]
            raise RuntimeError("problem (31) must be DPP so that cvxpy compiles it once")
        # The first solve compiles the problem: do it now, not inside the first control step.
        self._desired.value = np.zeros(n_joints)
        self._lb.value = -np.ones(n_joints)
        self._ub.value = np.ones(n_joints)
        self._direct = None
        if self.path == "direct":
            parameters = (self._desired, self._lb, self._ub)
            self._direct = DirectQP(self.problem, parameters, (self._ddq,), CLARABEL_SETTINGS)
        else:
            self._solve_cvxpy(self._desired.value, self._lb.value, self._ub.value)

    def _solve_cvxpy(self, ddq_desired, lb, ub) -> tuple[str, np.ndarray | None]:
        """(31) through ``Problem.solve``: cvxpy's status and ``ddq`` (``None`` if none)."""
        self._desired.value = ddq_desired
        self._lb.value = lb
        self._ub.value = ub
        try:
            self.problem.solve(solver=cp.CLARABEL, **CLARABEL_SETTINGS)
        except cp.SolverError:
            return "solver_error", None
        return self.problem.status, self._ddq.value

    def solve(self, ddq_desired, lb, ub) -> QPSolution:
        """Solve (31); on solver failure return the safe action ``clip(ddq_d, lb, ub)``.

        ``lb <= ub`` is required (the bounds providers guarantee it).
        """
        if self._direct is None:
            status, raw = self._solve_cvxpy(ddq_desired, lb, ub)
        else:
            solution = self._direct.solve((ddq_desired, lb, ub))
            status = solution.status
            raw = None if solution.values is None else solution.values[0]
        if status != cp.OPTIMAL or raw is None:
            return QPSolution(np.clip(ddq_desired, lb, ub), status, True, 0.0)
        ddq = np.clip(raw, lb, ub)
        return QPSolution(ddq, status, False, float(np.max(np.abs(raw - ddq))))


class JointSpaceController:
    """The controller of Section V-A: (32) tracked through (31) within a provider's bounds.

    ``qp_path`` chooses how (31) is solved (:class:`JointSpaceQP`)."""

    def __init__(
        self, bounds: BoundsProvider, q_ref, kp: float, kd: float, qp_path: str | None = None
    ) -> None:
        self.bounds = bounds
        self.q_ref = np.array(q_ref, dtype=float)
        if self.q_ref.shape != (bounds.limits.n_joints,):
            raise ValueError(
                f"q_ref has shape {self.q_ref.shape}, expected ({bounds.limits.n_joints},)"
            )
        self.kp = kp
        self.kd = kd
        self.qp = JointSpaceQP(bounds.limits.n_joints, qp_path)

    def __call__(self, q, dq) -> ControlStep:
        """One control step: bounds, (32), (31); timed from bounds to QP solution."""
        start = time.perf_counter()
        bounds = self.bounds.with_info(q, dq)
        desired = desired_acceleration(q, dq, self.q_ref, self.kp, self.kd)
        solution = self.qp.solve(desired, bounds.lb, bounds.ub)
        seconds = time.perf_counter() - start
        return ControlStep(
            solution.ddq,
            bounds.lb,
            bounds.ub,
            bounds.repaired,
            solution.status,
            solution.solver_failed,
            seconds,
        )
