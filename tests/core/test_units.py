"""The kernel's power-of-two units (``core/units.py``): bit for bit, not approximately.

The kernel evaluates Algorithms 1-3 in units of the joint's range and of ``dt``, each
rounded down to a power of two. Scaling positions by ``2^k`` and time by ``2^m`` changes
those units by the same powers of two and nothing else, and multiplying by a power of two
is exact. So a problem and its rescaled copy must give the same bits up to that factor:
every bound, each constraint's bound, and where the empty-interval policy applied. With the
range and ``dt`` in ``[0.5, 1)`` the units are 1 and the kernel evaluates the plain
formulas, so every problem gets exactly the bits the plain formulas give on that copy.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from core import (
    EmptyRobustKernelError,
    ErrorBounds,
    JointLimits,
    acc_bounds_with_info,
    robust_acc_bounds,
)

#: Limits are drawn at random, inside or outside the model's condition; what is tested holds
#: in both, so the warning of a calculator built outside it is not asked for here.
pytestmark = pytest.mark.filterwarnings("ignore::core.ConditionWarning")


def log_uniform(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False).map(lambda e: 10.0**e)


def normal(x: float) -> bool:
    """Zero, or far from underflow under any rescaling drawn here (a subnormal position or
    velocity loses bits when scaled: the plain formulas underflow, outside the claim)."""
    return x == 0.0 or abs(x) > 1e-200


@st.composite
def problems(draw):
    """One joint (asymmetric acceleration limits allowed), ``dt``, and a state in and
    around its box."""
    q_min = draw(st.floats(-10.0, 10.0, allow_nan=False))
    span = draw(log_uniform(-3.0, 1.0))
    dq_max, ddq_max = draw(log_uniform(-2.0, 2.0)), draw(log_uniform(-1.0, 4.0))
    ddq_min = -ddq_max * draw(st.sampled_from([1.0, 0.3, 3.0]))
    dt = draw(log_uniform(-5.0, -1.0))
    q = q_min + span * draw(st.floats(-0.2, 1.2, allow_nan=False).filter(normal))
    dq = dq_max * draw(st.floats(-1.5, 1.5, allow_nan=False).filter(normal))
    return np.array([q_min, q_min + span, dq_max, ddq_max, ddq_min]), dt, q, dq


def _limits(values: np.ndarray) -> JointLimits:
    return JointLimits(*values)


def _rescaled(values: np.ndarray, p: float, t: float) -> np.ndarray:
    """The limits in a position unit ``p`` times and a time unit ``t`` times larger."""
    return values * np.array([p, p, p / t, p / t**2, p / t**2])


@given(problems(), st.integers(-40, 40), st.integers(-20, 20))
def test_rescaling_by_powers_of_two_changes_no_bit(problem, k, m):
    values, dt, q, dq = problem
    p, t = 2.0**k, 2.0**m
    acc = p / t**2
    base = acc_bounds_with_info(np.array([q]), np.array([dq]), _limits(values), dt)
    scaled = acc_bounds_with_info(
        np.array([q * p]), np.array([dq * p / t]), _limits(_rescaled(values, p, t)), dt * t
    )
    np.testing.assert_array_equal(scaled.lb, base.lb * acc)
    np.testing.assert_array_equal(scaled.ub, base.ub * acc)
    np.testing.assert_array_equal(scaled.lower, base.lower * acc)
    np.testing.assert_array_equal(scaled.upper, base.upper * acc)
    np.testing.assert_array_equal(scaled.repaired, base.repaired)


@given(
    problems(),
    st.integers(-40, 40),
    st.integers(-20, 20),
    st.tuples(*(st.floats(0.0, 0.3, allow_nan=False),) * 3),
)
def test_the_robust_bounds_rescale_bit_for_bit_too(problem, k, m, fractions):
    """The same with errors ``(E, eq, edq)`` (which scale like an acceleration, a position
    and a velocity); an empty robust kernel is empty at every scale."""
    values, dt, q, dq = problem
    p, t = 2.0**k, 2.0**m
    acc = p / t**2
    span, brake = values[1] - values[0], min(values[3], -values[4])
    natural = np.array([brake, min(brake * dt * dt, 0.1 * span), min(brake * dt, values[2])])
    errors = np.array(fractions) * natural
    scaled_errors = errors * np.array([acc, p, p / t])
    args = ([q * p], [dq * p / t], _limits(_rescaled(values, p, t)), dt * t)
    try:
        base = robust_acc_bounds([q], [dq], _limits(values), dt, ErrorBounds(*errors))
    except EmptyRobustKernelError:
        event("empty robust kernel")
        with pytest.raises(EmptyRobustKernelError):
            robust_acc_bounds(*args, ErrorBounds(*scaled_errors))
        return
    scaled = robust_acc_bounds(*args, ErrorBounds(*scaled_errors))
    np.testing.assert_array_equal(scaled[0], base[0] * acc)
    np.testing.assert_array_equal(scaled[1], base[1] * acc)
