"""Eq. (23) (core.kernel.sides.velocity_bound, through core.paper): the velocity is linear in
time, so only t = dt matters."""

import core_reference as ref
import numpy as np
import pytest

from core import JointLimits
from core.paper import acc_bounds_from_vel_limits

FIG3, DT = ref.FIG3, 0.1
LIMITS = JointLimits(FIG3.q_min, FIG3.q_max, FIG3.dq_max, FIG3.ddq_max)


def test_hand_case():
    # (0, 1.95): (2 - 1.95) / 0.1 = 0.5 and (-2 - 1.95) / 0.1 = -39.5.
    lb, ub = acc_bounds_from_vel_limits([0.0], [1.95], LIMITS, DT)
    assert (lb[0], ub[0]) == pytest.approx((-39.5, 0.5), rel=1e-13)


def test_equals_eq_23_and_keeps_the_next_velocity_within_limits():
    rng = np.random.default_rng(41)
    limits = JointLimits([-1.0, -2.0], [1.0, 0.5], [0.5, 3.0], [4.0, 9.0], [-1.0, -20.0])
    q = rng.uniform(-3.0, 3.0, (200, 2))
    dq = rng.uniform(-4.0, 4.0, (200, 2))
    dt = 0.02
    lb, ub = acc_bounds_from_vel_limits(q, dq, limits, dt)
    dq_max = np.array([0.5, 3.0])
    np.testing.assert_allclose(ub, (dq_max - dq) / dt, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(lb, (-dq_max - dq) / dt, rtol=1e-13, atol=1e-12)
    # The ends of the interval put the next velocity on the limits.
    np.testing.assert_allclose(dq + dt * ub, np.broadcast_to(dq_max, dq.shape), rtol=1e-12)
    np.testing.assert_allclose(dq + dt * lb, np.broadcast_to(-dq_max, dq.shape), rtol=1e-12)


def test_position_only_sets_the_shape():
    dq = np.array([0.3])
    lb_a, ub_a = acc_bounds_from_vel_limits([0.2], dq, LIMITS, DT)
    lb_b, ub_b = acc_bounds_from_vel_limits([-7.0], dq, LIMITS, DT)
    assert (lb_a[0], ub_a[0]) == (lb_b[0], ub_b[0])
    lb, ub = acc_bounds_from_vel_limits(np.zeros((4, 3, 1)), dq, LIMITS, DT)
    assert lb.shape == ub.shape == (4, 3, 1)
    assert np.all(ub == ub_a[0]) and np.all(lb == lb_a[0])
