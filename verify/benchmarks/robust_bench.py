"""Benchmark of the robust bounds: one 7-joint call against Algorithm 3 timed in the same run.

Before timing, the robust calculator is checked against the nominal one: with all errors
zero it must return Algorithm 3's bounds bit for bit, and with errors an interval inside
the nominal one.
"""

from __future__ import annotations

import numpy as np

from core import AccBoundsCalculator, ErrorBounds, JointLimits, RobustAccBoundsCalculator

from .core_bench import DT, N_JOINTS, _arm_limits
from .entries import Entry
from .timing import measure

#: Non-zero on every joint, so that the corner shift and the reduced braking are computed.
ERRORS = ErrorBounds(ddq=1.0, q=1e-3, dq=1e-2)


def check_against_nominal(limits: JointLimits, q: np.ndarray, dq: np.ndarray) -> None:
    """Raise unless the robust bounds reduce to Algorithm 3 and shrink with the errors."""
    nominal_lb, nominal_ub = AccBoundsCalculator(limits, DT)(q, dq)
    zero_lb, zero_ub = RobustAccBoundsCalculator(limits, DT, ErrorBounds())(q, dq)
    if not (np.array_equal(zero_lb, nominal_lb) and np.array_equal(zero_ub, nominal_ub)):
        raise AssertionError("robust bounds with zero errors differ from Algorithm 3")
    lb, ub = RobustAccBoundsCalculator(limits, DT, ERRORS)(q, dq)
    if not (np.all(nominal_lb <= lb) and np.all(ub <= nominal_ub)):
        raise AssertionError("robust bounds are not inside Algorithm 3's")


def robust_single_call(quick: bool = False) -> Entry:
    """One 7-joint state, the controller's case (the state of ``core_single_call``), allocating
    and into preallocated arrays (``out_arrays``)."""
    limits = _arm_limits(N_JOINTS)
    rng = np.random.default_rng(1)
    q, dq = rng.uniform(-1.0, 1.0, N_JOINTS), rng.uniform(-1.0, 1.0, N_JOINTS)
    check_against_nominal(limits, q, dq)
    robust = RobustAccBoundsCalculator(limits, DT, ERRORS)
    nominal = AccBoundsCalculator(limits, DT)
    out = (np.empty(N_JOINTS), np.empty(N_JOINTS))
    timing = measure(lambda: robust(q, dq))
    out_timing = measure(lambda: robust(q, dq, out=out))
    nominal_timing = measure(lambda: nominal(q, dq))
    return Entry(
        "robust_single_call",
        "robust bounds for one 7-joint state (RobustAccBoundsCalculator.__call__)",
        timing,
        1,
        "call",
        "Algorithm 3 for the same state (AccBoundsCalculator.__call__)",
        nominal_timing,
        1,
        extra={
            "cost_vs_nominal": timing.median / nominal_timing.median,
            "out_arrays": {
                "median": out_timing.median,
                "speedup_over_allocating": timing.median / out_timing.median,
            },
        },
    )
