"""The IK limits of controllers.ik: their rows are the exact velocity bounds of core on the same
state, scaled to the displacement; unlimited joints pass through as pink and mink treat them;
a missing library is one MissingPeerError."""

import importlib
import sys
from types import SimpleNamespace

import mink
import mujoco
import numpy as np
import pink
import pinocchio as pin
import pytest

import controllers
import core
from controllers.franka_limits import PANDA
from controllers.ik import MinkViabilityLimit, PinkViabilityLimit
from controllers.ik.robot_models import panda_mujoco
from controllers.panda import ARM_JOINTS, panda_arm
from controllers.peers import MissingPeerError

ACCELERATION = np.array(PANDA.ddq_max)
PANDA_LIMITS = core.JointLimits(PANDA.q_min, PANDA.q_max, PANDA.dq_max, PANDA.ddq_max)


def _states(n, seed):
    """Positions over the range and 1% beyond it (the first two on the limits), commands over
    +-1.1 dq_max."""
    rng = np.random.default_rng(seed)
    q_min, q_max = np.array(PANDA.q_min), np.array(PANDA.q_max)
    margin = 0.01 * (q_max - q_min)
    q = rng.uniform(q_min - margin, q_max + margin, (n, 7))
    q[0], q[1] = q_max, q_min
    v_prev = rng.uniform(-1.1, 1.1, (n, 7)) * np.array(PANDA.dq_max)
    return q, v_prev


def _panda_limits():
    compiled = panda_mujoco()
    velocities = dict(zip(ARM_JOINTS, PANDA.dq_max, strict=True))
    accelerations = dict(zip(ARM_JOINTS, PANDA.ddq_max, strict=True))
    return (
        PinkViabilityLimit(panda_arm(), ACCELERATION),
        MinkViabilityLimit(compiled, velocities, accelerations),
    )


def test_the_rows_are_dt_times_the_velocity_bounds():
    for limit in _panda_limits():
        for dt in (1e-3, 1e-2, 1e-3):  # one limit, its calculator rebuilt when dt changes
            q_all, v_all = _states(40, seed=int(1 / dt))
            for q, v_prev in zip(q_all, v_all, strict=True):
                limit.set_last_integration(v_prev, dt)
                found = limit.compute_qp_inequalities(SimpleNamespace(q=q), dt)
                G, h = found if isinstance(found, tuple) else (found.G, found.h)
                lb, ub = core.velocity_bounds(q, v_prev, PANDA_LIMITS, dt)
                np.testing.assert_array_equal(G, np.vstack([np.eye(7), -np.eye(7)]))
                np.testing.assert_array_equal(h, np.concatenate([dt * ub, -dt * lb]))


# -- joints without limits -----------------------------------------------------------------


def _upper_rows(G, h, dof):
    """The tightest upper and lower bound rows ``G dq <= h`` put on coordinate ``dof``."""
    up, down = G[:, dof] > 0, G[:, dof] < 0
    return h[up].min(), -h[down].min()


def _mixed_pinocchio_model():
    """A floating base, a limited hinge, a continuous hinge, a slide without any limit."""
    model = pin.Model()
    one = np.ones(1)
    base = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    hinge = model.addJoint(
        base, pin.JointModelRZ(), pin.SE3.Identity(), "hinge", one, 2 * one, -one, one
    )
    wheel = model.addJoint(
        hinge,
        pin.JointModelRUBZ(),
        pin.SE3.Identity(),
        "wheel",
        one,
        3 * one,
        -np.ones(2),
        np.ones(2),
    )
    model.addJoint(wheel, pin.JointModelPZ(), pin.SE3.Identity(), "slide")
    return model


def test_pink_passes_unlimited_joints_through_as_its_own_limits_do():
    model, dt = _mixed_pinocchio_model(), 1e-3
    acceleration = np.array([np.inf] * 6 + [10.0, 10.0, np.inf])
    limit = PinkViabilityLimit(model, acceleration)
    assert limit.indices.tolist() == [6, 7]  # the hinge and the wheel; base and slide pass
    q = pin.neutral(model)
    q[7] = 0.99  # the hinge near its upper limit
    v_prev = np.zeros(model.nv)
    v_prev[6:8] = 1.5, -2.9
    configuration = SimpleNamespace(q=q)
    limit.set_last_integration(v_prev, dt)
    G, h = limit.compute_qp_inequalities(configuration, dt)
    assert G.shape == (4, model.nv)
    # The hinge: the exact interval of core.
    hinge = core.JointLimits(-1.0, 1.0, 2.0, 10.0)
    lb, ub = core.velocity_bounds(np.array([0.99]), np.array([1.5]), hinge, dt)
    assert _upper_rows(G, h, 6) == (dt * ub[0], dt * lb[0])
    # The wheel: pink's VelocityLimit and AccelerationLimit.
    rows = []
    for own in (
        pink.limits.VelocityLimit(model),
        pink.limits.AccelerationLimit(model, acceleration),
    ):
        if isinstance(own, pink.limits.AccelerationLimit):
            own.set_last_integration(v_prev, dt)
        rows.append(own.compute_qp_inequalities(configuration, dt))
    G_pink, h_pink = np.vstack([r[0] for r in rows]), np.concatenate([r[1] for r in rows])
    np.testing.assert_allclose(_upper_rows(G, h, 7), _upper_rows(G_pink, h_pink, 7), rtol=1e-12)


