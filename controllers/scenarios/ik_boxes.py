"""Three independent boxes on the velocity command, as a pink limit: the formulation of Drake's
``DoDifferentialInverseKinematics``, re-implemented here (Drake is not a dependency).

Drake's differential IK constrains the commanded velocity ``v`` (its
``DifferentialInverseKinematicsParameters``: joint position, velocity and acceleration
limits) by three boxes, each on its own:

* one-step position: ``q_min <= q + dt v <= q_max``;
* velocity: ``-dq_max <= v <= dq_max``;
* acceleration: ``ddq_min dt <= v - v_prev <= ddq_max dt``, ``v_prev`` the last command.

Each box looks one step ahead only, so a joint moving fast toward a limit can reach a state
where the three do not intersect: the QP is then infeasible. As a :class:`pink.limits.Limit`
the rows bound the displacement ``dq = dt v``; ``set_last_integration(v_prev, dt)`` takes the
last command as pink's ``AccelerationLimit`` does.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from pink.limits import Limit


class DrakeBoxesLimit(Limit):
    """The three boxes of the module docstring on every joint of ``model`` (revolute joints
    with finite position limits, as the Panda's), the position and velocity limits from the
    model and ``acceleration_limit`` ``(nv,)`` symmetric [rad/s^2]."""

    def __init__(self, model: pin.Model, acceleration_limit: np.ndarray) -> None:
        self.model = model
        self.q_min = np.asarray(model.lowerPositionLimit, dtype=float)
        self.q_max = np.asarray(model.upperPositionLimit, dtype=float)
        self.dq_max = np.asarray(model.velocityLimit, dtype=float)
        self.a_max = np.asarray(acceleration_limit, dtype=float).reshape(model.nv)
        self.v_prev = np.zeros(model.nv)
        eye = np.eye(model.nv)
        self.G = np.vstack([eye, -eye] * 3)

    def set_last_integration(self, v_prev: np.ndarray, dt: float) -> None:
        """The last velocity command (``dt`` is the step's own, given again to
        :meth:`compute_qp_inequalities`)."""
        del dt
        self.v_prev = np.array(v_prev, dtype=float)

    def compute_qp_inequalities(self, configuration, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """``G dq <= h``: the position, velocity and acceleration boxes, in this order, each
        as upper rows then lower rows, on the displacement ``dq = dt v``."""
        q = configuration.q
        dv = self.a_max * dt
        h = np.concatenate(
            [
                self.q_max - q,
                q - self.q_min,
                self.dq_max * dt,
                self.dq_max * dt,
                (self.v_prev + dv) * dt,
                (dv - self.v_prev) * dt,
            ]
        )
        return self.G, h
