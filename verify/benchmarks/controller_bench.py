"""Benchmarks of one control step (bounds + QP), each beside the same step on cvxpy's path.

The measured controller solves its QP on the default path (:mod:`controllers.qp`: the fast
path unless ``bench --qp cvxpy``); the baseline is the same controller solving the same QP
through ``cvxpy.Problem.solve``, timed in the same run.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from controllers.joint_space import JointSpaceController, desired_acceleration
from controllers.registry import bounds_provider
from controllers.robot import arm_limits, baxter_arm
from controllers.scenarios import joint_space as fig4
from controllers.scenarios import task_space as fig5
from controllers.scenarios.algorithm4 import QUICK_N_SAMPLES, algorithm4, torque_limits
from controllers.task_space import TaskSpaceController

from .entries import Entry
from .timing import measure


def _repeats(quick: bool) -> int:
    return 3 if quick else 7


def controller_step(quick: bool = False) -> Entry:
    """The Fig. 4 controller (Algorithm 3 bounds + QP (31)), the first joint 5 cm below its
    limit at 0.8 rad/s, against the same step through cvxpy."""
    limits = fig4.fig4_limits()
    n = limits.n_joints
    q = 0.5 * (limits.q_min + limits.q_max)
    q[0] = limits.q_max[0] - 0.05
    dq = np.zeros(n)
    dq[0] = 0.8
    q_ref = q.copy()
    q_ref[0] = limits.q_max[0] + 0.1

    def controller(path: str | None) -> JointSpaceController:
        bounds = bounds_provider("viability", limits, fig4.DT)
        return JointSpaceController(bounds, q_ref, fig4.KP, fig4.KD, qp_path=path)

    measured, reference = controller(None), controller("cvxpy")
    desired = desired_acceleration(q, dq, q_ref, fig4.KP, fig4.KD)
    lb, ub = measured.bounds(q, dq)
    repeats = _repeats(quick)
    timing = measure(lambda: measured(q, dq), repeats=repeats)
    baseline = measure(lambda: reference(q, dq), repeats=repeats)
    qp_only = measure(lambda: measured.qp.solve(desired, lb, ub), repeats=repeats)
    return Entry(
        "controller_step",
        f"Fig. 4 joint-space step: Algorithm 3 bounds + QP (31), {measured.qp.path} path",
        timing,
        1,
        "step",
        "the same step with QP (31) through cvxpy's Problem.solve",
        baseline,
        1,
        extra={
            "qp_path": measured.qp.path,
            "qp_seconds": qp_only.median,
            "bounds_share": max(0.0, 1.0 - qp_only.median / timing.median),
        },
    )


def task_space_step(quick: bool = False) -> Entry:
    """The Fig. 5 controller (Algorithm 3 bounds at 2 dt + QP (33)-(34)) on the Baxter arm,
    at ``Q0`` moving toward ``Q_DESIRED``, against the same step through cvxpy.

    The acceleration limits are Algorithm 4's with the quick sample count in both modes
    (they set the bounds' values, not the cost of a step).
    """
    model = baxter_arm("right")
    tau_max = torque_limits(model)
    result, _ = algorithm4(model, tau_max, QUICK_N_SAMPLES, None)
    limits = arm_limits(model, result.ub, result.lb)
    data = model.createData()
    q_desired = np.array(fig5.Q_DESIRED)
    pin.framesForwardKinematics(model, data, q_desired)
    target = pin.SE3(data.oMf[model.getFrameId(fig5.FRAME)])
    q = np.array(fig5.Q0)
    dq = 0.3 * (q_desired - q)

    def controller(path: str | None) -> TaskSpaceController:
        bounds = bounds_provider("viability_x2", limits, fig5.DT)
        return TaskSpaceController(
            model, fig5.FRAME, target, q_desired, tau_max, bounds, fig5.GAINS, qp_path=path
        )

    measured, reference = controller(None), controller("cvxpy")
    repeats = _repeats(quick)
    timing = measure(lambda: measured(q, dq), repeats=repeats)
    baseline = measure(lambda: reference(q, dq), repeats=repeats)
    return Entry(
        "task_space_step",
        "Fig. 5 task-space step: Algorithm 3 bounds (2 dt) + pinocchio terms + QP (33)-(34), "
        f"{measured.qp.path} path",
        timing,
        1,
        "step",
        "the same step with QP (33) through cvxpy's Problem.solve",
        baseline,
        1,
        extra={"qp_path": measured.qp.path},
    )