def test_pink_without_any_limited_joint_returns_no_rows():
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    limit = PinkViabilityLimit(model, np.full(6, np.inf))
    assert limit.compute_qp_inequalities(SimpleNamespace(q=pin.neutral(model)), 1e-3) is None


def test_a_range_and_an_acceleration_limit_need_a_velocity_limit():
    model = pin.Model()
    one = np.ones(1)
    model.addJoint(
        0, pin.JointModelRZ(), pin.SE3.Identity(), "hinge", one, np.full(1, np.inf), -one, one
    )
    with pytest.raises(ValueError, match="hinge"):
        PinkViabilityLimit(model, np.array([10.0]))


MIXED_MJCF = """
<mujoco>
  <worldbody>
    <body name="base">
      <freejoint name="root"/>
      <geom size="0.1" mass="1"/>
      <body name="b1">
        <joint name="ball" type="ball" range="0 1" limited="true"/>
        <geom size="0.1" mass="1"/>
        <body name="b2">
          <joint name="hinge" type="hinge" range="-1 1" limited="true"/>
          <geom size="0.1" mass="1"/>
          <body name="b3">
            <joint name="wheel" type="hinge" limited="false"/>
            <geom size="0.1" mass="1"/>
            <body name="b4">
              <joint name="slide" type="slide" range="-0.5 0.5" limited="true"/>
              <geom size="0.1" mass="1"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_mink_bounds_hinges_and_slides_and_passes_free_and_ball_joints_through():
    model, dt = mujoco.MjModel.from_xml_string(MIXED_MJCF), 1e-3
    limit = MinkViabilityLimit(model, {"hinge": 2.0, "wheel": 3.0}, {"hinge": 10.0, "wheel": 10.0})
    assert limit.indices.tolist() == [9, 10, 11]  # hinge, wheel, slide
    configuration = mink.Configuration(model)
    q = configuration.q.copy()
    q[11], q[13] = -0.98, 0.4  # the hinge near its lower limit, the slide near its upper one
    configuration.update(q)
    v_prev = np.zeros(model.nv)
    v_prev[9:12] = -1.0, 2.95, 0.0
    limit.set_last_integration(v_prev, dt)
    constraint = limit.compute_qp_inequalities(configuration, dt)
    G, h = constraint.G, constraint.h
    assert G.shape == (6, model.nv) and not G[:, :9].any()
    hinge = core.JointLimits(-1.0, 1.0, 2.0, 10.0)
    lb, ub = core.velocity_bounds(np.array([-0.98]), np.array([-1.0]), hinge, dt)
    assert _upper_rows(G, h, 9) == (dt * ub[0], dt * lb[0])
    # The wheel: mink's velocity box and the change of the command (which mink lacks).
    velocity = mink.limits.VelocityLimit(model, {"wheel": 3.0}).compute_qp_inequalities(
        configuration, dt
    )
    up, down = _upper_rows(velocity.G, velocity.h, 10)
    expected = min(up, dt * (2.95 + 10.0 * dt)), max(down, dt * (2.95 - 10.0 * dt))
    np.testing.assert_allclose(_upper_rows(G, h, 10), expected, rtol=1e-12)
    # The slide: mink's configuration limit at gain 1, the one-step position box.
    position = mink.limits.ConfigurationLimit(model, gain=1.0).compute_qp_inequalities(
        configuration, dt
    )
    np.testing.assert_allclose(
        _upper_rows(G, h, 11), _upper_rows(position.G, position.h, 11), rtol=1e-12
    )


@pytest.mark.parametrize("joint", ["root", "ball"])
def test_mink_refuses_limits_on_free_and_ball_joints(joint):
    model = mujoco.MjModel.from_xml_string(MIXED_MJCF)
    with pytest.raises(mink.exceptions.LimitDefinitionError, match=joint):
        MinkViabilityLimit(model, {joint: 1.0}, {})


def test_mink_without_any_named_or_limited_joint_is_inactive():
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body></worldbody></mujoco>'
    )
    limit = MinkViabilityLimit(model, {}, {})
    assert limit.compute_qp_inequalities(mink.Configuration(model), 1e-3).inactive


# -- a missing library -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("blocked", "name", "arguments"),
    [
        (("pink", "pink.limits"), "PinkViabilityLimit", (None, np.ones(7))),
        (("mink", "mink.limits"), "MinkViabilityLimit", (None, {}, {})),
    ],
)
def test_a_missing_library_is_one_missing_peer_error(monkeypatch, blocked, name, arguments):
    for module in blocked:
        monkeypatch.setitem(sys.modules, module, None)  # makes `import module` fail
    monkeypatch.setattr(controllers, "ik", controllers.ik)  # restored after the test
    for module in [m for m in sys.modules if m.split(".")[:2] == ["controllers", "ik"]]:
        monkeypatch.delitem(sys.modules, module)
    fresh = importlib.import_module("controllers.ik")  # imports without the library
    with pytest.raises(MissingPeerError) as error:
        getattr(fresh, name)(*arguments)
    message = str(error.value)
    assert (
        "\n" not in message
        and f"peer {blocked[0]} is" in message
        and "pip install -e '.[peers]'" in message
    )
