"""The oracles at the supported extremes (verify.oracles.step_units), the robust sets the horizon
programs cannot answer (refused at load), and the retry that rescues Ipopt's rare stall."""

from __future__ import annotations

import math

import numpy as np
import pytest

import core
from verify.campaign import CampaignConfig
from verify.models.jerk_limited.keys import has_jerk
from verify.oracles import OK, build_oracle
from verify.oracles.step_units import SI, StepUnits, program_units
from verify.sets.definition import ConfigError, ParameterSet

pytestmark = pytest.mark.slow

#: The extreme set of the report: q range 1e-4, dq_max 1e3, ddq_max 1e6, dt 1e-6 (N* = 1002).
EXTREME = ParameterSet("extreme", -5e-5, 5e-5, 1e3, 1e6, 1e-6)
#: Two of its stratified states (sampler seed 0, 12 states) where the SOCP in SI units
#: answered "ok" with [7.1e5, 1e6] against [9.97e5, 1e6], and [-1e6, 1e6] against
#: [-8.9e5, 1e6].
EXTREME_STATES = [
    (-2.7374806751697635e-05, -6.723720817497515),
    (6.2495566724901956e-06, -8.806749358902152),
]
FIG3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)


@pytest.mark.parametrize("state", EXTREME_STATES)
@pytest.mark.parametrize("name", ["socp", "ipopt"])
def test_horizon_oracles_at_the_extreme_magnitudes_agree_with_the_closed_form(name, state):
    oracle = build_oracle(name, EXTREME)
    assert oracle.units != SI  # outside the tuned magnitudes: step units
    result = oracle.solve(*state)
    lb, ub = (float(b[0]) for b in core.acc_bounds(*state, EXTREME.limits, EXTREME.dt))
    tolerance = oracle.tolerance().value
    assert result.status == OK
    assert abs(result.lb - lb) <= tolerance and abs(result.ub - ub) <= tolerance, (result, lb, ub)


@pytest.mark.parametrize(
    ("dt", "ddq_max"), [(1e-6, 1e6), (0.1, 10.0), (0.013, 12.0), (10.0, 1e-6), (1e-6, 1e-6)]
)
def test_step_units_are_powers_of_two_near_one_step(dt, ddq_max):
    units = StepUnits.of(dt, ddq_max)
    for unit in (units.time, units.position):
        assert math.frexp(unit)[0] == 0.5  # a power of two: scaling is exact
    assert 2**-0.5 <= dt / units.time <= 2**0.5
    assert 0.5**1.5 <= ddq_max / units.acceleration <= 2**1.5


def test_step_units_map_limits_and_states_back_bit_for_bit():
    units = StepUnits.of(EXTREME.dt, EXTREME.ddq_max)
    scaled = units.limits(EXTREME.limits)
    for field, unit in (("q_min", units.position), ("dq_max", units.velocity)):
        assert float(getattr(scaled, field)[0]) * unit == float(getattr(EXTREME.limits, field)[0])
    q = np.array([s[0] for s in EXTREME_STATES])
    assert np.array_equal(q / units.position * units.position, q)


def test_the_built_in_magnitudes_keep_si_units():
    """Where the solver settings were tuned and measured, the programs are unchanged; the
    jerk NLP (1 kHz sets, outside those magnitudes) stays in SI units, where its tolerance
    was derived and measured, and the jerk SOCP is in step units, where its position rows
    are met to ~1e-15 rad instead of ~1e-11 (verify.models.jerk_limited.socp)."""
    from verify.models.jerk_limited.horizon import JerkHorizonMixin
    from verify.models.velocity.keys import is_velocity_set
    from verify.sets.config_file import default_parameter_sets

    for p in default_parameter_sets():
        # the 1 kHz settle set is outside them too; the velocity programs have their own units
        if not has_jerk(p) and not p.settle and not is_velocity_set(p):
            assert program_units(p.q_max - p.q_min, p.dq_max, p.ddq_max, p.dt) == SI, p.name
    assert any(has_jerk(p) for p in default_parameter_sets())
    assert JerkHorizonMixin.program_units(None) == SI  # type: ignore[arg-type]
    fig4_jerk = next(p for p in default_parameter_sets() if p.name == "fig4_jerk")
    # dt = 0.01 s and ddq_max T^2 = 12 * 2^-14 s^2, each rounded to a power of two
    assert build_oracle("socp", fig4_jerk).units == StepUnits(2.0**-7, 2.0**-10)
    assert build_oracle("ipopt", fig4_jerk).units == SI
    assert build_oracle("socp", FIG3).units == SI


def test_a_robust_set_no_inner_program_answers_is_refused_at_load():
    """E > ddq_max / 3 and no cycling box: every inner answer would be "outside scope"."""
    beyond = ParameterSet("beyond", -0.5, 0.5, 2.0, 10.0, 0.1, accel_error=3.5)
    with pytest.raises(ConfigError, match=r"'beyond'.*E = 3.5 > ddq_max / 3 = 3.33333"):
        CampaignConfig(parameter_sets=(beyond,), samples=4)
    # The dense oracle answers it; a set inside the scope is accepted with every oracle.
    assert CampaignConfig(parameter_sets=(beyond,), samples=4, oracles=("dense",))
    within = ParameterSet("within", -0.5, 0.5, 2.0, 10.0, 0.1, accel_error=3.0)
    assert CampaignConfig(parameter_sets=(within,), samples=4)


def test_ipopt_rescues_the_stall_of_a_single_oracle_run():
    """1 of 4000 stratified Fig. 3 states (seed 0): a one-point interval [10, 10] on the
    boundary of Vc whose inner max stalled at "Solved_To_Acceptable_Level" three times; the
    retry with a smaller initial barrier solves it (ipopt.RETRY_OPTIONS)."""
    result = build_oracle("ipopt", FIG3).solve(-0.4257258753271421, -1.2188037140808021)
    assert result.status == OK, result.status
    assert abs(result.lb - 10.0) <= 1e-5 and abs(result.ub - 10.0) <= 1e-5
