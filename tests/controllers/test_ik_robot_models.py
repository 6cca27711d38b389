"""The Panda of the IK limits: the pinocchio model and the MuJoCo model compiled from the same
URDF are the same arm (joints, order, ranges, kinematics)."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from controllers.franka_limits import PANDA
from controllers.ik.robot_models import TOOL_FRAME, panda_mujoco, urdf_without_meshes
from controllers.panda import ARM_JOINTS, panda_arm
from controllers.robot import installed_urdf


@pytest.fixture(scope="module")
def models():
    return panda_arm(), panda_mujoco()


def test_the_joints_their_order_and_ranges_agree(models):
    arm, compiled = models
    names = [compiled.joint(j).name for j in range(compiled.njnt)]
    assert names == list(arm.names[1:]) == list(ARM_JOINTS)
    assert (compiled.jnt_type == mujoco.mjtJoint.mjJNT_HINGE).all()
    assert compiled.jnt_limited.all()
    assert compiled.jnt_qposadr.tolist() == compiled.jnt_dofadr.tolist() == list(range(7))
    np.testing.assert_array_equal(compiled.jnt_range[:, 0], arm.lowerPositionLimit)
    np.testing.assert_array_equal(compiled.jnt_range[:, 1], arm.upperPositionLimit)
    np.testing.assert_array_equal(compiled.jnt_range[:, 0], PANDA.q_min)


def test_the_tool_frame_is_at_the_same_place_in_both(models):
    arm, compiled = models
    rng = np.random.default_rng(3)
    data, mj_data = arm.createData(), mujoco.MjData(compiled)
    frame, body = arm.getFrameId(TOOL_FRAME), compiled.body(TOOL_FRAME).id
    for _ in range(5):
        q = rng.uniform(arm.lowerPositionLimit, arm.upperPositionLimit)
        pin.framesForwardKinematics(arm, data, q)
        mj_data.qpos[:] = q
        mujoco.mj_kinematics(compiled, mj_data)
        np.testing.assert_allclose(mj_data.xpos[body], data.oMf[frame].translation, atol=1e-9)
        rotation = mj_data.xmat[body].reshape(3, 3)
        np.testing.assert_allclose(rotation, data.oMf[frame].rotation, atol=1e-9)


def test_the_meshes_are_dropped_and_the_other_joints_fixed():
    text = urdf_without_meshes(installed_urdf("panda").read_text(), ARM_JOINTS)
    assert "<mesh" not in text
    assert 'type="prismatic"' not in text  # the fingers
    assert "<inertial>" in text
    assert panda_mujoco().nmesh == 0
