"""Benchmark of the robust bounds: one 7-joint call against Algorithm 3 timed in the same run."""

from __future__ import annotations

import numpy as np

from core import AccBoundsCalculator, ErrorBounds, JointLimits, RobustAccBoundsCalculator

from .entries import Entry
from .timing import measure


def robust_single_call(quick: bool = False) -> Entry:
    """One 7-joint state, the controller's case: robust bounds against the nominal call.

    The errors are non-zero on every joint, so that the robust corner shift and the reduced
    braking are computed; the state and limits are those of ``core_single_call``.
    """
    dt, n_joints = 0.01, 7
    limits = JointLimits(
        np.full(n_joints, -2.0),
        np.full(n_joints, 2.0),
        np.full(n_joints, 2.0),
        np.full(n_joints, 12.0),
    )
    errors = ErrorBounds(*(np.full(n_joints, e) for e in (1.0, 1e-3, 1e-2)))
    rng = np.random.default_rng(1)
    q, dq = rng.uniform(-1.0, 1.0, n_joints), rng.uniform(-1.0, 1.0, n_joints)
    robust = RobustAccBoundsCalculator(limits, dt, errors)
    nominal = AccBoundsCalculator(limits, dt)
    timing = measure(lambda: robust(q, dq))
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
        extra={"cost_vs_nominal": timing.median / nominal_timing.median},
    )
