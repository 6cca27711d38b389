"""Measuring one simulated method of the Fig. 5 scenario: violations in continuous time (each
sub-step's parabola), the elbow's impact at its lower limit and its settling there
(:mod:`controllers.settling`: the commanded accelerations, the velocities at the control
steps, contact on the sub-steps), the end-effector error, torque and solver counters, step
time; and for a robust method the drift measurements of
:func:`controllers.scenarios.task_space_robust.robust_metrics`."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..settling import settling_metrics, step_extrema
from ..simulation import impact_velocity as upper_impact_velocity
from ..simulation import position_extrema, position_violation, velocity_violation
from .metrics import RobustTaskSpaceMetrics, TaskSpaceMetrics
from .outputs import TaskSpaceRun
from .task_space_config import FRAME, TaskSpaceScenario
from .task_space_robust import robust_metrics

#: Distance to the limit [rad] within which the elbow counts as in contact.
CONTACT_TOLERANCE = 1e-9


def lower_impact_velocity(q, dq, ddq, dt, q_limit: float) -> float | None:
    """:func:`controllers.simulation.impact_velocity` at a lower limit, by mirroring q -> -q."""
    q, dq, ddq = (np.asarray(x, dtype=float) for x in (q, dq, ddq))
    return upper_impact_velocity(-q, -dq, -ddq, dt, -q_limit)


def pose_error(scenario: TaskSpaceScenario, q) -> np.ndarray:
    """``log(H(q)^-1 H_d)`` (linear part first, in the end-effector frame)."""
    model = scenario.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return pin.log6(data.oMf[model.getFrameId(FRAME)].actInv(scenario.target())).vector


def measure(scenario: TaskSpaceScenario, run: TaskSpaceRun) -> TaskSpaceMetrics:
    """The metrics of ``run`` (:class:`RobustTaskSpaceMetrics` for a robust method)."""
    trajectory, limits, e = run.trajectory, scenario.limits, scenario.elbow
    q, dq, ddq, h = (
        trajectory.q_sub[:-1],
        trajectory.dq_sub[:-1],
        trajectory.ddq_sub,
        trajectory.h,
    )
    position = position_violation(q, dq, ddq, h, limits)
    velocity = velocity_violation(dq, ddq, h, limits)
    low, _ = position_extrema(q[:, e], dq[:, e], ddq[:, e], h)
    contact = np.flatnonzero(low <= limits.q_min[e] + CONTACT_TOLERANCE)
    final = pose_error(scenario, trajectory.q[-1])
    step_time = np.array([step.seconds for step in run.steps])
    commands = np.array([step.ddq for step in run.steps])
    extrema = step_extrema(q, dq, ddq, h, commands.shape[0])
    settling = settling_metrics(
        trajectory.t, trajectory.q, trajectory.dq, commands, limits, [e], extrema=extrema
    )
    nominal = TaskSpaceMetrics(
        elbow_impact_velocity=lower_impact_velocity(
            q[:, e], dq[:, e], ddq[:, e], h, float(limits.q_min[e])
        ),
        elbow_contact_time=float(trajectory.t_sub[contact[0]]) if contact.size else None,
        elbow_min_position=float(low.min()),
        max_position_violation=float(position.max(initial=0.0)),
        max_velocity_violation=float(velocity.max(initial=0.0)),
        position_violation_per_joint=position.max(axis=0).tolist(),
        final_ee_error=float(np.linalg.norm(final)),
        final_ee_position_error=float(np.linalg.norm(final[:3])),
        final_ee_rotation_error=float(np.linalg.norm(final[3:])),
        max_torque_ratio=float(np.max(np.abs(trajectory.tau) / scenario.tau_max)),
        repaired_bounds=int(sum(np.count_nonzero(s.repaired) for s in run.steps)),
        solver_failures=sum(s.solver_failed for s in run.steps),
        step_time_median_ms=1e3 * float(np.median(step_time)),
        step_time_p90_ms=1e3 * float(np.percentile(step_time, 90)),
        elbow_gap=float(low.min() - limits.q_min[e]),
        bounds_dt=run.bounds_dt,
        settling=settling,
    )
    robust = robust_metrics(scenario, run)
    return RobustTaskSpaceMetrics(**nominal.to_dict(), **robust) if robust else nominal
