"""The exact limit alone in a pink loop (Clarabel) and a mink loop (DAQP) on the Panda at
1 kHz: the tool pulled toward an out-of-reach target stretches joint 4 into its upper limit
while it moves toward it; every QP is feasible and no position, velocity or command-change
limit is broken by more than 1e-9 (continuous time: the position is linear within a step, so
the samples suffice)."""

import mink
import numpy as np
import pink
import pinocchio as pin
import pytest

from controllers.franka_limits import PANDA
from controllers.ik import MinkViabilityLimit, PinkViabilityLimit
from controllers.ik.robot_models import TOOL_FRAME, panda_mujoco
from controllers.panda import ARM_JOINTS, panda_arm

#: qpsolvers converts pink's dense matrices for Clarabel, and says so every step.
pytestmark = pytest.mark.filterwarnings("ignore:Converted matrix:UserWarning")

DT, STEPS = 1e-3, 200
#: Joint 4 starts 0.13 rad below its upper limit, moving toward it at 1.5 rad/s.
Q0 = np.array([0.0, -0.785, 0.0, -0.2, 0.0, 1.571, 0.785])
V0 = np.array([0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0])
ACCELERATION = np.array(PANDA.ddq_max)
#: Clarabel's feasibility and gap tolerances (its defaults leave violations of ~1e-7 rad/s).
CLARABEL = {"tol_feas": 1e-12, "tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12}


def _target():
    """A point three times as far from the shoulder as the tool at ``Q0``: out of reach."""
    model = panda_arm()
    data = model.createData()
    pin.framesForwardKinematics(model, data, Q0)
    shoulder = np.array([0.0, 0.0, 0.333])
    return shoulder + 3.0 * (data.oMf[model.getFrameId(TOOL_FRAME)].translation - shoulder)


def _check(q, v):
    """No limit broken by more than 1e-9, and joint 4 brought to its upper limit."""
    q_min, q_max = np.array(PANDA.q_min), np.array(PANDA.q_max)
    assert np.max(q - q_max) <= 1e-9 and np.max(q_min - q) <= 1e-9
    assert np.max(np.abs(v) - np.array(PANDA.dq_max)) <= 1e-9
    assert np.max(np.abs(np.diff(v, axis=0)) - ACCELERATION * DT) <= 1e-9
    assert q_max[3] - q[:, 3].max() < 1e-6


def test_pink_with_the_exact_limit_alone():
    model = panda_arm()
    configuration = pink.Configuration(model, model.createData(), Q0.copy())
    task = pink.tasks.FrameTask(TOOL_FRAME, position_cost=1.0, orientation_cost=0.0)
    task.set_target(pin.SE3(np.eye(3), _target()))
    limit = PinkViabilityLimit(model, ACCELERATION)
    limit.set_last_integration(V0, DT)
    q, v = [Q0], [V0]
    for _ in range(STEPS):
        velocity = pink.solve_ik(
            configuration, [task], DT, solver="clarabel", limits=[limit], **CLARABEL
        )
        configuration.integrate_inplace(velocity, DT)
        limit.set_last_integration(velocity, DT)
        q.append(configuration.q.copy())
        v.append(velocity)
    _check(np.array(q), np.array(v))


def test_mink_with_the_exact_limit_alone():
    configuration = mink.Configuration(panda_mujoco(), Q0.copy())
    task = mink.FrameTask(TOOL_FRAME, "body", position_cost=1.0, orientation_cost=0.0)
    task.set_target(mink.SE3.from_translation(_target()))
    limit = MinkViabilityLimit(
        configuration.model,
        dict(zip(ARM_JOINTS, PANDA.dq_max, strict=True)),
        dict(zip(ARM_JOINTS, PANDA.ddq_max, strict=True)),
    )
    limit.set_last_integration(V0, DT)
    q, v = [Q0], [V0]
    for _ in range(STEPS):
        velocity = mink.solve_ik(configuration, [task], DT, solver="daqp", limits=[limit])
        configuration.integrate_inplace(velocity, DT)
        limit.set_last_integration(velocity, DT)
        q.append(configuration.q.copy())
        v.append(velocity)
    _check(np.array(q), np.array(v))
