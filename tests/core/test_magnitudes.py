"""Finite bounds at every finite magnitude (core.units): states and limits drawn over the
whole float range, log-uniform, both signs, subnormals and values near the largest float.

Either the bounds are finite with ``ddq_min <= lb <= ub <= ddq_max``, or the limits leave
the documented domain and ``InvalidLimitsError`` names the field. The domain predicate
below is written from the documentation of :mod:`core.units`, not from its code.
"""

import math
import warnings

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

from core import (
    ConditionWarning,
    InvalidLimitsError,
    JointLimits,
    acc_bounds,
    acc_bounds_with_info,
    braking_distance_acc_bounds,
    naive_acc_bounds,
)

TINY = 5e-324  # smallest subnormal
SMALLEST_NORMAL = 2.2250738585072014e-308
LARGEST = 1.7976931348623157e308
SPECIAL = [TINY, 2 * TINY, SMALLEST_NORMAL, 1e-300, 1e-160, 1e-154, 1.0, 1e154, 1e300, LARGEST]


def magnitudes():
    """Positive finite floats: log-uniform over the whole range, and the special values."""
    log_uniform = st.floats(-323.3, 308.25).map(lambda e: 10.0**e).filter(lambda x: x > 0.0)
    return st.one_of(log_uniform, st.sampled_from(SPECIAL), st.floats(TINY, LARGEST))


def signed():
    return st.one_of(
        st.just(0.0), st.tuples(magnitudes(), st.booleans()).map(lambda m: m[0] if m[1] else -m[0])
    )


def in_documented_domain(q_min, q_max, dq_max, ddq_max, ddq_min, dt) -> bool:
    """The domain of core.units, from its docstring."""
    span = q_max - q_min
    if not math.isfinite(span):
        return False
    p, t = math.frexp(span)[1], math.frexp(dt)[1]
    if max(abs(p), abs(t - p), abs(p - 2 * t)) > 1020:
        return False
    acc_unit = math.ldexp(1.0, p - 2 * t)
    vel_unit = math.ldexp(1.0, p - t)
    accelerations = [ddq_max / acc_unit, -ddq_min / acc_unit]
    if not all(2.0**-500 <= a <= 2.0**500 for a in accelerations):
        return False
    return 2.0**-1000 <= dq_max / vel_unit <= 2.0**500


@st.composite
def problems(draw):
    q_min = draw(signed())
    # q_max = q_min + span, at least the next float, at most the largest.
    q_max = min(max(q_min + draw(magnitudes()), math.nextafter(q_min, math.inf)), LARGEST)
    q_min = min(q_min, math.nextafter(q_max, -math.inf))
    dq_max, ddq_max, brake, dt = (draw(magnitudes()) for _ in range(4))
    q, dq = draw(signed()), draw(signed())
    return (q_min, q_max, dq_max, ddq_max, -brake, dt), q, dq


