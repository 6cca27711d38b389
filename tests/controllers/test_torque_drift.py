"""The held-torque drift bound against independent references (pinocchio's ABA derivatives,
finite differences of the flow, brute force over the box, an adaptive ODE solver)."""

import itertools

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from controllers.dynamics_simulation import TorqueSimulator
from controllers.robot import baxter_arm
from controllers.robust import torque_drift
from controllers.robust.drift_search import SearchBudget, corner_biased_points

DT = 0.01
#: Magnitudes of Algorithm 4's bounds on the Baxter arm (Fig. 5 torque limits), rad/s^2.
DDQ_UB = np.array([8.5, 13.7, 19.0, 31.3, 94.6, 97.4, 339.8])
DDQ_LB = -np.array([7.7, 9.1, 17.9, 30.3, 97.5, 105.4, 336.7])


@pytest.fixture(scope="module")
def model():
    return baxter_arm("right")


def box_points(model, count, seed):
    """``(q, dq, ddq)`` of ``count`` corner-biased points of the Fig. 5 boxes."""
    x = corner_biased_points(*torque_drift.drift_box(model, DDQ_LB, DDQ_UB), count, seed)
    return x[:, : model.nv], x[:, model.nv : 2 * model.nv], x[:, 2 * model.nv :]


@pytest.fixture(scope="module")
def states(model):
    return box_points(model, 20, seed=11)


def test_jerk_terms_match_aba_derivatives(model, states):
    data = model.createData()
    for q, dq, ddq in zip(*states, strict=True):
        c, D = torque_drift.jerk_terms(model, data, q, dq)
        tau = pin.rnea(model, data, q, dq, ddq)
        ddq_dq, ddq_dv, _ = pin.computeABADerivatives(model, data, q, dq, tau)
        reference = ddq_dq @ dq + ddq_dv @ ddq
        np.testing.assert_allclose(c + D @ ddq, reference, rtol=1e-9, atol=1e-7)


def test_jerk_is_the_time_derivative_of_the_held_torque_acceleration(model, states):
    """Central difference of ddq = aba(q, dq, tau) along (dq, ddq), tau fixed."""
    data = model.createData()
    eps = 1e-6
    for q, dq, ddq in zip(*states, strict=True):
        c, D = torque_drift.jerk_terms(model, data, q, dq)
        tau = pin.rnea(model, data, q, dq, ddq).copy()
        ahead = pin.aba(model, data, q + eps * dq, dq + eps * ddq, tau).copy()
        behind = pin.aba(model, data, q - eps * dq, dq - eps * ddq, tau).copy()
        scale = 1.0 + np.abs(c + D @ ddq)
        np.testing.assert_array_less(
            np.abs((ahead - behind) / (2 * eps) - c - D @ ddq), 1e-3 * scale
        )


def test_first_order_drift_vanishes_at_rest(model, states):
    data = model.createData()
    c, D = torque_drift.jerk_terms(model, data, states[0][0], np.zeros(model.nv))
    assert np.abs(c).max() < 1e-12 and np.abs(D).max() < 1e-12


def test_box_jerk_is_the_maximum_over_the_box_vertices(model, states):
    data = model.createData()
    vertices = np.array(list(itertools.product(*zip(DDQ_LB, DDQ_UB, strict=True))))
    for q, dq in zip(states[0][:5], states[1][:5], strict=True):
        c, D = torque_drift.jerk_terms(model, data, q, dq)
        brute = np.abs(c + vertices @ D.T).max(axis=0)
        np.testing.assert_allclose(torque_drift.box_jerk(c, D, DDQ_LB, DDQ_UB), brute, rtol=1e-12)


SMALL = SearchBudget(points=300, starts=1, evaluations=150)


@pytest.fixture(scope="module")
def estimate(model):
    return torque_drift.estimate_drift(model, DDQ_LB, DDQ_UB, DT, SMALL, seed=0)


def held_torque_drift(model, q, dq, ddq) -> np.ndarray:
    """max_t |ddq(t) - ddq(0)| with the torque held, by an adaptive solver (not RK4)."""
    data = model.createData()
    n = model.nv
    tau = pin.rnea(model, data, q, dq, ddq).copy()

    def flow(_, x):
        return np.concatenate([x[n:], pin.aba(model, data, x[:n], x[n:], tau)])

    times = np.linspace(0.0, DT, 101)
    solution = solve_ivp(flow, (0.0, DT), np.concatenate([q, dq]), t_eval=times, rtol=1e-10)
    drift = [pin.aba(model, data, x[:n], x[n:], tau) - ddq for x in solution.y.T]
    return np.abs(np.array(drift)).max(axis=0)


def test_per_step_bound_covers_the_integrated_drift_on_fresh_points(model, estimate):
    bound = torque_drift.HeldTorqueDrift(model, estimate)
    q, dq, commands = box_points(model, 60, seed=12345)
    ratios = []
    for state, velocity, command in zip(q, dq, commands, strict=True):
        ratios.append(held_torque_drift(model, state, velocity, command) / bound(state, velocity))
    assert np.max(ratios) <= 1.0


