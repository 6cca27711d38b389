"""The robustness studies and section: artifacts, the cost against hand-computed intervals,
the survival study's own verdicts, and the section with and without robust sets."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import core
from tests.controllers.metrics_examples import error_metrics
from verify.artifacts.robustness import RobustnessCost, SurvivalStudy
from verify.artifacts.scenarios import AccelerationErrorRun, JointSpaceResults
from verify.claims import paper as paper_claims
from verify.report.document import Table
from verify.report.inputs import ReportInputs
from verify.report.sections import robustness
from verify.report.sections.context import Context
from verify.studies import robustness_cost, survival
from verify.studies.regions import run_regions_study


@pytest.fixture(scope="module")
def cost():
    return robustness_cost.run_robustness_cost_study(quick=True, fractions=(0.0, 0.05, 0.2))


@pytest.fixture(scope="module")
def survived():
    return survival.run_survival_study(
        quick=True,
        methods=("viability", "robust_viability"),
        grid=(0.0, 0.05),
        seeds=(0,),
        bisection_steps=0,
    )


def test_artifacts_round_trip(cost, survived, tmp_path):
    for artifact in (cost, survived):
        artifact.write(tmp_path)
        assert type(artifact).read(tmp_path) == artifact
    run = AccelerationErrorRun([0.6], 4, 0, {"viability": error_metrics(first_joint_gap=-1e-4)})
    results = JointSpaceResults("fig4", True, True, {}, {}, acceleration_errors=run)
    results.write(tmp_path)
    assert JointSpaceResults.read(tmp_path) == results
    assert "acceleration_errors" not in JointSpaceResults("fig4", True, True, {}, {}).to_json()


def test_share_given_up_on_hand_made_intervals():
    nominal = np.array([2.0, 2.0, 2.0, 2.0])
    lb, ub = np.array([-1.0, -0.5, 0.5, -1.0]), np.array([1.0, 0.5, -0.5, 1.2])
    robust_lb, robust_ub = np.array([-1.0, -1.0, 0.0, -1.0]), np.array([1.0, 1.0, 0.0, 1.0])
    in_kernel = np.array([True, True, False, True])
    share = robustness_cost.share_given_up(nominal, lb, ub, in_kernel)
    # given up: 0, 0.5, 1 (empty), 1 - 2.2 / 2 clipped to 0
    assert share.median == pytest.approx(0.25)
    assert share.mean == pytest.approx(1.5 / 4)
    assert share.p90_in_robust_kernel == pytest.approx(np.percentile([0.0, 0.5, 0.0], 90))
    assert share.empty == 0.25
    # the last one admits 1.2 > 1.0; the empty third admits nothing
    assert robustness_cost.unsafe_share(lb, ub, robust_lb, robust_ub, 1e-12) == 0.25


def test_cost_at_zero_error_is_zero_and_grows_with_the_error(cost):
    zero, five, twenty = cost.errors
    assert zero.robust.median == zero.tightened.median == 0.0
    assert zero.outside_robust_kernel == zero.tightened_unsafe == 0.0
    assert 0.0 < five.robust.median < twenty.robust.median
    assert five.outside_robust_kernel <= twenty.outside_robust_kernel
    # tightening admits accelerations the robust bounds exclude, somewhere
    assert five.tightened_unsafe > 0.0


def test_cost_where_the_velocity_bound_is_active():
    """At q = 0, dq = 1.95 rad/s of the Fig. 4 joint the upper bound is the velocity one,
    (dq_max - dq) / dt = 5 rad/s^2, and the lower one -ddq_max: against an error E the next
    velocity dq + dt (a + e) <= dq_max asks a <= 5 - E, so E / 17 of the interval is given
    up by the robust bounds and 2 E / 17 by tightening, which is unsafe nowhere here."""
    params, error = paper_claims.FIG4, 0.05 * paper_claims.FIG4.ddq_max
    state = (np.zeros((1, 1)), np.full((1, 1), 1.95))
    lb, ub = core.acc_bounds(*state, params.limits, params.dt)
    assert (float(lb[0, 0]), float(ub[0, 0])) == pytest.approx((-12.0, 5.0))
    at = robustness_cost.cost_at(params, *state, 0.05, 1e-9)
    assert at.robust.median == pytest.approx(error / 17.0)
    assert at.tightened.median == pytest.approx(2.0 * error / 17.0)
    assert at.tightened_unsafe == at.outside_robust_kernel == 0.0


def test_robust_survives_five_percent_where_viability_does_not(survived):
    robust, nominal = survived.methods["robust_viability"], survived.methods["viability"]
    assert robust.survived is not None and robust.survived >= 0.05
    assert nominal.survived is not None and nominal.survived < 0.05
    assert nominal.failed == 0.05
    failing = [t for t in nominal.trials if not t.survived]
    assert failing and failing[0].max_position_violation > survived.tolerance
    assert all(t.survived for t in robust.trials)


def test_format_survival_names_every_method(survived, cost):
    text = survival.format_survival(survived)
    assert "robust_viability" in text and ">= 5%" in text
    assert len(robustness_cost.format_cost(cost).splitlines()) == 2 + len(cost.errors)


def certificate_set(name: str, accel_error: float):
    return SimpleNamespace(
        name=name,
        accel_error=accel_error,
        position_error=0.0,
        velocity_error=0.0,
        dt=0.01,
        condition_11=True,
        exact=True,
        passed={"socp": True},
        n_states=8,
    )


def render(tmp_path, **artifacts):
    inputs = ReportInputs(out=tmp_path, **artifacts)
    ctx = Context(inputs=inputs, fig_dir=tmp_path, log=lambda m: None)
    return robustness.section(ctx)


def tables(section) -> dict[str, Table]:
    return {b.header[0]: b for b in section.blocks if isinstance(b, Table)}


@pytest.fixture(scope="module")
def regions_study():
    return run_regions_study()


def test_section_renders_the_robust_sets_when_present(tmp_path, regions_study):
    certificate = SimpleNamespace(
        parameter_sets=[certificate_set("fig4", 0.0), certificate_set("fig4_e5", 0.6)]
    )
    section = render(tmp_path, certificate=certificate, regions=regions_study)
    rows = tables(section)["set"].rows
    assert [r[0] for r in rows] == ["fig4_e5"]
    assert rows[0][1] == "0.6"
    assert (tmp_path / "robust_kernel.png").is_file()


def test_section_without_robust_sets_or_studies(tmp_path):
    certificate = SimpleNamespace(parameter_sets=[certificate_set("fig4", 0.0)])
    section = render(tmp_path, certificate=certificate)
    text = "\n".join(b for b in section.blocks if isinstance(b, str))
    assert "no robust sets in this certificate" in text
    for needed in (
        "regions.json",
        "robustness_cost.json",
        "robust_survival.json",
        "joint_space.json",
    ):
        assert f"needs `{needed}`" in text
    assert not tables(section)


def test_section_renders_the_studies(tmp_path, cost, survived):
    assert isinstance(cost, RobustnessCost) and isinstance(survived, SurvivalStudy)
    section = render(tmp_path, robustness_cost=cost, survival=survived)
    shown = tables(section)
    assert len(shown["E / ddq_max"].rows) == len(cost.errors)
    rows = {r[0]: r for r in shown["method"].rows}
    assert rows["viability"][2] == "5 %"  # fails at
    assert rows["robust_viability"][1].startswith(">= 5 %")
    assert (tmp_path / "robustness_cost.png").is_file()
