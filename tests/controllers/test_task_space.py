"""The task-space QP (33)-(34): constraints, dynamics, optimality and the kinematic terms."""

import numpy as np
import pinocchio as pin
import pytest

from controllers.bounds import resolve_empty_intervals
from controllers.registry import bounds_provider
from controllers.robot import arm_limits, baxter_arm
from controllers.task_space import (
    TaskSpaceController,
    TaskSpaceGains,
    TaskSpaceQP,
    TaskSpaceQPError,
)
from tests.controllers.baxter_task import ACC, FRAME, Q_TARGET, TAU_MAX, target_pose


@pytest.fixture(scope="module")
def model():
    return baxter_arm("right")


@pytest.fixture(scope="module")
def controller(model):
    target = target_pose(model)
    bounds = bounds_provider("viability_x2", arm_limits(model, ACC), 0.01)
    return TaskSpaceController(model, FRAME, target, Q_TARGET, TAU_MAX, bounds)


def states(model, count, seed=0):
    rng = np.random.default_rng(seed)
    lo, hi = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
    for _ in range(count):
        q = lo + 0.1 + (hi - lo - 0.2) * rng.random(model.nv)
        yield q, 0.5 * rng.uniform(-1.0, 1.0, model.nv)


def test_solution_satisfies_constraints_and_dynamics(model, controller):
    tol = 1e-6
    for q, dq in states(model, 20):
        step = controller(q, dq)
        assert not step.solver_failed, step.status
        problem = controller.problem(q, dq, step.lb, step.ub)
        assert np.all(step.ddq >= step.lb - tol) and np.all(step.ddq <= step.ub + tol)
        assert np.all(np.abs(step.tau) <= TAU_MAX)
        residual = step.tau - (problem.mass @ step.ddq + problem.bias)
        assert np.max(np.abs(residual)) <= tol * (1.0 + np.max(np.abs(step.tau)))


def test_unconstrained_optimum_is_the_least_squares_solution(model, controller):
    """With inactive bounds, (33) is (J'J + w I) ddq = J'(vdot_d - Jdot dq) + w ddq_p."""
    q, dq = Q_TARGET + 0.05, np.full(model.nv, 0.05)
    problem = controller.problem(q, dq, np.full(7, -1e3), np.full(7, 1e3))
    qp = TaskSpaceQP(model.nv, 1e6, controller.gains.w)
    solution = qp.solve(problem)
    J, w = problem.jacobian, controller.gains.w
    expected = np.linalg.solve(
        J.T @ J + w * np.eye(7), J.T @ (problem.vdot_d - problem.drift) + w * problem.ddq_p
    )
    np.testing.assert_allclose(solution.ddq, expected, rtol=1e-5, atol=1e-6)


def test_postural_reference_34_is_critically_damped(model, controller):
    """``ddq = ddq_p`` from rest 0.1 rad off the posture: every joint converges without
    overshoot, as fast as critical damping with ``kp = 10`` (``(1 + w t) e^(-w t)``,
    ``w = sqrt(10)``: 8e-4 after 3 s; an over- or under-damped gain fails one of the two)."""
    h, steps = 1e-3, 3000
    q, dq = Q_TARGET + 0.1, np.zeros(model.nv)
    closest = np.inf
    for _ in range(steps):
        dq = dq + h * controller.problem(q, dq, -ACC, ACC).ddq_p
        q = q + h * dq
        closest = min(closest, float(np.min(q - Q_TARGET)))
    assert closest > 0.0
    omega = np.sqrt(TaskSpaceGains().kp)
    decay = (1.0 + omega * h * steps) * np.exp(-omega * h * steps)
    np.testing.assert_allclose(q - Q_TARGET, 0.1 * decay, rtol=0.05)


