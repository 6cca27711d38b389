"""verify.claims.paper: the reference parameters agree with the scenarios, and each rule judges
hand-made measurements the way the paper's statement reads."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from controllers.scenarios import joint_space, task_space
from controllers.scenarios.metrics import AccelerationErrorMetrics
from tests.controllers.metrics_examples import joint_space_metrics, task_space_metrics
from verify.artifacts.bench import BenchResults
from verify.artifacts.scenarios import (
    AccelerationErrorRun,
    AccelerationHold,
    JointSpaceResults,
    TaskSpaceResults,
)
from verify.claims import paper as paper_claims


def test_reference_parameters_are_the_ones_the_scenarios_use():
    fig4 = joint_space.fig4_scenario(quick=True)
    first = {k: float(getattr(fig4.limits, k)[0]) for k in ("q_min", "q_max", "dq_max", "ddq_max")}
    assert first == {
        "q_min": paper_claims.FIG4.q_min,
        "q_max": paper_claims.FIG4.q_max,
        "dq_max": paper_claims.FIG4.dq_max,
        "ddq_max": paper_claims.FIG4.ddq_max,
    }
    assert fig4.dt == paper_claims.FIG4.dt
    assert set(paper_claims.FIG5_IMPACT_VELOCITY) <= set(task_space.ACCELERATION_HOLD_METHODS)
    assert set(paper_claims.FIG5_IMPACT_VELOCITY) <= set(task_space.METHODS)
    assert {*paper_claims.NAIVE_LARGER, *paper_claims.VIABILITY_ALL} <= set(joint_space.METHODS)
    assert paper_claims.FIG3.condition_11 and paper_claims.FIG4.condition_11


def joint_space_results(**methods) -> JointSpaceResults:
    return JointSpaceResults(
        scenario="joint-space",
        quick=False,
        ok=True,
        methods=methods,
        parameters={"limits": {"q_max": [paper_claims.FIG4.q_max]}},
    )


def metrics(position=0.0, impact=None, jumps=0, velocity=0.0):
    return joint_space_metrics(
        max_position_violation=position,
        max_velocity_violation=velocity,
        impact_velocity=impact,
        acceleration_jumps=jumps,
    )


def verdicts(evidence) -> dict[str, str]:
    return {f"{v.where}: {v.claim}": v.verdict for v in paper_claims.judge_claims(evidence)}


def fig4_verdicts(**methods) -> list[str]:
    evidence = paper_claims.Evidence(joint_space=joint_space_results(**methods))
    return [v.verdict for v in paper_claims.judge_claims(evidence) if v.where.startswith("Fig. 4")]


def paper_like_fig4(**changes):
    methods = {
        "naive": metrics(0.05, 2.0),
        "naive_x2": metrics(0.04, 1.5),
        "naive_x5": metrics(0.03, 1.0),
        "naive_x20": metrics(0.01, 0.5),
        "viability": metrics(jumps=10),
        "viability_x2": metrics(jumps=2),
        "viability_x5": metrics(jumps=1),
        "viability_x20": metrics(jumps=0),
    }
    methods.update(changes)
    return methods


def test_fig4_as_the_paper_describes_it_is_reproduced():
    # the oscillation claim needs the trajectories: not measured here
    assert fig4_verdicts(**paper_like_fig4()) == ["reproduced"] * 3 + ["not measured"] + [
        "reproduced"
    ]


@pytest.mark.parametrize(
    ("change", "index"),
    [
        ({"naive": metrics(0.0, None)}, 0),  # naive does not violate
        ({"naive_x20": metrics(0.0, 0.5)}, 1),  # a larger dt removes the violation
        ({"naive_x5": metrics(0.03, 2.5)}, 1),  # a larger dt raises the impact velocity
        ({"viability_x5": metrics(1e-3)}, 2),  # Algorithm 3 violates
        ({"viability_x20": metrics(jumps=10)}, 4),  # larger dt does not smooth
    ],
)
def test_fig4_against_the_paper_is_not_reproduced(change, index):
    assert fig4_verdicts(**paper_like_fig4(**change))[index] == "not reproduced"


def test_one_ulp_past_the_limit_is_reported_as_such():
    ulp = float(np.spacing(paper_claims.FIG4.q_max))
    verdict = fig4_verdicts(**paper_like_fig4(viability=metrics(ulp, jumps=10)))[2]
    assert verdict == "reproduced within one ulp"
    verdict = fig4_verdicts(**paper_like_fig4(viability=metrics(3 * ulp, jumps=10)))[2]
    assert verdict == "not reproduced"


def test_oscillation_counts_sign_changes_after_reaching_the_limit():
    q_max = 2.0
    t = np.linspace(0.0, 1.0, 101)
    q = np.minimum(q_max - 1e-4 * np.abs(np.sin(20 * t)), q_max)[:, None]
    q[:10] = 0.0
    dq = np.gradient(q[:, 0], t)[:, None]
    found = paper_claims.oscillation({"viability/q": q, "viability/dq": dq}, "viability", q_max)
    assert found["reached"] and found["sign_changes"] > 0
    assert paper_claims.oscillation({}, "viability", q_max) is None


def task_space_results(torque: dict, held: dict) -> TaskSpaceResults:
    return TaskSpaceResults(
        scenario="task-space",
        quick=False,
        ok=True,
        methods=torque,
        parameters={},
        acceleration_hold=AccelerationHold("held", held),
    )


def elbow(impact, violation=0.0):
    return task_space_metrics(elbow_impact_velocity=impact, max_position_violation=violation)


def fig5_verdicts(torque, held) -> list[str]:
    evidence = paper_claims.Evidence(task_space=task_space_results(torque, held))
    return [v.verdict for v in paper_claims.judge_claims(evidence) if v.where.startswith("Fig. 5")]


def test_fig5_verdicts_compare_both_holds_and_the_paper_numbers():
    exact = {
        "naive_x2": elbow(1.4, 0.01),
        "naive_x20": elbow(0.3, 0.01),
        "viability_x2": elbow(0.0),
    }
    assert fig5_verdicts(exact, exact) == ["reproduced"] * 3
    slower = {**exact, "naive_x2": elbow(0.7, 0.01), "naive_x20": elbow(0.1, 0.01)}
    assert (
        fig5_verdicts(slower, slower)[:2] == ["reproduced qualitatively (the number differs)"] * 2
    )
    overshoot = {**exact, "viability_x2": elbow(0.05, 1e-5)}
    assert fig5_verdicts(overshoot, exact)[2] == "partly (acceleration held only)"


def test_without_artifacts_nothing_is_measured():
    assert set(verdicts(paper_claims.Evidence()).values()) == {"not measured"}


def test_every_claim_names_where_the_paper_makes_it():
    for claim in paper_claims.CLAIMS:
        assert claim.where and claim.statement and claim.paper


@pytest.mark.parametrize(
    ("seconds_per_million", "verdict"),
    [(100.0, "faster (3x)"), (290.0, "faster (1x)"), (310.0, "slower"), (3000.0, "slower")],
)
def test_algorithm4_is_judged_against_the_papers_five_minutes_per_million(
    seconds_per_million, verdict
):
    entry = {"seconds_per_item": seconds_per_million / 1e6}
    bench = BenchResults(machine={}, quick=False, entries={"torque_bounds": entry}, curves={})
    _, result = paper_claims._algorithm4_time(paper_claims.Evidence(benchmarks=bench))
    assert result == verdict


def robust_verdicts(evidence) -> list[str]:
    return [v.verdict for v in paper_claims.judge_claims(evidence) if v.where.startswith("VI")]


def fig4_with_errors(**methods) -> paper_claims.Evidence:
    with_gap = {
        name: AccelerationErrorMetrics(**m.to_dict(), first_joint_gap=0.0)
        for name, m in methods.items()
    }
    run = AccelerationErrorRun(bound=[0.6] * 7, pieces=4, seed=0, methods=with_gap)
    results = joint_space_results(**paper_like_fig4())
    return paper_claims.Evidence(joint_space=dataclasses.replace(results, acceleration_errors=run))


def test_fig4_with_errors_needs_the_nominal_to_violate_and_the_robust_not():
    judged = robust_verdicts(
        fig4_with_errors(viability=metrics(1e-4), robust_viability=metrics(0.0))
    )
    assert judged[0] == "reproduced"
    judged = robust_verdicts(
        fig4_with_errors(viability=metrics(1e-4), robust_viability=metrics(velocity=1e-12))
    )
    assert judged[0] == "not reproduced"
    judged = robust_verdicts(fig4_with_errors(viability=metrics(), robust_viability=metrics()))
    assert judged[0] == "not reproduced"
    assert robust_verdicts(joint_space_results_evidence())[0] == "not measured"


def joint_space_results_evidence() -> paper_claims.Evidence:
    return paper_claims.Evidence(joint_space=joint_space_results(**paper_like_fig4()))


def robust_fig5(position=0.0, impact=None, ee=0.1):
    return task_space_metrics(
        max_position_violation=position, elbow_impact_velocity=impact, final_ee_error=ee
    )


@pytest.mark.parametrize(
    ("robust", "verdict"),
    [
        (robust_fig5(), "reproduced"),
        (robust_fig5(position=1e-10, impact=0.005), "reproduced"),
        (robust_fig5(position=1e-6), "not reproduced"),  # beyond the solver's tolerance
        (robust_fig5(impact=0.05), "not reproduced"),  # an impact
        (robust_fig5(ee=0.2), "not reproduced"),  # the end effector ends farther away
    ],
)
def test_fig5_robust_rule(robust, verdict):
    nominal = robust_fig5(position=1e-3, impact=0.1, ee=0.1)
    torque = {"viability_x2": nominal, "viability": nominal, "robust_viability": robust}
    evidence = paper_claims.Evidence(task_space=task_space_results(torque, {}))
    assert robust_verdicts(evidence)[1] == verdict


def test_fig5_robust_rule_without_the_nominal_runs_is_not_measured():
    evidence = paper_claims.Evidence(
        task_space=task_space_results({"robust_viability": robust_fig5()}, {})
    )
    assert robust_verdicts(evidence)[1] == "not measured"
    judged = [v for v in paper_claims.judge_claims(evidence) if v.where.startswith("VI")][1]
    assert "never reaches its limit" in judged.ours


def _with_decre(study, velocity):
    """The Fig. 1 curves of ``study`` with [6]'s upper branch replaced by ``velocity``."""
    curves = [
        dataclasses.replace(h, velocity=dataclasses.replace(h.velocity, upper=list(velocity)))
        if h.method == "decre"
        else h
        for h in study.heuristics
    ]
    return dataclasses.replace(study, heuristics=curves)


def test_fig1_judges_the_reconstruction_of_6_by_its_curve():
    """[6]'s curve below (8) is conservative; one lifted above (8) is not; a jump in it shows
    as a slope far above 1/dt; without the curve the claim is not measured."""
    from verify.studies.regions import state_space

    study = state_space()
    (decre,) = (h for h in study.heuristics if h.method == "decre")
    ours, verdict = paper_claims._figure_1(paper_claims.Evidence(state_space=study))
    assert verdict == "partly (conservative; no discontinuity)"
    assert "continuous" in ours
    lifted = np.array(decre.velocity.upper) + 0.5
    assert (
        paper_claims._figure_1(paper_claims.Evidence(state_space=_with_decre(study, lifted)))[1]
        is False
    )
    jump = np.array(decre.velocity.upper)
    jump[len(jump) // 2 :] -= 1.0
    ours, _ = paper_claims._figure_1(paper_claims.Evidence(state_space=_with_decre(study, jump)))
    slope = float(ours.split("steepest slope ")[1].split()[0])
    assert slope > 2 / decre.step  # the reconstruction itself: below 1 / dt
    assert paper_claims._figure_1(paper_claims.Evidence()) is None
