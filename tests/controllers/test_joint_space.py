"""Tests of controllers.joint_space: the QP (31) and the PD reference (32)."""

import cvxpy as cp
import numpy as np
import pytest

from controllers.joint_space import JointSpaceController, JointSpaceQP, desired_acceleration
from controllers.registry import bounds_provider
from core import JointLimits


@pytest.fixture(scope="module")
def qp():
    return JointSpaceQP(7)


def test_problem_is_dpp(qp):
    assert qp.problem.is_dcp(dpp=True)


def test_qp_is_the_projection_onto_random_boxes(qp):
    rng = np.random.default_rng(1)
    for _ in range(40):
        lb = rng.uniform(-20.0, 5.0, 7)
        ub = lb + rng.uniform(0.0, 10.0, 7) * (rng.random(7) > 0.2)  # some lb == ub
        desired = rng.normal(0.0, 30.0, 7)
        solution = qp.solve(desired, lb, ub)
        assert solution.status == cp.OPTIMAL and not solution.solver_failed
        np.testing.assert_allclose(solution.ddq, np.clip(desired, lb, ub), atol=1e-6)
        assert (solution.ddq >= lb).all() and (solution.ddq <= ub).all()
        assert solution.residual < 1e-8


def test_solver_failure_falls_back_to_the_clipped_desired_acceleration(monkeypatch):
    qp = JointSpaceQP(7, "cvxpy")

    def fail(*args, **kwargs):
        raise cp.SolverError("forced")

    monkeypatch.setattr(qp.problem, "solve", fail)
    desired, lb, ub = np.full(7, 30.0), np.full(7, -1.0), np.full(7, 2.0)
    solution = qp.solve(desired, lb, ub)
    assert solution.solver_failed and solution.status == "solver_error"
    np.testing.assert_array_equal(solution.ddq, ub)


def test_desired_acceleration_is_eq_32():
    ddq = desired_acceleration(np.array([1.0, 0.0]), np.array([0.5, -1.0]), [2.0, 0.0], 100, 20)
    np.testing.assert_allclose(ddq, [100 * 1.0 - 20 * 0.5, 20.0])


def test_controller_step_tracks_within_the_bounds():
    limits = JointLimits([-2.0, -1.0], [2.0, 1.0], [2.0, 1.0], [12.0, 5.0])
    controller = JointSpaceController(
        bounds_provider("naive", limits, 0.01), [2.1, 0.0], 1000.0, 2.0 * np.sqrt(1000.0)
    )
    step = controller(np.array([0.0, 0.5]), np.array([1.0, 0.0]))
    np.testing.assert_allclose(step.ddq, [12.0, -5.0], atol=1e-7)
    assert (step.lb <= step.ddq).all() and (step.ddq <= step.ub).all()
    assert not step.repaired.any() and not step.solver_failed and step.seconds > 0.0


def test_controller_refuses_a_reference_of_the_wrong_size():
    limits = JointLimits(-1.0, 1.0, 1.0, [5.0] * 3)
    with pytest.raises(ValueError, match="q_ref"):
        JointSpaceController(bounds_provider("viability", limits, 0.01), [0.0, 0.0], 1.0, 1.0)
