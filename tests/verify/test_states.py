"""How many states a campaign draws per set (verify.sampling.budget): the floor, the printed
line, and the ``--samples`` that gives a set a number of states."""

from __future__ import annotations

import pytest

from verify.models.jerk_limited.model import JERK_STATE_STEPS
from verify.models.robust.model import ROBUST_STATE_DIVISOR
from verify.sampling.budget import (
    MIN_SET_STATES,
    describe_states,
    samples_for,
    states_per_set,
)
from verify.sets.definition import ParameterSet

NOMINAL = ParameterSet("nominal", -0.5, 0.5, 2.0, 10.0, 0.1)
ROBUST = ParameterSet("robust", -2.0, 2.0, 2.0, 12.0, 0.01, accel_error=0.6)
#: Franka Panda joint 1 at 1 kHz: N* = 145 + 10 + 4 = 159 (docs/jerk_oracles.md).
JERK = ParameterSet("jerk", -2.8973, 2.8973, 2.175, 15.0, 0.001, jerk_max=7500.0)


def test_up_to_the_floor_every_set_gets_what_is_asked():
    for samples in (1, 6, 12, MIN_SET_STATES):
        assert [states_per_set(p, samples) for p in (NOMINAL, ROBUST, JERK)] == [samples] * 3


def test_beyond_the_floor_the_costly_sets_get_their_share_but_never_fewer_than_it():
    assert states_per_set(NOMINAL, 200) == 200
    assert states_per_set(ROBUST, 200) == 100
    assert states_per_set(ROBUST, 30) == 20  # 15, raised to the floor
    assert JERK.stopping_steps == 159
    assert states_per_set(JERK, 200) == 20  # 200 x 10 // 159 = 12, raised to the floor
    assert states_per_set(JERK, 1000) == 62  # 1000 x 10 // 159


@pytest.mark.parametrize("params", [NOMINAL, ROBUST, JERK], ids=lambda p: p.name)
@pytest.mark.parametrize("n", [1, 7, 20, 21, 25, 62, 63, 150])
def test_samples_for_is_the_smallest_samples_giving_n_states(params, n):
    samples = samples_for(params, n)
    assert states_per_set(params, samples) >= n
    assert samples == 1 or states_per_set(params, samples - 1) < n


def test_the_printed_line_gives_each_kind_its_count_and_rule():
    fr3 = ParameterSet("fr3", -2.7437, 2.7437, 2.62, 10.0, 0.001, jerk_max=5000.0)
    line = describe_states([NOMINAL, ROBUST, JERK, fr3], 200)
    assert line.startswith("4 parameter set(s), 340 states: ")
    assert "200 on each of 1 nominal set(s) (--samples 200)" in line
    assert "100 on each of 1 robust set(s) (--samples / 2)" in line
    assert "20 on each of 2 jerk set(s) (--samples x 10 / N*, at least 20)" in line
    # A jerk-only campaign of --samples 20 says 20 states per set, what it checks.
    assert describe_states([JERK], 20) == (
        "1 parameter set(s), 20 states: 20 on each of 1 jerk set(s) (--samples x 10 / N*, "
        "at least 20)"
    )


def test_the_help_of_samples_says_what_each_set_gets(capsys):
    from verify.commands import build_parser

    with pytest.raises(SystemExit):
        build_parser().parse_args(["certify", "--help"])
    text = " ".join(capsys.readouterr().out.split())  # argparse wraps the lines
    assert f"--samples SAMPLES states per parameter set up to {MIN_SET_STATES}; " in text
    assert f"a robust set N / {ROBUST_STATE_DIVISOR}" in text
    assert f"a jerk set N x {JERK_STATE_STEPS} / N*, each at least {MIN_SET_STATES}" in text