@st.composite
def problems_inside_the_domain(draw):
    """Limits of every magnitude, built inside the domain; any state."""
    q_min = draw(signed())
    span = draw(st.floats(-300.0, 300.0).map(lambda e: 10.0**e))
    q_max = min(max(q_min + span, math.nextafter(q_min, math.inf)), LARGEST)
    q_min = min(q_min, math.nextafter(q_max, -math.inf))
    p = math.frexp(q_max - q_min)[1]
    # t with |t - p| <= 1020 and |p - 2 t| <= 1020, and dt a normal float.
    t_lo = max((p - 1020 + 1) // 2, p - 1020, -1021)
    t = draw(st.integers(t_lo, min((p + 1020) // 2, p + 1020, 1023)))
    dt = math.ldexp(draw(st.floats(0.5, 1.0, exclude_max=True)), t)

    def scaled(exponent, lo, hi):
        """mantissa 2^(exponent + k), k in [lo, hi], a normal float."""
        lo, hi = max(lo, -1021 - exponent), min(hi, 1023 - exponent)
        assume(lo <= hi)
        mantissa = draw(st.floats(0.5, 1.0, exclude_max=True))
        return math.ldexp(mantissa, exponent + draw(st.integers(lo, hi)))

    ddq_max = scaled(p - 2 * t, -498, 499)
    ddq_min = -scaled(p - 2 * t, -498, 499)
    dq_max = scaled(p - t, -998, 499)
    return (q_min, q_max, dq_max, ddq_max, ddq_min, dt), draw(signed()), draw(signed())


def check_finite_bounds(limits: JointLimits, q, dq, dt):
    lb, ub = acc_bounds(q, dq, limits, dt)
    assert np.isfinite(lb).all() and np.isfinite(ub).all(), (lb, ub)
    assert np.all(limits.ddq_min <= lb) and np.all(lb <= ub) and np.all(ub <= limits.ddq_max)
    info = acc_bounds_with_info(q, dq, limits, dt)
    assert not np.isnan(info.lower).any() and not np.isnan(info.upper).any()
    np.testing.assert_array_equal(info.lb, lb)
    for heuristic in (naive_acc_bounds, braking_distance_acc_bounds):
        assert not any(np.isnan(bound).any() for bound in heuristic(q, dq, limits, dt))


@settings(max_examples=400)
@given(problems())
def test_finite_bounds_or_a_domain_error_naming_the_field(problem):
    fields, q, dq = problem
    limits = JointLimits(*fields[:5])
    dt = fields[5]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning either
        warnings.simplefilter("ignore", ConditionWarning)  # limits of every magnitude
        if in_documented_domain(*fields):
            event("inside the domain")
            check_finite_bounds(limits, q, dq, dt)
        else:
            event("outside the domain")
            with pytest.raises(
                InvalidLimitsError, match=r"q_max - q_min|dt=|ddq_m|dq_max"
            ) as caught:
                acc_bounds(q, dq, limits, dt)
            field, joint = caught.value.field, caught.value.joint
            assert field in ("q_max", "dq_max", "ddq_max", "ddq_min") and field in str(caught.value)
            assert caught.value.value == getattr(limits, field)[joint]


@settings(max_examples=400)
@given(problems_inside_the_domain())
def test_limits_of_every_magnitude_inside_the_domain_give_finite_bounds(problem):
    fields, q, dq = problem
    assert in_documented_domain(*fields), fields
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", ConditionWarning)  # limits of every magnitude
        check_finite_bounds(JointLimits(*fields[:5]), q, dq, fields[5])


@given(
    st.sampled_from([(-0.5, 0.5, 2.0, 10.0, -10.0, 0.1), (-2.0, 2.0, 2.0, 12.0, -12.0, 0.01)]),
    signed(),
    signed(),
)
def test_any_state_of_ordinary_limits_gets_finite_bounds(fields, q, dq):
    check_finite_bounds(JointLimits(*fields[:5]), q, dq, fields[5])


# The cases that gave NaN, raised ZeroDivisionError or returned [0, 0] before core.units.

FIG4 = JointLimits(-2.0, 2.0, 2.0, 12.0)


@pytest.mark.parametrize(
    ("q", "dq", "expected"),
    [
        # Far beyond q_max at rest: full braking away from it, as just beyond it.
        (1e307, 0.0, (-12.0, -12.0)),
        (-1e307, 0.0, (12.0, 12.0)),
        # Far below q_min and moving up faster than any limit: both limits are violated;
        # the policy's point (clip(lb) + clip(ub)) / 2 = (12 - 12) / 2.
        (-1.7e308, 1e308, (0.0, 0.0)),
        (0.0, LARGEST, (-12.0, -12.0)),
    ],
)
def test_extreme_states(q, dq, expected):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lb, ub = acc_bounds(q, dq, FIG4, 0.01)
    assert (lb[0], ub[0]) == expected


def test_at_the_limit_moving_out_at_the_smallest_float():
    """At rest on the limit up to rounding (docs/settling_bounds.md, Section 5): every braking
    down to one that stops the (subnormal) velocity, not a repair."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lb, ub = acc_bounds(2.0, TINY, FIG4, 0.01)
    assert lb[0] == -12.0 and -1e-300 < ub[0] < 0.0


def test_limits_at_1e154():
    limits = JointLimits(-1e154, 1e154, 1e154, 1e154)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # At rest at q_max: a <= 0 (position), full braking allowed; in the middle at rest
        # the acceleration limits (dq_max dt = 1e152 is far from the velocity limit).
        assert [b[0] for b in acc_bounds(1e154, 0.0, limits, 0.01)] == [-1e154, 0.0]
        assert [b[0] for b in acc_bounds(0.0, 0.0, limits, 0.01)] == [-1e154, 1e154]
        check_finite_bounds(
            limits, np.array([-1e154, 5e153, 1e300]), np.array([1e154, 0, -1e308]), 0.01
        )


@pytest.mark.parametrize("dt", [1e-154, 1e-158, 1e-161, 1e-162, 1e-200, TINY])
def test_tiny_time_steps_leave_the_domain_naming_dt(dt):
    with pytest.raises(InvalidLimitsError, match="dt=") as caught:
        acc_bounds(2.0, 0.0, FIG4, dt)
    field, joint = caught.value.field, caught.value.joint
    assert caught.value.value == getattr(FIG4, field)[joint]


@pytest.mark.parametrize("ddq_max", [1e157, 1e200, LARGEST])
def test_huge_acceleration_limits_leave_the_domain_naming_ddq_max(ddq_max):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidLimitsError, match="ddq_max") as caught:
            acc_bounds(0.0, 0.0, JointLimits(-2.0, 2.0, 2.0, ddq_max), 0.01)
    # -ddq_max is the default ddq_min: checked after ddq_max, which is reported.
    assert (caught.value.field, caught.value.joint, caught.value.value) == ("ddq_max", 0, ddq_max)


def test_span_that_overflows_leaves_the_domain():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidLimitsError, match="q_max - q_min overflows") as caught:
            acc_bounds(0.0, 0.0, JointLimits(-1e308, 1e308, 1.0, 1.0), 0.01)
    assert (caught.value.field, caught.value.joint, caught.value.value) == ("q_max", 0, 1e308)


@pytest.mark.filterwarnings("ignore::core.ConditionWarning")  # outside (11) on purpose
def test_largest_accelerations_inside_the_domain():
    # ddq_max T^2 / P = 1e150 2^-12 / 2^3 = 3e145 < 2^500: inside the domain.
    limits = JointLimits(-2.0, 2.0, 2.0, 1e150)
    lb, ub = acc_bounds(0.0, 0.0, limits, 0.01)
    assert (lb[0], ub[0]) == (-200.0, 200.0)  # the velocity limit binds: 2 / 0.01
