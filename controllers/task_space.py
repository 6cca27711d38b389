"""Task-space inverse-dynamics controller: the QP (33) with the references (34), Section V-B.

At each control step the controller solves, over torques ``tau`` and accelerations ``ddq``,

    minimise    ||vdot_d - J ddq - Jdot dq||^2 + w ||ddq_p - ddq||^2
    subject to  tau = M(q) ddq + h(q, dq),  ddq_lb <= ddq <= ddq_ub,  |tau| <= tau_max,   (33)

with the end-effector and postural references

    vdot_d = kp log(H(q)^-1 H_d) - kd J dq,     ddq_p = kp (q_r - q) - kd dq.             (34)

Frames. ``log(H^-1 H_d)`` (``pinocchio.log6(H.actInv(H_d))``) is a twist expressed in the
current end-effector frame, so ``J`` is the frame Jacobian in ``pinocchio.LOCAL`` and
``J dq`` the frame's spatial velocity in that frame. ``Jdot dq`` is the time derivative of
``J(q) dq`` at ``ddq = 0``: the frame's *spatial* acceleration in ``LOCAL`` from
``forwardKinematics(q, dq, 0)`` (``pinocchio.getFrameAcceleration``), not the classical
acceleration (which adds ``omega x v`` to the linear part and is the derivative of another
quantity). Then ``J ddq + Jdot dq = d/dt (J dq)`` exactly.

The QP is a ``cvxpy`` problem in disciplined parametrised programming (DPP) form, compiled
once and solved by Clarabel: ``M, h, J``, the constant term ``vdot_d - Jdot dq``, ``ddq_p``
and the bounds are :class:`cvxpy.Parameter` s; the task residual is an auxiliary variable
``e = J ddq - (vdot_d - Jdot dq)`` so that the quadratic objective has constant weights.
By default it is solved on the fast path of :class:`controllers.qp.DirectQP` (Clarabel on
the data cvxpy compiles, updated in place), or by ``Problem.solve`` (``path="cvxpy"``, the
reference).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import pinocchio as pin

from .bounds import BoundsProvider
from .qp import DirectQP, check_qp_path, default_qp_path

#: cvxpy statuses accepted as a solution.
SOLVED = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)


class TaskSpaceQPError(RuntimeError):
    """The QP (33) has no solution (e.g. acceleration bounds the torque limits cannot meet)."""


@dataclass(frozen=True)
class TaskSpaceGains:
    """Gains of (34) and the postural weight of (33); the paper's values by default.

    Attributes:
        kp: Proportional gain [1/s^2].
        kd: Derivative gain [1/s]; ``2 sqrt(kp)`` (critical damping) when ``None``.
        w: Weight of the postural task.
    """

    kp: float = 10.0
    kd: float | None = None
    w: float = 1e-3

    @property
    def damping(self) -> float:
        """The derivative gain actually used."""
        return 2.0 * math.sqrt(self.kp) if self.kd is None else self.kd


@dataclass(frozen=True)
class TaskSpaceProblem:
    """Numerical data of one instance of (33).

    Attributes:
        mass: Joint-space inertia matrix ``M(q)``, ``(n, n)``, symmetric.
        bias: Bias forces ``h(q, dq)``, ``(n,)``.
        jacobian: End-effector frame Jacobian ``J(q)`` in ``LOCAL``, ``(6, n)``.
        drift: ``Jdot dq`` (spatial acceleration at ``ddq = 0``, ``LOCAL``), ``(6,)``.
        vdot_d: Desired end-effector acceleration (34), ``(6,)``.
        ddq_p: Desired postural acceleration (34), ``(n,)``.
        ddq_lb: Lower acceleration bounds, ``(n,)``.
        ddq_ub: Upper acceleration bounds, ``(n,)``.
        ee_error: ``log(H^-1 H_d)`` (linear part first, as pinocchio), ``(6,)``.
    """

    mass: np.ndarray
    bias: np.ndarray
    jacobian: np.ndarray
    drift: np.ndarray
    vdot_d: np.ndarray
    ddq_p: np.ndarray
    ddq_lb: np.ndarray
    ddq_ub: np.ndarray
    ee_error: np.ndarray


@dataclass(frozen=True)
class TaskSpaceSolution:
    """Solution of (33).

    Attributes:
        tau: Joint torques.
        ddq: Joint accelerations.
        status: The cvxpy status (one of :data:`SOLVED`).
        objective: Optimal value of (33).
    """

    tau: np.ndarray
    ddq: np.ndarray
    status: str
    objective: float


class TaskSpaceQP:
    """The QP (33) for ``n`` joints, compiled once (DPP) and re-solved with new data.

    Args:
        n: Number of joints.
        tau_max: Torque limits, scalar or ``(n,)``.
        w: Postural weight of (33).
        path: ``"direct"`` (:class:`~controllers.qp.DirectQP`) or ``"cvxpy"``
            (``Problem.solve``); :func:`~controllers.qp.default_qp_path` when ``None``.
    """

    def __init__(self, n: int, tau_max, w: float, path: str | None = None) -> None:
        self.path = check_qp_path(path or default_qp_path())
        tau_max = np.broadcast_to(np.asarray(tau_max, dtype=float), (n,))
        self.tau = cp.Variable(n, name="tau")
        self.ddq = cp.Variable(n, name="ddq")
        residual = cp.Variable(6, name="e")
        self.mass = cp.Parameter((n, n), name="M")
        self.bias = cp.Parameter(n, name="h")
        self.jacobian = cp.Parameter((6, n), name="J")
        self.task = cp.Parameter(6, name="vdot_d - Jdot dq")
        self.ddq_p = cp.Parameter(n, name="ddq_p")
        self.ddq_lb = cp.Parameter(n, name="ddq_lb")
        self.ddq_ub = cp.Parameter(n, name="ddq_ub")
        objective = cp.sum_squares(residual) + w * cp.sum_squares(self.ddq - self.ddq_p)
        constraints = [
            residual == self.jacobian @ self.ddq - self.task,
            self.tau == self.mass @ self.ddq + self.bias,
            self.ddq >= self.ddq_lb,
            self.ddq <= self.ddq_ub,
            cp.abs(self.tau) <= tau_max,
        ]
        self.problem = cp.Problem(cp.Minimize(objective), constraints)
        if not self.problem.is_dpp():
            raise RuntimeError("problem (33) must be DPP so that cvxpy compiles it once")
        self._parameters = (
            self.mass,
            self.bias,
            self.jacobian,
            self.task,
            self.ddq_p,
            self.ddq_lb,
            self.ddq_ub,
        )
        # The first solve compiles the problem: do it now, not inside the first control step.
        zeros = np.zeros(n)
        warm_up = TaskSpaceProblem(
            np.eye(n),
            zeros,
            np.zeros((6, n)),
            np.zeros(6),
            np.zeros(6),
            zeros,
            -np.ones(n),
            np.ones(n),
            np.zeros(6),
        )
        self._direct = None
        if self.path == "direct":
            self._assign(warm_up)
            self._direct = DirectQP(self.problem, self._parameters, (self.tau, self.ddq))
        else:
            self.solve(warm_up)

    @staticmethod
    def _values(problem: TaskSpaceProblem) -> tuple[np.ndarray, ...]:
        """The parameter values of ``problem``, in the order of ``_parameters``."""
        return (
            problem.mass,
            problem.bias,
            problem.jacobian,
            problem.vdot_d - problem.drift,
            problem.ddq_p,
            problem.ddq_lb,
            problem.ddq_ub,
        )

    def _assign(self, problem: TaskSpaceProblem) -> None:
        for parameter, value in zip(self._parameters, self._values(problem), strict=True):
            parameter.value = value

    def solve(self, problem: TaskSpaceProblem) -> TaskSpaceSolution:
        """Solve one instance; raises :class:`TaskSpaceQPError` if Clarabel finds none
        (``cvxpy.SolverError`` on the cvxpy path when Clarabel fails outright)."""
        if self._direct is not None:
            direct = self._direct.solve(self._values(problem))
            if direct.status not in SOLVED or direct.values is None:
                raise TaskSpaceQPError(f"QP (33) {direct.status}")
            tau, ddq = direct.values
            return TaskSpaceSolution(tau, ddq, direct.status, direct.objective)
        self._assign(problem)
        self.problem.solve(solver=cp.CLARABEL)
        if self.problem.status not in SOLVED:
            raise TaskSpaceQPError(f"QP (33) {self.problem.status}")
        return TaskSpaceSolution(
            tau=np.array(self.tau.value),
            ddq=np.array(self.ddq.value),
            status=self.problem.status,
            objective=float(self.problem.value),
        )


@dataclass(frozen=True)
class TaskSpaceStep:
    """One control step of :class:`TaskSpaceController`.

    Attributes:
        tau: Torque to apply, within ``[-tau_max, tau_max]``.
        ddq: The QP's acceleration (the safe action's when ``solver_failed``).
        lb: Acceleration lower bounds given to the QP (after the incompatibility rule).
        ub: Acceleration upper bounds.
        repaired: Per joint, where the provider's interval was empty.
        ee_error: ``log(H^-1 H_d)`` at the step's state.
        status: cvxpy status, or the error when the QP failed.
        solver_failed: Whether the QP failed and the safe torque was applied.
        seconds: Wall time from the bounds to the torque.
        acc_error: Per joint, the acceleration error the bounds protect against (robust
            providers; ``None`` otherwise).
        lowered: Per joint, where a robust provider had no robust kernel for the error and
            lowered it (``None`` for the other providers).
    """

    tau: np.ndarray
    ddq: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    repaired: np.ndarray
    ee_error: np.ndarray
    status: str
    solver_failed: bool
    seconds: float
    acc_error: np.ndarray | None = None
    lowered: np.ndarray | None = None


class TaskSpaceController:
    """(33)-(34) on a ``pinocchio.Model`` within the acceleration bounds of a provider.

    The applied torque is the QP's, clipped to ``[-tau_max, tau_max]`` (it is inside up to
    the solver tolerance, and actuators saturate anyway). If the QP fails, the safe action is
    the postural acceleration projected on the bounds, ``a = clip(ddq_p, lb, ub)``, with
    ``tau = clip(M a + h, -tau_max, tau_max)``; such steps are flagged ``solver_failed``.

    Args:
        model: The robot.
        frame: Name of the end-effector frame (e.g. ``"right_gripper"``).
        target: Desired pose ``H_d`` (world to end effector).
        q_r: Postural reference ``q_r`` of (34).
        tau_max: Torque limits of (33), scalar or ``(nv,)``.
        bounds: Acceleration bounds ``(q, dq) -> AccelerationBounds`` (``with_info`` of a
            :class:`~controllers.bounds.BoundsProvider`).
        gains: Gains and weight; the paper's by default.
        qp_path: How (33) is solved (:class:`TaskSpaceQP`).
    """

    def __init__(
        self,
        model: pin.Model,
        frame: str,
        target: pin.SE3,
        q_r,
        tau_max,
        bounds: BoundsProvider,
        gains: TaskSpaceGains | None = None,
        qp_path: str | None = None,
    ) -> None:
        if not model.existFrame(frame):
            raise ValueError(f"model has no frame {frame!r}")
        self.model = model
        self.data = model.createData()
        self.frame_id = model.getFrameId(frame)
        self.target = pin.SE3(target)
        self.q_r = np.array(q_r, dtype=float)
        rows, cols = np.indices((model.nv, model.nv))
        #: Index of the upper-triangle entry ``(min(i, j), max(i, j))`` for each ``(i, j)``.
        self._upper = (np.minimum(rows, cols), np.maximum(rows, cols))
        self.tau_max = np.broadcast_to(np.asarray(tau_max, dtype=float), (model.nv,)).copy()
        self.bounds = bounds
        self.gains = gains or TaskSpaceGains()
        self.qp = TaskSpaceQP(model.nv, self.tau_max, self.gains.w, qp_path)

    def pose_error(self, q) -> np.ndarray:
        """``log(H(q)^-1 H_d)`` in the end-effector frame (linear part first)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return pin.log6(self.data.oMf[self.frame_id].actInv(self.target)).vector.copy()

    def problem(self, q, dq, ddq_lb, ddq_ub) -> TaskSpaceProblem:
        """The data of (33) at the state ``(q, dq)`` with the given acceleration bounds.

        Pinocchio's separate algorithms (kinematics at ``ddq = 0``, the frame Jacobian, CRBA,
        RNEA), not one ``computeAllTerms`` pass: that pass is no faster (measured in
        ``docs/realtime.md``, "The task-space model terms") and rounds ``M, h, J`` differently
        (within 1.4e-14), which the Fig. 5 loop amplifies as it amplifies the last bit of
        ``q0``.
        """
        model, data, frame = self.model, self.data, self.frame_id
        kp, kd = self.gains.kp, self.gains.damping
        pin.forwardKinematics(model, data, q, dq, np.zeros(model.nv))
        pin.updateFramePlacement(model, data, frame)
        drift = pin.getFrameAcceleration(model, data, frame, pin.LOCAL).vector.copy()
        ee_error = pin.log6(data.oMf[frame].actInv(self.target)).vector.copy()
        jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL).copy()
        mass = pin.crba(model, data, q)[self._upper]  # CRBA fills the upper triangle
        bias = pin.nonLinearEffects(model, data, q, dq).copy()
        return TaskSpaceProblem(
            mass=mass,
            bias=bias,
            jacobian=jacobian,
            drift=drift,
            vdot_d=kp * ee_error - kd * (jacobian @ dq),
            ddq_p=kp * (self.q_r - q) - kd * dq,
            ddq_lb=np.asarray(ddq_lb, dtype=float),
            ddq_ub=np.asarray(ddq_ub, dtype=float),
            ee_error=ee_error,
        )

    def __call__(self, q, dq) -> TaskSpaceStep:
        """One control step: bounds, (34), (33); timed from the bounds to the torque."""
        start = time.perf_counter()
        bounds = self.bounds.with_info(q, dq)
        problem = self.problem(q, dq, bounds.lb, bounds.ub)
        try:
            solution = self.qp.solve(problem)
            tau, ddq, status, solver_failed = solution.tau, solution.ddq, solution.status, False
        except (TaskSpaceQPError, cp.SolverError) as error:
            ddq = np.clip(problem.ddq_p, bounds.lb, bounds.ub)
            tau, status, solver_failed = problem.mass @ ddq + problem.bias, str(error), True
        return TaskSpaceStep(
            tau=np.clip(tau, -self.tau_max, self.tau_max),
            ddq=ddq,
            lb=bounds.lb,
            ub=bounds.ub,
            repaired=bounds.repaired,
            ee_error=problem.ee_error,
            status=status,
            solver_failed=solver_failed,
            seconds=time.perf_counter() - start,
            acc_error=bounds.acc_error,
            lowered=bounds.lowered,
        )
