"""The differential-IK scenario (``python -m verify simulate ik``): the exact limits in the
quick run against ``core.velocity_bounds``, the loop's metrics on hand-made runs, the
three-box baseline's infeasibility, the artifact and the missing-peer exit."""

import sys
import warnings

import numpy as np
import pink
import pytest

import core
from controllers.panda import panda_arm
from controllers.scenarios import ik
from controllers.scenarios.ik_boxes import DrakeBoxesLimit
from controllers.scenarios.ik_measure import IKRecord, ik_run_metrics
from controllers.scenarios.ik_steps import SOLVER_SETTINGS
from controllers.scenarios.metrics import IKMetrics
from verify.artifacts.scenarios import IKResults
from verify.commands import main

TOLERANCE = 1e-9
#: daqp's primal tolerance in the scenario, on the rows ``G dq <= h`` (the displacement) [rad].
PRIMAL_TOLERANCE = SOLVER_SETTINGS["daqp"]["primal_tol"]
VIOLATIONS = ("max_position_violation", "max_velocity_violation", "max_acceleration_violation")


@pytest.fixture(scope="module")
def output():
    return ik.run(quick=True, methods=("pink_exact", "mink_exact"))


@pytest.mark.parametrize("method", ["pink_exact", "mink_exact"])
def test_the_exact_limit_never_fails_violates_nor_leaves_the_exact_interval(output, method):
    """0 QP failures, no violation above 1e-9 in the limit's units, and every command in the
    exact interval at its state (``core.VelocityBoundsCalculator``) up to the solver's primal
    tolerance on the displacement ``dt v``."""
    entry = IKMetrics.from_dict(output.summary["methods"][method])
    assert set(entry.runs) == {f"{t}_{r}" for t in ("reach", "limits") for r in ik.RATES}
    limits = ik.panda_ik_limits()
    for name, run in entry.runs.items():
        assert run.qp_failures == 0 and run.first_failure_step is None, name
        for violation in VIOLATIONS:
            assert run.value(violation) <= TOLERANCE, (name, violation)
        q = output.arrays[f"{name}/{method}/q"]
        v = output.arrays[f"{name}/{method}/v"]
        v_prev = np.vstack([np.zeros((1, v.shape[1])), v[:-1]])
        calculator = core.VelocityBoundsCalculator(limits, run.dt)
        for k in range(v.shape[0]):
            lb, ub = calculator(q[k], v_prev[k])
            excess = run.dt * np.max(np.maximum(v[k] - ub, lb - v[k]))
            assert excess <= PRIMAL_TOLERANCE, (name, k)


def test_the_metrics_of_a_hand_made_run():
    """One joint, dt = 0.01: the command jumps to 1 rad/s (100 rad/s^2 against 15), reverses
    at the limit and one QP fails."""
    limits = core.JointLimits(-1.0, 1.0, 0.8, 15.0)
    v = np.array([[1.0], [1.0], [-0.5], [0.0]])
    q = np.concatenate([[[0.985]], 0.985 + 0.01 * np.cumsum(v, axis=0)])
    record = IKRecord(q, v, np.array([False, False, False, True]), np.full(4, 2e-3))
    metrics = ik_run_metrics(record, limits, 0.01, tracking_error=0.5)
    assert metrics.qp_failures == 1 and metrics.first_failure_step == 3
    assert metrics.max_position_violation == pytest.approx(0.005)
    assert metrics.max_velocity_violation == pytest.approx(0.2)
    assert metrics.max_acceleration_violation == pytest.approx(150.0 - 15.0)
    assert metrics.max_acceleration_ratio == pytest.approx(10.0)
    # accelerations +100, 0 (no sign), -150, +50: one sign change, at q = 1.0 (at the limit)
    assert metrics.chattering == 1
    assert metrics.step_time_median_ms == pytest.approx(2.0)


def _boxes_qp_found(q: np.ndarray, v_prev: np.ndarray, dt: float) -> bool:
    import qpsolvers

    model = panda_arm()
    limit = DrakeBoxesLimit(model, ik.ACCELERATION_LIMIT)
    limit.set_last_integration(v_prev, dt)
    configuration = pink.Configuration(model, model.createData(), q)
    task = pink.tasks.PostureTask(cost=1.0)
    task.set_target(q)
    problem = pink.build_ik(configuration, [task], dt, limits=[limit])
    with warnings.catch_warnings():  # qpsolvers reports the failure as a warning too
        warnings.simplefilter("ignore")
        return qpsolvers.solve_problem(problem, solver="daqp").found


def test_the_three_boxes_are_infeasible_exactly_when_they_do_not_intersect():
    """Joint 1 at 1.5 rad/s, 1 mm below its upper limit, dt = 0.01: the position box allows
    at most 0.1 rad/s and the acceleration box at least 1.5 - 0.15 = 1.35: infeasible; 14 mm
    below, the position box allows 1.4 rad/s: feasible."""
    limits = ik.panda_ik_limits()
    v_prev = np.zeros(7)
    v_prev[0] = 1.5
    near, farther = ik.Q_READY.copy(), ik.Q_READY.copy()
    near[0] = limits.q_max[0] - 1e-3
    farther[0] = limits.q_max[0] - 1.4e-2
    assert not _boxes_qp_found(near, v_prev, 0.01)
    assert _boxes_qp_found(farther, v_prev, 0.01)


def test_the_artifact_round_trips(output, tmp_path):
    summary = output.summary
    results = IKResults.from_json({"schema_version": IKResults.SCHEMA_VERSION, **summary})
    path = results.write(tmp_path)
    again = IKResults.read(tmp_path)
    assert path.name == "ik.json"
    assert again == results
    assert again.metric("mink_exact", "qp_failures") == 0
    assert again.to_json() == results.to_json()


def test_a_missing_library_is_one_line_naming_the_methods_that_need_it(
    monkeypatch, tmp_path, capsys
):
    monkeypatch.setitem(sys.modules, "mink", None)  # makes `import mink` fail
    assert main(["simulate", "ik", "--quick", "--out", str(tmp_path)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    assert "mink_defaults, mink_exact need mink" in lines[0]
    assert "pip install -e '.[peers]'" in lines[0]
    assert "pink_exact" not in lines[0]
    assert list(tmp_path.iterdir()) == []