def test_rk4_step_drift_agrees_with_the_adaptive_solver(model, states):
    simulator = TorqueSimulator(model, DT, torque_drift.N_SUBSTEPS)
    for q, dq, ddq in zip(*(x[:3] for x in states), strict=True):
        step = torque_drift.integrated_drift(simulator, q, dq, ddq)
        reference = held_torque_drift(model, q, dq, ddq)
        # the sub-step instants are a subset of the reference's: only below it, and close
        assert np.all(step.drift <= reference + 1e-6)
        np.testing.assert_allclose(step.drift, reference, rtol=0.05, atol=1e-3)


def test_the_estimate_keeps_the_largest_remainder_found_and_where(model, estimate):
    """Per speed band, the remainder recorded per joint is the one its worst point gives on
    re-integration, from a point of that band; every point of the search's first phase
    lies below the whole box's; a band's R is at least the smaller bands'."""
    simulator = TorqueSimulator(model, DT, torque_drift.N_SUBSTEPS)
    n = model.nv
    for band, (values, points) in enumerate(
        zip(estimate.max_remainder, estimate.worst, strict=True)
    ):
        speed = torque_drift.SPEED_BANDS[band]
        for j, x in enumerate(points):
            again = torque_drift.integrated_drift(simulator, x[:n], x[n : 2 * n], x[2 * n :])
            assert again.remainder[j] == pytest.approx(values[j], rel=1e-12)
            assert np.all(np.abs(x[n : 2 * n]) <= speed * model.velocityLimit * (1 + 1e-12))
    assert np.all(np.diff(estimate.max_remainder, axis=0) >= 0.0)
    q, dq, ddq = box_points(model, SMALL.points, seed=0)
    for i in range(0, SMALL.points, 25):
        step = torque_drift.integrated_drift(simulator, q[i], dq[i], ddq[i])
        assert np.all(step.remainder <= estimate.max_remainder[-1])
    assert estimate.evaluations >= len(torque_drift.SPEED_BANDS) * SMALL.points
    np.testing.assert_array_equal(
        estimate.remainder_bounds, torque_drift.MARGIN * estimate.max_remainder
    )


def test_a_step_uses_the_remainder_of_the_smallest_band_of_its_speed(model, estimate):
    slow, fast = estimate.remainder_bounds[0], estimate.remainder_bounds[-1]
    limit = np.asarray(model.velocityLimit)
    below = np.zeros(model.nv)
    below[3] = torque_drift.SPEED_BANDS[0] * limit[3]
    np.testing.assert_array_equal(estimate.remainder_at(below), slow)
    above = below.copy()
    above[3] *= 1.0 + 1e-9
    np.testing.assert_array_equal(estimate.remainder_at(above), fast)
    np.testing.assert_array_equal(estimate.remainder_at(-2.0 * limit), fast)
    assert np.all(slow <= fast) and np.any(slow < fast)
    bound = torque_drift.HeldTorqueDrift(model, estimate)
    q = np.zeros(model.nv)
    np.testing.assert_allclose(bound(q, np.zeros(model.nv)), slow, atol=1e-12)


def test_cache_round_trip(model, tmp_path):
    tiny = SearchBudget(points=30, starts=1, evaluations=20)
    first, hit = torque_drift.cached_drift_estimate(model, DDQ_LB, DDQ_UB, DT, tiny, 3, tmp_path)
    again, hit_again = torque_drift.cached_drift_estimate(
        model, DDQ_LB, DDQ_UB, DT, tiny, 3, tmp_path
    )
    assert (hit, hit_again) == (False, True)
    np.testing.assert_array_equal(again.max_remainder, first.max_remainder)
    np.testing.assert_array_equal(again.worst, first.worst)
    assert again.evaluations == first.evaluations
    assert len(list(tmp_path.glob("drift-*.npz"))) == 1
    _, hit = torque_drift.cached_drift_estimate(model, DDQ_LB, DDQ_UB, 2 * DT, tiny, 3, tmp_path)
    assert not hit and len(list(tmp_path.glob("drift-*.npz"))) == 2


def test_empty_box_and_no_points_are_refused(model):
    with pytest.raises(ValueError, match="empty"):
        torque_drift.estimate_drift(model, DDQ_UB, DDQ_LB, DT, SMALL)
    with pytest.raises(ValueError, match="points >= 1"):
        SearchBudget(points=0, starts=0, evaluations=1)
    with pytest.raises(ValueError, match="starts from only"):
        SearchBudget(points=2, starts=3, evaluations=1)


def test_the_contracted_module_name_re_exports_every_public_name():
    """``controllers.torque_drift`` (the name checks rely on) is the robust model's module under
    another name: each public name defined there is the same object here."""
    import controllers.torque_drift as alias

    defined = {
        name
        for name, value in vars(torque_drift).items()
        if not name.startswith("_")
        and getattr(value, "__module__", torque_drift.__name__) == torque_drift.__name__
        and not isinstance(value, type(torque_drift))
    }
    assert defined == set(alias.__all__)
    assert all(getattr(alias, name) is getattr(torque_drift, name) for name in defined)
