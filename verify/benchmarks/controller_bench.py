"""Benchmarks of one control step: bounds + QP against the QP alone."""

from __future__ import annotations

import numpy as np

from controllers.bounds import bounds_provider
from controllers.joint_space import JointSpaceController, desired_acceleration
from controllers.scenarios.joint_space import DT, KD, KP, fig4_limits

from .entries import Entry
from .timing import measure


def controller_step(quick: bool = False) -> Entry:
    """The Fig. 4 controller (viability bounds + QP (31)) against the QP with fixed bounds."""
    limits = fig4_limits()
    n = limits.n_joints
    q = 0.5 * (limits.q_min + limits.q_max)
    q[0] = limits.q_max[0] - 0.05
    dq = np.zeros(n)
    dq[0] = 0.8
    q_ref = q.copy()
    q_ref[0] = limits.q_max[0] + 0.1
    controller = JointSpaceController(bounds_provider("viability", limits, DT), q_ref, KP, KD)
    desired = desired_acceleration(q, dq, q_ref, KP, KD)
    lb, ub = controller.bounds(q, dq)
    repeats = 3 if quick else 7
    timing = measure(lambda: controller(q, dq), repeats=repeats)
    qp_only = measure(lambda: controller.qp.solve(desired, lb, ub), repeats=repeats)
    return Entry(
        "controller_step",
        "Fig. 4 joint-space step: Algorithm 3 bounds + QP (31) through cvxpy/Clarabel",
        timing,
        1,
        "step",
        "QP (31) alone with fixed bounds",
        qp_only,
        1,
        extra={"bounds_share": max(0.0, 1.0 - qp_only.median / timing.median)},
    )
