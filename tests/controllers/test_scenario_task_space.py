"""The Fig. 5 scenario in quick mode: outputs and each method's observed outcome.

Observed (quick and full runs alike): with the torque held over each step, the naive bounds
with 2x dt let the elbow hit its lower limit at about 1.0 rad/s, with 20x dt at about
0.4 rad/s; Algorithm 3 with 2x dt arrives at about 0.06 rad/s and overshoots by about
5e-5 rad, because a constant torque does not give the constant acceleration Algorithm 3
assumes (Section IV). With the acceleration held instead (that assumption made exact) it
arrives at rest without any violation, as in the paper.
"""

import pytest

from controllers.scenarios import algorithm4, task_space
from controllers.scenarios.metrics import (
    RobustTaskSpaceMetrics,
    TaskSpaceMetrics,
    methods_from_dict,
)
from tests.controllers.summary_table import assert_printed, rows_of
from verify.claims.paper import AT_REST_SPEED

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def output(tmp_path_factory):
    return task_space.run(quick=True, cache_dir=tmp_path_factory.mktemp("cache"))


@pytest.fixture(scope="module")
def outcome(output):
    return output.arrays, output.summary


def test_outputs(outcome):
    arrays, summary = outcome
    assert summary["ok"] and summary["quick"]
    assert summary["methods"].keys() == set(task_space.METHODS)
    typed = methods_from_dict(summary["methods"], TaskSpaceMetrics, RobustTaskSpaceMetrics)
    for name, metrics in typed.items():
        robust = name.startswith("robust")
        assert type(metrics) is (RobustTaskSpaceMetrics if robust else TaskSpaceMetrics), name
        assert metrics.solver_failures == 0
    for method in task_space.METHODS:
        n = round(task_space.QUICK_DURATION / task_space.DT)
        assert arrays[f"{method}/q"].shape == (n + 1, 7)
        for field in ("t", "dq", "ddq", "tau", "ee_error"):
            assert f"{method}/{field}" in arrays
    assert "viability_x2@acceleration/q_sub" in arrays
    assert summary["parameters"]["kp"] == 10.0 and summary["parameters"]["w"] == 1e-3


def test_algorithm4_reported(outcome):
    _, summary = outcome
    used, urdf = summary["algorithm4"]["used"], summary["algorithm4"]["urdf_effort_limits"]
    assert used["empty_joints"] == [] and used["tau_max"]["right_s1"] == 100.0
    assert urdf["empty_joints"] == ["right_s1"]  # gravity beats 50 N m at the shoulder
    assert urdf["lb"]["right_s1"] > urdf["ub"]["right_s1"]
    assert used["samples"] == algorithm4.QUICK_N_SAMPLES and not used["from_cache"]
    limits = summary["parameters"]["limits"]
    assert limits["ddq_max"] == list(used["ub"].values())


def _elbow_dq_max(summary) -> float:
    limits, names = summary["parameters"]["limits"], summary["parameters"]["joint_names"]
    return limits["dq_max"][names.index(task_space.ELBOW)]


def test_naive_bounds_hit_the_elbow_limit(outcome):
    summary = outcome[1]
    methods = summary["methods"]
    fast, slow = methods["naive_x2"], methods["naive_x20"]
    assert fast["max_position_violation"] > 0.0 and slow["max_position_violation"] > 0.0
    assert 0.0 < slow["elbow_impact_velocity"] < fast["elbow_impact_velocity"]
    assert fast["elbow_impact_velocity"] <= _elbow_dq_max(summary)
    assert methods["braking"]["elbow_impact_velocity"] > slow["elbow_impact_velocity"]


def test_viability_with_torque_hold_is_far_safer_than_naive(outcome):
    """A held torque breaks the constant acceleration Algorithm 3 assumes (Section IV), so
    the bounds alone do not guarantee zero violation here; they do cut the overshoot and the
    impact by orders of magnitude against the naive bounds with the same step."""
    methods = outcome[1]["methods"]
    viability, naive = methods["viability_x2"], methods["naive_x2"]
    assert viability["max_position_violation"] < 0.01 * naive["max_position_violation"]
    assert viability["elbow_impact_velocity"] < 0.1 * naive["elbow_impact_velocity"]


def test_viability_with_acceleration_hold_arrives_at_rest(outcome):
    """With the acceleration held (Algorithm 3's model made exact): no violation, no impact."""
    held = outcome[1]["acceleration_hold"]
    viability = held["methods"]["viability_x2"]
    assert viability["max_position_violation"] == 0.0
    assert viability["max_velocity_violation"] == 0.0
    assert (viability["elbow_impact_velocity"] or 0.0) <= AT_REST_SPEED


def test_the_settling_bounds_with_acceleration_hold_rest_the_elbow_at_its_limit(outcome):
    """Checked on the arrays: from some step on the elbow's velocity and commanded
    acceleration stay within 1e-9 of their limits and it sits within 1e-6 of its range of
    q_min; Algorithm 3 at the same dt keeps switching its command there."""
    arrays, summary = outcome
    limits, names = summary["parameters"]["limits"], summary["parameters"]["joint_names"]
    e = names.index(task_space.ELBOW)
    q_min, span = limits["q_min"][e], limits["q_max"][e] - limits["q_min"][e]
    dq_max, ddq_max = limits["dq_max"][e], limits["ddq_max"][e]

    def still_from(method):
        dq, ddq = (
            arrays[f"{method}@acceleration/dq"][:, e],
            arrays[f"{method}@acceleration/ddq"][:, e],
        )
        for k in range(len(ddq)):
            if (abs(dq[k:]) <= 1e-9 * dq_max).all() and (abs(ddq[k:]) <= 1e-9 * ddq_max).all():
                return k
        return None

    rest = still_from("viability_settle")
    assert rest is not None
    q = arrays["viability_settle@acceleration/q"][rest:, e]
    assert (abs(q - q_min) <= 1e-6 * span).all()
    assert still_from("viability") is None
    held = summary["acceleration_hold"]["methods"]
    assert held["viability_settle"]["max_position_violation"] == 0.0
    assert held["viability_settle"]["settling"]["rest_time"] == pytest.approx(rest * task_space.DT)


def test_summary_table_rows_hold_each_methods_numbers(outcome):
    summary = outcome[1]
    lines = task_space.format_summary(summary).splitlines()
    held = lines.index("acceleration held per step (Section IV's approximation)")
    for part, block in ((summary, lines[2:held]), (summary["acceleration_hold"], lines[held:])):
        rows = rows_of(block, part["methods"])
        for name, m in part["methods"].items():
            impact, position, velocity, ee_error, failures, median = rows[name]
            assert_printed(impact, m["elbow_impact_velocity"], abs_=5e-4)
            assert_printed(position, m["max_position_violation"])
            assert_printed(velocity, m["max_velocity_violation"])
            assert_printed(ee_error, m["final_ee_error"])
            assert int(failures) == m["solver_failures"]
            assert_printed(median, m["step_time_median_ms"], abs_=5e-4)
    urdf = next(line for line in lines if line.startswith("Algorithm 4 (urdf_effort_limits)"))
    assert "right_s1" in urdf.split("empty:")[1]
