"""The fast QP path (controllers.qp.DirectQP) against cvxpy's Problem.solve on the same problems.

The reference is cvxpy solving the QPs (31) and (33) itself; both paths must agree on the
status of every instance and on the solution where there is one, over thousands of random
instances, feasible and not.
"""

import dataclasses

import cvxpy as cp
import numpy as np
import pytest

from controllers import qp as qp_module
from controllers.joint_space import JointSpaceController, JointSpaceQP, desired_acceleration
from controllers.qp import QP_PATHS, DirectQP, DirectSolution, default_qp_path, qp_path
from controllers.registry import bounds_provider
from controllers.robot import baxter_arm
from controllers.task_space import (
    TaskSpaceController,
    TaskSpaceProblem,
    TaskSpaceQP,
    TaskSpaceQPError,
)
from core import JointLimits
from tests.controllers.baxter_task import ACC, FRAME, Q_TARGET, TAU_MAX, target_pose

TOL = 1e-6


def random_boxes(rng, count, n=7):
    """Boxes of (31): wide, narrow, degenerate (lb == ub) and, one in 20, empty (lb > ub)."""
    for _ in range(count):
        lb = rng.uniform(-20.0, 5.0, n)
        ub = lb + rng.uniform(0.0, 10.0, n) * (rng.random(n) > 0.2)
        if rng.random() < 0.05:
            ub[rng.integers(n)] = lb.min() - 1.0
        yield rng.normal(0.0, 30.0, n), lb, ub


def test_joint_space_paths_agree_on_random_instances():
    direct, reference = JointSpaceQP(7, "direct"), JointSpaceQP(7, "cvxpy")
    statuses = set()
    for desired, lb, ub in random_boxes(np.random.default_rng(20), 2000):
        fast, slow = direct.solve(desired, lb, ub), reference.solve(desired, lb, ub)
        assert fast.status == slow.status
        assert fast.solver_failed == slow.solver_failed
        np.testing.assert_allclose(fast.ddq, slow.ddq, rtol=0.0, atol=TOL)
        assert fast.residual == pytest.approx(slow.residual, abs=TOL)
        statuses.add(fast.status)
    assert statuses == {cp.OPTIMAL, cp.INFEASIBLE}


def test_a_probed_map_serves_problems_of_the_same_structure():
    """A second (31) of the same size reuses the map (checked against its own cvxpy data at
    construction) and still solves as cvxpy does; another size gets its own map."""
    first, second, other = (JointSpaceQP(n, "direct") for n in (4, 4, 5))
    assert second._direct.map is first._direct.map
    assert other._direct.map is not first._direct.map
    reference = JointSpaceQP(4, "cvxpy")
    for desired, lb, ub in random_boxes(np.random.default_rng(4), 200, n=4):
        fast, slow = second.solve(desired, lb, ub), reference.solve(desired, lb, ub)
        assert fast.status == slow.status
        np.testing.assert_allclose(fast.ddq, slow.ddq, rtol=0.0, atol=TOL)


@pytest.fixture(scope="module")
def model():
    return baxter_arm("right")


@pytest.fixture(scope="module")
def controller(model):
    return TaskSpaceController(
        model, FRAME, target_pose(model), Q_TARGET, TAU_MAX, None, qp_path="cvxpy"
    )


def random_task_problems(model, controller, rng, count):
    """Instances of (33) at random states; one in 20 asks for accelerations no torque gives."""
    lo, hi = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
    for _ in range(count):
        q = lo + 0.1 + (hi - lo - 0.2) * rng.random(model.nv)
        dq = rng.uniform(-1.5, 1.5, model.nv)
        lb = -ACC * rng.uniform(0.0, 1.0, model.nv)
        ub = ACC * rng.uniform(0.0, 1.0, model.nv)
        if rng.random() < 0.05:
            lb = ub = np.full(model.nv, 1e4)
        yield controller.problem(q, dq, lb, ub)


def outcome(qp: TaskSpaceQP, problem: TaskSpaceProblem):
    """The solution, or the status of the failure (cvxpy's solver error as its status)."""
    try:
        return qp.solve(problem)
    except TaskSpaceQPError as error:
        return str(error)
    except cp.SolverError:
        return "QP (33) solver_error"


