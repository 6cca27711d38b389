"""Tests of the jerk-limited Panda scenario: what each method does to the limits in closed
loop, and the summary that ``python -m verify simulate joint-space-jerk`` writes."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from controllers.jerk.metrics import jerk_metrics
from controllers.jerk.window import with_jerk_limit
from controllers.scenarios import joint_space_jerk
from controllers.scenarios.joint_space_jerk import (
    JerkScenario,
    limits_run,
    panda_scenario,
    random_run,
)

pytestmark = pytest.mark.slow

TOLERANCE = 1e-9
FOUR = (
    "max_position_violation",
    "max_velocity_violation",
    "max_acceleration_violation",
    "max_jerk_violation",
)
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def scenario() -> JerkScenario:
    base = panda_scenario(quick=True)
    n = 400
    runs = (limits_run(base.limits, n), random_run(base.limits, n, base.dt, seed=5))
    return JerkScenario(base.limits, base.dt, base.kp, base.kd, runs)


def metrics(scenario, method, run):
    from controllers.jerk.metrics import jerk_metrics

    return jerk_metrics([scenario.simulate(method, run)], scenario.limits)


def test_the_exact_bounds_keep_every_limit_in_every_run(scenario):
    for run in scenario.runs:
        m = metrics(scenario, "jerk_viability", run)
        assert max(getattr(m, key) for key in FOUR) <= TOLERANCE, run.name
        assert m.unsafe_commands == 0, run.name


def test_riding_the_kernel_boundary_is_not_a_repair(scenario):
    # Pushed toward a reference past the limit, the joint rides the kernel's boundary, where
    # rounding splits one-point intervals and leaves it an ulp outside: no state is flagged.
    import core

    setup = scenario.runs[0]
    t = scenario.simulate("jerk_viability", setup).trajectory
    previous = np.vstack([setup.ddq0[None], t.ddq[:-1]])
    q, dq, limits = t.q[:-1], t.dq[:-1], scenario.limits
    span = limits.q_max - limits.q_min
    toward = np.where(setup.references[0] > limits.q_max, limits.q_max, limits.q_min)
    assert np.any(np.abs(q - toward) <= 1e-6 * span)  # the boundary is reached
    assert core.is_jerk_viable(q, dq, previous, limits, scenario.dt).all()


def test_the_jerk_settling_bounds_keep_every_limit_and_rest_every_joint(scenario):
    """The ``limits`` run for 1 s (every joint driven toward a limit, arriving by about
    0.23 s): no limit broken, and each joint at rest at the end, ``|dq| <= 1e-9 dq_max``
    and ``|ddq| <= 1e-9 ddq_max``, within 1e-6 of its range of the limit (on the arrays)."""
    setup = limits_run(scenario.limits, 1000)
    run = scenario.simulate("jerk_viability_settle", setup)
    found = jerk_metrics([run], scenario.limits)
    assert max(getattr(found, key) for key in FOUR) <= TOLERANCE
    t, limits = run.trajectory, scenario.limits
    span = limits.q_max - limits.q_min
    gap = np.minimum(limits.q_max - t.q[-1], t.q[-1] - limits.q_min)
    assert np.all(np.abs(gap) <= 1e-6 * span)
    for j in range(limits.n_joints):
        dq, ddq = np.abs(t.dq[:, j]), np.abs(t.ddq[:, j])
        still = (dq[:-1] <= 1e-9 * limits.dq_max[j]) & (ddq <= 1e-9 * limits.ddq_max[j])
        assert still[-1] and dq[-1] <= 1e-9 * limits.dq_max[j], j


def test_clipped_algorithm_3_keeps_the_jerk_but_overshoots_the_position(scenario):
    m = metrics(scenario, "viability_jerk_clip", scenario.runs[0])
    assert m.max_jerk_violation <= TOLERANCE
    assert m.max_position_violation > 1e-4  # millimetre-scale, far beyond rounding
    assert m.unsafe_commands > 0  # the commands that made the overshoot unavoidable


def test_algorithm_3_ignoring_jerk_keeps_the_position_but_not_the_jerk(scenario):
    m = metrics(scenario, "viability", scenario.runs[0])
    assert m.max_position_violation <= TOLERANCE
    assert m.steps_over_jerk_limit > 0
    assert m.max_jerk_violation > scenario.limits.dddq_max.max()


def test_the_rate_limiter_drives_through_the_position_limit(scenario):
    # Even toward the reference clipped into the limits: it has no position term.
    m = metrics(scenario, "rate_limiter", scenario.runs[0])
    assert m.max_jerk_violation <= TOLERANCE and m.max_velocity_violation == 0.0
    assert m.max_position_violation > 0.01


def test_fig4_with_a_jerk_limit_has_no_acceleration_jumps():
    arrays = {}
    result = joint_space_jerk.fig4_jerk(True, arrays)
    exact, ignoring = result["methods"]["jerk_viability"], result["methods"]["viability"]
    assert exact["acceleration_jumps"] == 0
    assert max(exact[key] for key in FOUR) <= TOLERANCE
    assert ignoring["acceleration_jumps"] > 0
    ddq = arrays["fig4_jerk/jerk_viability/ddq"]
    assert np.abs(np.diff(ddq, axis=0)).max() <= result["dddq_max"] * result["dt"] * (1 + 1e-12)


def test_with_jerk_limit_keeps_the_other_limits():
    limits = panda_scenario(quick=True).limits
    other = with_jerk_limit(limits, 100.0)
    for name in ("q_min", "q_max", "dq_max", "ddq_max", "ddq_min"):
        np.testing.assert_array_equal(getattr(other, name), getattr(limits, name))
    np.testing.assert_array_equal(other.dddq_max, np.full(7, 100.0))


def test_simulate_command_writes_the_contract(tmp_path):
    command = [sys.executable, "-m", "verify", "simulate", "joint-space-jerk", "--quick"]
    done = subprocess.run(
        [*command, "--out", str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    data = json.loads((tmp_path / "joint_space_jerk.json").read_text())
    methods = data["methods"]
    assert set(methods) == set(joint_space_jerk.METHODS)
    for entry in methods.values():
        assert all(isinstance(entry[key], float) and entry[key] >= 0.0 for key in FOUR)
    assert max(methods["jerk_viability"][key] for key in FOUR) <= TOLERANCE
    assert methods["viability_jerk_clip"]["max_position_violation"] > 0.0
    assert data["fig4_jerk"]["methods"]["jerk_viability"]["acceleration_jumps"] == 0
    with np.load(tmp_path / "joint_space_jerk_trajectories.npz") as arrays:
        assert arrays["limits/jerk_viability/q"].shape[1] == 7


@settings(max_examples=12)
@given(seed=st.integers(min_value=0, max_value=2**32 - 1))
def test_from_any_seeded_viable_start_the_exact_bounds_keep_every_limit(scenario, seed):
    run = random_run(scenario.limits, 150, scenario.dt, seed)
    m = metrics(scenario, "jerk_viability", run)
    assert max(getattr(m, key) for key in FOUR) <= TOLERANCE
