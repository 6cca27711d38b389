"""Fig. 5 with robust bounds against the held-torque drift, in quick mode."""

import numpy as np
import pytest

from controllers.scenarios import task_space, task_space_robust
from controllers.scenarios.metrics import RobustTaskSpaceMetrics, methods_to_dict
from controllers.scenarios.task_space import ELBOW
from controllers.scenarios.task_space_measurement import measure
from controllers.scenarios.task_space_simulation import simulate

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    return task_space.fig5_scenario(quick=True, cache_dir=tmp_path_factory.mktemp("cache"))


@pytest.fixture(scope="module")
def methods(scenario):
    names = (*task_space_robust.ROBUST_METHODS, "viability_x2", "viability")
    return {name: measure(scenario, simulate(scenario, name)) for name in names}


@pytest.mark.parametrize("method", task_space_robust.ROBUST_METHODS)
def test_robust_bounds_against_the_drift_keep_every_limit(methods, method):
    """The torque held over each step; the robust bounds use the per-step drift bound."""
    robust = methods[method]
    assert isinstance(robust, RobustTaskSpaceMetrics)
    assert robust.max_position_violation <= 1e-9
    assert robust.max_velocity_violation <= 1e-9
    # the elbow approaches its limit, never reaches beyond it, and stops short of it by
    # less than 2 % of its 0.85 rad travel from Q0
    assert 0.0 <= robust.elbow_gap < 0.02 * 0.85
    assert (robust.elbow_impact_velocity or 0.0) <= 0.01
    # the error model held: the drift measured on the simulated steps stayed within E
    assert all(ratio <= 1.0 for ratio in robust.measured_drift_ratio_max.values())
    # the elbow has a robust kernel at every step: its drift bound never had to be lowered
    assert robust.lowered_error_steps[ELBOW] == 0
    assert robust.drift_bound_max[ELBOW] == robust.acc_error_max[ELBOW]
    others = [methods[name].final_ee_error for name in ("viability_x2", "viability")]
    assert robust.final_ee_error <= 1.1 * max(others)
    assert robust.solver_failures == 0


def test_nominal_bounds_overshoot_in_the_same_run(methods):
    assert methods["viability_x2"].max_position_violation > 0.0
    assert not isinstance(methods["viability_x2"], RobustTaskSpaceMetrics)


def test_measured_drift_is_the_held_torque_acceleration_change(scenario):
    """Against the simulated velocities, without the dynamics: the mean acceleration of a
    sub-step, ``(dq(t + h) - dq(t)) / h``, lies within the range of the acceleration over the
    sub-step, so its distance to the commanded ``ddq_k`` is at most the drift (up to the
    sampling of the drift at the sub-step instants) and, as the drift grows over a step, at
    least the drift less two sub-steps' worth (where the drift grows monotonically over the
    step; where it turns within a step, as on a small drift, the same 1e-3 of the largest
    drift as above bounds the difference)."""
    run = simulate(scenario, "robust_viability")
    drift = task_space_robust.measured_drift(scenario, run)
    m = task_space.N_SUBSTEPS
    mean = np.diff(run.trajectory.dq_sub, axis=0) / (scenario.dt / m)
    commanded = np.repeat([step.ddq for step in run.steps], m, axis=0)
    seen = np.abs(mean - commanded).reshape(len(run.steps), m, -1).max(axis=1)
    assert drift.shape == seen.shape == (len(run.steps), 7)
    assert np.all(seen <= drift + 1e-3 * drift.max())
    assert np.all(seen >= (1.0 - 2.0 / m) * drift - 1e-3 * drift.max())


def test_drift_summary_per_joint(scenario, methods):
    drift = task_space_robust.drift_summary(scenario, from_cache=False)
    names = set(drift["braking_capability"])
    assert (
        len(names) == 7 and drift["search"]["points"] == task_space_robust.QUICK_DRIFT_BUDGET.points
    )
    for name in names:
        assert drift["offline_bound"][name] > drift["remainder_bound"][name] > 0.0
        exists = drift["offline_bound"][name] < drift["braking_capability"][name]
        assert drift["offline_kernel_exists"][name] == exists
    summary = {"drift": drift, "methods": methods_to_dict(methods)}
    text = "\n".join(task_space_robust.format_drift(summary))
    assert "offline kernel exists" in text and "robust_viability_x2 lowered steps" in text