def test_task_space_paths_agree_on_random_instances(model, controller):
    direct = TaskSpaceQP(model.nv, TAU_MAX, controller.gains.w, "direct")
    reference = controller.qp
    failures = 0
    for problem in random_task_problems(model, controller, np.random.default_rng(33), 2000):
        fast, slow = outcome(direct, problem), outcome(reference, problem)
        if isinstance(slow, str) or isinstance(fast, str):
            assert fast == slow
            failures += 1
            continue
        assert fast.status == slow.status
        np.testing.assert_allclose(fast.tau, slow.tau, rtol=0.0, atol=TOL)
        np.testing.assert_allclose(fast.ddq, slow.ddq, rtol=0.0, atol=TOL)
        assert fast.objective == pytest.approx(slow.objective, rel=TOL, abs=TOL)
    assert 0 < failures < 2000 * 0.2


def test_task_space_direct_solution_meets_the_constraints_of_33(model, controller):
    """Independent of cvxpy: tau = M ddq + h, the bounds and |tau| <= tau_max hold."""
    direct = TaskSpaceQP(model.nv, TAU_MAX, controller.gains.w, "direct")
    rng = np.random.default_rng(5)
    for problem in random_task_problems(model, controller, rng, 200):
        if (problem.ddq_lb == 1e4).all():
            continue
        solution = direct.solve(problem)
        residual = problem.mass @ solution.ddq + problem.bias - solution.tau
        assert np.max(np.abs(residual)) <= TOL * (1.0 + np.max(np.abs(solution.tau)))
        assert (solution.ddq >= problem.ddq_lb - TOL).all()
        assert (solution.ddq <= problem.ddq_ub + TOL).all()
        assert (np.abs(solution.tau) <= TAU_MAX + TOL).all()


def test_a_fast_path_failure_keeps_the_safe_action(monkeypatch):
    limits = JointLimits([-2.0, -1.0], [2.0, 1.0], [2.0, 1.0], [12.0, 5.0])
    controller = JointSpaceController(bounds_provider("naive", limits, 0.01), [2.1, 0.0], 10.0, 1.0)
    assert controller.qp.path == "direct"
    failed = DirectSolution(cp.SOLVER_ERROR, None, float("nan"), 3)
    monkeypatch.setattr(controller.qp._direct, "solve", lambda values: failed)
    q, dq = np.array([0.0, 0.5]), np.array([1.0, 0.0])
    step = controller(q, dq)
    assert step.solver_failed and step.solver_status == cp.SOLVER_ERROR
    desired = desired_acceleration(q, dq, [2.1, 0.0], 10.0, 1.0)
    np.testing.assert_array_equal(step.ddq, np.clip(desired, step.lb, step.ub))


def test_qp_path_selects_the_default():
    assert default_qp_path() == "direct"
    with qp_path("cvxpy"):
        assert JointSpaceQP(3).path == "cvxpy"
        assert JointSpaceQP(3, "direct").path == "direct"
    assert JointSpaceQP(3).path == "direct"
    with pytest.raises(ValueError, match="QP path"), qp_path("osqp"):
        pass


def test_direct_qp_refuses_problems_it_cannot_map():
    x = cp.Variable(2)
    p = cp.Parameter(2, value=np.ones(2))
    r = cp.Parameter(value=1.0)
    problem = cp.Problem(cp.Minimize(cp.sum_squares(x - p)), [x <= r])
    with pytest.raises(ValueError, match="every parameter"):
        DirectQP(problem, (p,), (x,))
    with pytest.raises(ValueError, match="DPP"):
        DirectQP(cp.Problem(cp.Minimize(cp.sum_squares(x) * r * r), [x >= p]), (p, r), (x,))
    r.value = None
    with pytest.raises(ValueError, match="needs a value"):
        DirectQP(problem, (p, r), (x,))
    r.value = 0.5
    with pytest.raises(ValueError, match="parameter values"):
        DirectQP(problem, (p, r), (x,)).solve((np.ones(3), 1.0))


def test_the_command_line_offers_the_controllers_paths():
    from verify.commands.options import QP_PATHS as CLI_QP_PATHS

    assert CLI_QP_PATHS == QP_PATHS


def test_a_map_that_does_not_reproduce_cvxpys_data_is_refused(monkeypatch):
    """The check of a (cached) map on the new problem's own data: a wrong map raises."""
    probed = JointSpaceQP(3, "direct")._direct.map
    key = next(k for k, v in qp_module._PROBED.items() if v is probed)
    wrong = dataclasses.replace(probed, matrix=2.0 * probed.matrix)
    monkeypatch.setitem(qp_module._PROBED, key, wrong)
    with pytest.raises(RuntimeError, match="does not reproduce"):
        JointSpaceQP(3, "direct")
