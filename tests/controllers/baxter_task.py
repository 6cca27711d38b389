"""The task-space set-up shared by the QP tests: the Baxter right arm reaching a fixed pose.

``Q_TARGET`` is the posture of the Fig. 5 scenario (its ``Q_DESIRED``), ``TAU_MAX`` the
torque limits (N m) of the tests' QPs and ``ACC`` acceleration limits per joint (rad/s^2).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

FRAME = "right_gripper"
Q_TARGET = np.array([0.16, -0.48, 0.58, -0.13, 0.89, 0.58, 0.67])
TAU_MAX = np.array([50.0, 100.0, 50.0, 50.0, 15.0, 15.0, 15.0])
ACC = np.array([8.0, 9.0, 18.0, 30.0, 90.0, 95.0, 300.0])


def target_pose(model: pin.Model) -> pin.SE3:
    """The pose of :data:`FRAME` at :data:`Q_TARGET` (a copy, not a reference into ``Data``)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, Q_TARGET)
    return data.oMf[model.getFrameId(FRAME)].copy()
