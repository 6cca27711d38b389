"""The stopping horizon ``N*`` and the robust braking ``ddq_max - E``, against exact arithmetic.

The limits are decimals; the reference is the exact rational count of full-braking steps of
those decimals, so a quotient that rounds an ulp above an integer (0.9 / (3 * 0.01) =
30.000000000000004 in floating point) must still count as that integer.
"""

import math
from fractions import Fraction

import pytest

from verify.models.robust import keys
from verify.models.robust.dense import RobustDenseTimeOracle
from verify.models.robust.horizon import robust_braking, robust_stopping_steps
from verify.models.robust.keys import StateErrors
from verify.sets.definition import ParameterSet, full_braking_steps, stopping_horizon

#: ``(dq_max, b, dt)`` as decimals; the first three quotients are integers in exact arithmetic
#: that floating point puts an ulp above, the others are not integers.
CASES = [
    ("0.9", "3", "0.01"),
    ("1.8", "12", "0.01"),
    ("0.9", "0.3", "0.001"),
    ("2", "9.6", "0.01"),
    ("2", "12", "0.01"),
    ("0.7", "7", "0.01"),
]


def exact_steps(dq_max: str, braking: str, dt: str) -> int:
    """The fewest steps ``n`` with ``n b dt >= dq_max`` for the exact decimals."""
    return math.ceil(Fraction(dq_max) / (Fraction(braking) * Fraction(dt)))


@pytest.mark.parametrize(("dq_max", "braking", "dt"), CASES)
def test_full_braking_steps_count_the_exact_steps(dq_max, braking, dt):
    floats = float(dq_max), float(braking), float(dt)
    assert full_braking_steps(*floats) == exact_steps(dq_max, braking, dt)
    assert stopping_horizon(*floats) == exact_steps(dq_max, braking, dt) + 2


def test_naive_ceiling_would_count_one_step_too_many():
    """The first case is one the tolerance is for (the test above could not fail otherwise)."""
    assert math.ceil(0.9 / (3.0 * 0.01)) == exact_steps("0.9", "3", "0.01") + 1


@pytest.mark.parametrize(("accel_error", "braking"), [("0", "12"), ("0.6", "11.4"), ("11", "1")])
def test_a_robust_set_and_the_robust_oracles_share_one_horizon(accel_error, braking):
    nominal = ParameterSet("fig4", -2.0, 2.0, 2.0, 12.0, 0.01)
    robust = ParameterSet("fig4_E", -2.0, 2.0, 2.0, 12.0, 0.01, accel_error=float(accel_error))
    errors = StateErrors(ddq=float(accel_error))
    expected = exact_steps("2", braking, "0.01") + 2
    assert robust.stopping_steps == robust_stopping_steps(nominal, errors) == expected
    assert keys.braking(robust) == robust_braking(nominal, errors) == pytest.approx(float(braking))


@pytest.mark.parametrize("accel_error", [12.0, 13.0])
def test_no_robust_braking_is_refused_by_the_horizon_and_the_dense_oracle(accel_error):
    nominal = ParameterSet("fig4", -2.0, 2.0, 2.0, 12.0, 0.01)
    errors = StateErrors(ddq=accel_error)
    with pytest.raises(ValueError, match="no robust braking"):
        robust_stopping_steps(nominal, errors)
    with pytest.raises(ValueError, match="no robust braking"):
        RobustDenseTimeOracle(nominal, errors)
