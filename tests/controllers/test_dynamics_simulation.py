"""The torque simulator: energy conservation, order of accuracy, holds and rollout."""

import numpy as np
import pinocchio as pin
import pytest

from controllers.dynamics_simulation import TorqueSimulator, rollout
from controllers.robot import baxter_arm
from controllers.simulation import integrate

Q0 = np.array([0.07, -0.05, -1.13, 0.8, -1.16, 0.54, -1.2])
DQ0 = np.array([0.5, -0.5, 1.0, -1.0, 1.0, 0.5, -1.0])


@pytest.fixture(scope="module")
def model():
    return baxter_arm("right")


def energy_drift(model, n_substeps: int, n_steps: int = 100) -> float:
    """Largest |E(t) - E(0)| of a torque-free motion (kinetic + potential, pinocchio)."""
    data = model.createData()
    simulator = TorqueSimulator(model, 0.01, n_substeps)
    trajectory = rollout(simulator, lambda q, dq: np.zeros(model.nv), Q0, DQ0, n_steps)
    energy = [
        pin.computeKineticEnergy(model, data, q, dq) + pin.computePotentialEnergy(model, data, q)
        for q, dq in zip(trajectory.q, trajectory.dq, strict=True)
    ]
    return float(np.max(np.abs(np.array(energy) - energy[0])))


def test_energy_conserved_without_torque(model):
    # about 73 J of energy, 1 s of fast free motion: RK4 with h = 1 ms drifts by ~4e-7 J
    assert energy_drift(model, 10) < 2e-6


def test_fourth_order(model):
    coarse, fine = energy_drift(model, 4, 50), energy_drift(model, 8, 50)
    assert 8.0 < coarse / fine < 40.0  # 2^4 = 16 for a fourth-order method


def test_sub_step_accelerations_reproduce_positions(model):
    simulator = TorqueSimulator(model, 0.01, 10)
    sub = simulator.step(Q0, DQ0, np.array([5.0, 20.0, 3.0, -4.0, 1.0, 0.5, 0.2]))
    assert sub.q.shape == sub.dq.shape == (11, 7) and sub.ddq.shape == (10, 7)
    q_next, _ = integrate(sub.q[:-1], sub.dq[:-1], sub.ddq, simulator.h)
    np.testing.assert_allclose(q_next, sub.q[1:], rtol=0, atol=1e-14)
    # The local parabola is close to the motion: its velocity ends near the RK4 one.
    _, dq_next = integrate(sub.q[:-1], sub.dq[:-1], sub.ddq, simulator.h)
    np.testing.assert_allclose(dq_next, sub.dq[1:], atol=1e-4)


def test_torque_hold_matches_forward_dynamics_at_start(model):
    simulator = TorqueSimulator(model, 0.01, 10)
    tau = np.array([1.0, 30.0, 2.0, 5.0, 0.1, 0.2, 0.0])
    sub = simulator.step(Q0, np.zeros(7), tau)
    a0 = pin.aba(model, model.createData(), Q0, np.zeros(7), tau)
    np.testing.assert_allclose(sub.ddq[0], a0, rtol=2e-2, atol=1e-2)


def test_acceleration_hold_is_eq_1(model):
    simulator = TorqueSimulator(model, 0.01, 5, hold="acceleration")
    tau = np.array([1.0, 30.0, 2.0, 5.0, 0.1, 0.2, 0.0])
    sub = simulator.step(Q0, DQ0, tau)
    a = pin.aba(model, model.createData(), Q0, DQ0, tau)
    q_end, dq_end = integrate(Q0, DQ0, a, 0.01)
    np.testing.assert_allclose(sub.q[-1], q_end, atol=1e-15)
    np.testing.assert_allclose(sub.dq[-1], dq_end, atol=1e-15)
    np.testing.assert_array_equal(sub.ddq, np.broadcast_to(a, (5, 7)))


def test_rollout_layout(model):
    simulator = TorqueSimulator(model, 0.01, 4)
    gravity = model.createData()

    def hold_still(q, dq):
        return pin.computeGeneralizedGravity(model, gravity, q).copy()

    trajectory = rollout(simulator, hold_still, Q0, np.zeros(7), 20)
    assert trajectory.q.shape == (21, 7) and trajectory.tau.shape == (20, 7)
    assert trajectory.q_sub.shape == (81, 7) and trajectory.ddq_sub.shape == (80, 7)
    np.testing.assert_allclose(trajectory.t[-1], 0.2)
    np.testing.assert_allclose(trajectory.h, 0.0025)
    np.testing.assert_array_equal(trajectory.q_sub[::4], trajectory.q)
    # Gravity compensation from rest holds the arm (up to the zero-order hold's drift).
    np.testing.assert_allclose(trajectory.q[-1], Q0, atol=1e-3)


@pytest.mark.parametrize(
    "kwargs", [{"dt": 0.0}, {"dt": 0.01, "n_substeps": 0}, {"dt": 0.01, "hold": "jerk"}]
)
def test_invalid_arguments(model, kwargs):
    with pytest.raises(ValueError):
        TorqueSimulator(model, **kwargs)