def test_task_reference_34_drives_the_pose_error_like_a_pd(model, controller):
    """Near the target, ``ee_error`` is ``J (q_d - q)`` to first order (LOCAL frame, linear
    part first), and ``vdot_d = kp e + kd de/dt`` with ``de/dt`` by finite differences."""
    pattern = np.linspace(-1.0, 1.0, model.nv)
    tiny = controller.problem(Q_TARGET + 1e-6 * pattern, np.zeros(model.nv), -ACC, ACC)
    np.testing.assert_allclose(tiny.ee_error, -1e-6 * tiny.jacobian @ pattern, atol=1e-10)
    q, dq = Q_TARGET + 1e-3 * pattern, 1e-2 * pattern[::-1]
    problem = controller.problem(q, dq, -ACC, ACC)
    eps = 1e-6
    rate = (controller.pose_error(q + eps * dq) - controller.pose_error(q - eps * dq)) / (2 * eps)
    gains = TaskSpaceGains()
    expected = gains.kp * problem.ee_error + gains.damping * rate
    np.testing.assert_allclose(problem.vdot_d, expected, atol=1e-3 * np.abs(expected).max())
    np.testing.assert_allclose(controller.pose_error(Q_TARGET), 0.0, atol=1e-12)


def test_drift_is_the_derivative_of_the_local_frame_velocity(model, controller):
    """Jdot dq = d/dt (J(q) dq) along q(t) = q + t dq, ddq = 0 (LOCAL spatial velocity)."""
    q, dq = Q_TARGET + 0.2, np.linspace(-1.0, 1.0, 7)
    data = model.createData()
    frame = model.getFrameId(FRAME)

    def velocity(t):
        return pin.computeFrameJacobian(model, data, q + t * dq, frame, pin.LOCAL) @ dq

    eps = 1e-6
    derivative = (velocity(eps) - velocity(-eps)) / (2 * eps)
    problem = controller.problem(q, dq, -ACC, ACC)
    np.testing.assert_allclose(problem.drift, derivative, atol=1e-6)
    # The task acceleration J ddq + Jdot dq is d/dt (J dq) for any ddq.
    ddq = np.linspace(2.0, -2.0, 7)
    moved = (q + eps * dq + 0.5 * eps**2 * ddq, dq + eps * ddq)
    back = (q - eps * dq + 0.5 * eps**2 * ddq, dq - eps * ddq)
    v_plus = pin.computeFrameJacobian(model, data, moved[0], frame, pin.LOCAL) @ moved[1]
    v_minus = pin.computeFrameJacobian(model, data, back[0], frame, pin.LOCAL) @ back[1]
    np.testing.assert_allclose(
        problem.jacobian @ ddq + problem.drift, (v_plus - v_minus) / (2 * eps), atol=1e-6
    )


def test_infeasible_bounds_use_the_safe_action(model):
    """Accelerations no torque can produce: the QP fails, the safe action saturates."""
    target = target_pose(model)
    limits = arm_limits(model, 1e4)

    class Forced:
        def with_info(self, q, dq):
            return resolve_empty_intervals(np.full(7, 5e3), np.full(7, 1e4), limits)

    controller = TaskSpaceController(model, FRAME, target, Q_TARGET, TAU_MAX, Forced())
    step = controller(Q_TARGET, np.zeros(7))
    assert step.solver_failed
    np.testing.assert_array_equal(np.abs(step.tau), TAU_MAX)
    with pytest.raises(TaskSpaceQPError):
        controller.qp.solve(controller.problem(Q_TARGET, np.zeros(7), step.lb, step.ub))


def test_unknown_frame(model, controller):
    with pytest.raises(ValueError, match="frame"):
        TaskSpaceController(model, "right_hand", pin.SE3.Identity(), Q_TARGET, 1.0, None)


def test_target_is_copied(model):
    """pinocchio returns references into Data: the controller must keep its own copy."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, Q_TARGET)
    reference = data.oMf[model.getFrameId(FRAME)]
    controller = TaskSpaceController(model, FRAME, reference, Q_TARGET, TAU_MAX, None)
    pin.framesForwardKinematics(model, data, np.zeros(model.nv))
    np.testing.assert_allclose(controller.pose_error(Q_TARGET), 0.0, atol=1e-12)
