"""The certificate's bracketed rows: only on a sandwich model's sets, only inside the bracket
of the inner and outer values."""

import dataclasses
import math

from tests.verify.certificate_rows import row
from verify.certificate.rules import (
    BRACKETED,
    COMPARED,
    FALSE_INFEASIBLE,
    OUT_OF_TOLERANCE,
    classify,
    evaluate_pair,
)
from verify.models.envelope.sets import fr3_envelope_sets
from verify.models.jerk_limited.sets import franka_parameter_sets

ENVELOPE = fr3_envelope_sets()[1]
JERK = franka_parameter_sets()[8]
TOL = 1e-5


def _infeasible(outer):
    """Inner infeasible (the restriction), outer values kept (the relaxation)."""
    return dataclasses.replace(
        row(0, status="infeasible", cf=(2.2, 4.4)), lb_outer=outer[0], ub_outer=outer[1]
    )


def test_inner_infeasible_inside_the_bracket_is_bracketed_on_an_envelope_set_only():
    inside = _infeasible((-5.6, 4.4 + 0.5 * TOL))
    assert classify(ENVELOPE, inside, TOL, 1e-6) == BRACKETED
    assert classify(JERK, inside, TOL, 1e-6) == FALSE_INFEASIBLE
    beyond = _infeasible((-5.6, 4.4 - 2 * TOL))  # the closed form admits more than the relaxation
    assert classify(ENVELOPE, beyond, TOL, 1e-6) == FALSE_INFEASIBLE
    unsolved = _infeasible((math.nan, math.nan))
    assert classify(ENVELOPE, unsolved, TOL, 1e-6) == FALSE_INFEASIBLE


def test_an_inner_value_off_the_closed_form_is_bracketed_between_inner_and_outer():
    off = row(0, cf=(-1.0, 1.0), oracle=(-1.0, 0.9), outer=(-1.0, 1.2))
    assert classify(ENVELOPE, off, TOL, 1e-6) == BRACKETED
    assert classify(JERK, off, TOL, 1e-6) == OUT_OF_TOLERANCE
    # the closed form below the inner value: the restriction admits it, so no bracket holds
    below = row(0, cf=(-1.0, 0.8), oracle=(-1.0, 0.9), outer=(-1.0, 1.2))
    assert classify(ENVELOPE, below, TOL, 1e-6) == OUT_OF_TOLERANCE
    assert classify(ENVELOPE, row(0, outer=(-1.0, 1.0)), TOL, 1e-6) == COMPARED
    # within tolerance of the inner value, but the relaxation admits more: only a bracket
    assert classify(ENVELOPE, row(0), TOL, 1e-6) == BRACKETED
    assert classify(JERK, row(0), TOL, 1e-6) == COMPARED


def test_the_verdict_counts_and_lists_bracketed_states_on_an_envelope_set():
    rows = [row(i, name=ENVELOPE.name, outer=(-1.0, 1.0)) for i in range(10)] + [
        dataclasses.replace(_infeasible((-5.6, 4.4)), state_index=10, parameter_set=ENVELOPE.name)
    ]
    verdict = evaluate_pair(ENVELOPE, "socp", rows, 11, (TOL, "t"), 1e-6, samples=200)
    assert verdict.passed and verdict.bracketed == 1 and verdict.n_compared == 10
    assert [s.state_index for s in verdict.bracketed_states or []] == [10]
    jerk = evaluate_pair(JERK, "socp", rows, 11, (TOL, "t"), 1e-6, samples=200)
    assert jerk.bracketed is None and jerk.false_infeasible == 1 and not jerk.passed
