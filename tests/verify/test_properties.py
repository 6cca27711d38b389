"""Hypothesis properties of the verification side: round trips of what the stages hand to
each other (sampler -> store, store, certificate, config), and two geometric facts the
certificate relies on, with the corners ``(q_max, 0)``, ``(q_min, 0)`` and ``|dq| = dq_max``
as explicit examples."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from hypothesis import event, example, given, settings
from hypothesis import strategies as st

import core
from tests.verify.conftest import DoubleOracle
from verify.artifacts.certificate import MIN_COMPARED, Certificate
from verify.campaign import CampaignConfig
from verify.campaign.rows import closed_form, result_rows
from verify.campaign.worker import Solve, TaskResult
from verify.certificate.aggregate import build_certificate
from verify.claims import paper as paper_claims
from verify.oracles.horizon_problem import first_step_bounds, frame_limits, from_frame, to_frame
from verify.sampling.strata import sample_states
from verify.sets.config_file import parameter_sets_to_toml, parse_parameter_sets
from verify.sets.definition import ParameterSet
from verify.sets.viability import viability_margin
from verify.store import CampaignStore, ResultRow

SETS = {"fig3": paper_claims.FIG3, "fig4": paper_claims.FIG4}
finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@st.composite
def parameter_sets(draw) -> ParameterSet:
    """Valid one-joint sets: any finite limits with q_min < q_max and positive rates."""
    q_min = draw(st.floats(-10.0, 9.0))
    span = draw(st.floats(1e-3, 10.0))
    return ParameterSet(
        draw(st.from_regex(r"[a-z][a-z0-9_]{0,11}", fullmatch=True)),
        q_min,
        q_min + span,
        draw(st.floats(1e-2, 20.0)),
        draw(st.floats(1e-1, 100.0)),
        draw(st.floats(1e-4, 0.5)),
    )


@given(st.lists(parameter_sets(), min_size=1, max_size=4, unique_by=lambda p: p.name))
def test_config_file_round_trip(sets):
    """What ``parameter_sets_to_toml`` writes, the config reader reads back exactly."""
    assert parse_parameter_sets(tomllib.loads(parameter_sets_to_toml(sets))) == sets


def _states(name: str) -> st.SearchStrategy[tuple[float, float]]:
    p = SETS[name]
    return st.tuples(st.floats(p.q_min, p.q_max), st.floats(-p.dq_max, p.dq_max))


def _rows(sample, oracle: str = "double") -> list[ResultRow]:
    """Store rows of the double oracle on every state, joined as the campaign joins them."""
    double = DoubleOracle(sample.params)
    solves = []
    for i in range(len(sample)):
        r = double.solve(float(sample.q[i]), float(sample.dq[i]))
        solves.append(Solve(oracle, i, r.lb, r.ub, r.lb_outer, r.ub_outer, r.status, r.solve_time))
    name = sample.params.name
    result = TaskResult(f"{name}#0000", name, tuple(solves), (), 0.0)
    return result_rows(result, sample, closed_form(sample), result.task_id)


def _same(a: ResultRow, b: ResultRow) -> bool:
    for field in a.__dataclass_fields__:
        x, y = getattr(a, field), getattr(b, field)
        if isinstance(x, float) and math.isnan(x):
            if not (isinstance(y, float) and math.isnan(y)):
                return False
        elif x != y:
            return False
    return True


#: Examples of the properties that sample, solve and store states (each one ~0.1 s).
HEAVY = settings(max_examples=25)


@HEAVY
@given(
    name=st.sampled_from(sorted(SETS)),
    n=st.integers(1, 40),
    seed=st.integers(0, 2**32 - 1),
)
def test_sampler_through_the_store_round_trip(tmp_path_factory, name, n, seed):
    """A sample written to the store as rows reads back as the same sample: same states,
    strata and regions, bit for bit, in state order (what --resume and the certificate
    rely on); and the sampler is a function of (set, n, seed)."""
    sample = sample_states(SETS[name], n, seed)
    again = sample_states(SETS[name], n, seed)
    np.testing.assert_array_equal(sample.q, again.q)
    np.testing.assert_array_equal(sample.dq, again.dq)
    rows = _rows(sample)
    with CampaignStore.open(tmp_path_factory.mktemp("store"), {"c": 1}, resume=False) as store:
        store.write_tasks([(rows[0].task_id, name, rows)])
        back = store.rows(name)
    assert len(back) == len(rows) and all(_same(a, b) for a, b in zip(rows, back, strict=True))
    np.testing.assert_array_equal([r.state["q"] for r in back], sample.q)
    np.testing.assert_array_equal([r.state["dq"] for r in back], sample.dq)
    assert tuple(r.stratum for r in back) == sample.stratum


@HEAVY
@given(
    name=st.sampled_from(sorted(SETS)),
    n=st.integers(1, 30),
    seed=st.integers(0, 1000),
    biased=st.integers(0, 29),
)
def test_certificate_json_round_trip(name, n, seed, biased):
    """The certificate read back from its JSON is the certificate written; an exact oracle
    passes, and one answer 1e-3 off (tolerance 1e-9) fails the pair and the certificate."""
    params = SETS[name]
    sample = sample_states(params, n, seed)
    rows = _rows(sample)
    is_biased = biased < len(rows) and rows[biased].status == "ok"
    if is_biased:  # one state out of tolerance
        event("one answer biased")
        r = rows[biased]
        rows[biased] = ResultRow(**{**r.__dict__, "ub": r.ub + 1e-3, "err_ub": 1e-3})
    config = CampaignConfig(parameter_sets=(params,), samples=n, seed=seed, oracles=("double",))
    cert = build_certificate(
        config.as_dict(),
        [params],
        rows,
        {(name, "double"): (1e-9, "test double")},
        {name: sample.counts()},
    )
    assert Certificate.from_json(cert.to_json()).to_json() == cert.to_json()
    (pair,) = cert.details
    assert pair.n_states == n and pair.failures == 0
    if is_biased:
        assert pair.out_of_tolerance == 1 and pair.max_abs_err_ub == pytest.approx(1e-3)
        assert not pair.passed and not cert.certified
        assert pair.worst_ub is not None and pair.worst_ub.q == rows[biased].state["q"]
    else:
        # Everything agrees; it passes (and certifies) on enough compared states only.
        compared = sum(1 for r in rows if r.viable and r.status == "ok")
        assert pair.out_of_tolerance == 0 and pair.agrees and pair.n_compared == compared
        assert pair.passed == cert.certified == (compared >= MIN_COMPARED)


@given(state=_states("fig3"), name=st.just("fig3"))
@example(state=(0.5, 0.0), name="fig3")  # (q_max, 0)
@example(state=(-0.5, 0.0), name="fig3")  # (q_min, 0)
@example(state=(0.0, 2.0), name="fig3")  # |dq| = dq_max
@example(state=(0.0, -2.0), name="fig3")
@example(state=(2.0, 0.0), name="fig4")
@example(state=(-2.0, 0.0), name="fig4")
@example(state=(0.0, 2.0), name="fig4")
def test_viability_margin_has_the_sign_of_the_kernel(state, name):
    """The certificate's margin (in units of dq_max) is >= 0 exactly on Vc (eq. (10)), and
    0 on its boundary: the corners and the velocity limit have margin 0."""
    q, dq = state
    p = SETS[name]
    margin = float(viability_margin(np.array([q]), np.array([dq]), p)[0])
    viable = bool(core.is_viable([[q]], [[dq]], p.limits)[0, 0])
    assert (margin >= 0.0) == viable
    if q in (p.q_min, p.q_max) or abs(dq) == p.dq_max:
        assert margin <= 0.0


@given(state=_states("fig4"), name=st.just("fig4"))
@example(state=(2.0, 0.0), name="fig4")  # (q_max, 0)
@example(state=(-2.0, 0.0), name="fig4")  # (q_min, 0)
@example(state=(0.0, 2.0), name="fig4")  # |dq| = dq_max
@example(state=(0.0, -2.0), name="fig4")
@example(state=(0.5, 0.0), name="fig3")
@example(state=(-0.5, 0.0), name="fig3")
@example(state=(0.0, -2.0), name="fig3")
def test_the_oracles_step_0_interval_contains_algorithm_3(state, name):
    """The horizon oracles' exact step-0 interval (position limits inside the step and the
    acceleration limits only, computed without core) contains Algorithm 3's interval, which
    adds the velocity and viability constraints."""
    q, dq = state
    p = SETS[name]
    if not core.is_viable([[q]], [[dq]], p.limits)[0, 0]:
        return
    q0, dq0, mirrored = to_frame(q, dq, p)
    lo, hi = from_frame(*first_step_bounds(q0, dq0, frame_limits(p), p.dt), mirrored)
    lb, ub = (float(b[0]) for b in core.acc_bounds([q], [dq], p.limits, p.dt))
    slack = 1e-9 * p.ddq_max
    assert lo - slack <= lb and ub <= hi + slack
