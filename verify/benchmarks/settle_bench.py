"""Benchmarks of the settling bounds (docs/settling_bounds.md): one call beside the exact call.

The baseline is the exact call on the same state in the same run, so the entry's ratio is
exact / settle: at least 1/1.5 (``cost_vs_exact`` at most 1.5) is the target.
"""

from __future__ import annotations

import numpy as np

from core import AccBoundsCalculator

from .core_bench import DT, N_JOINTS, _arm_limits
from .entries import Entry
from .timing import measure


def settle_single_call(quick: bool = False) -> Entry:
    """One 7-joint state: ``AccBoundsCalculator(..., settle=True)`` against the exact one."""
    limits = _arm_limits(N_JOINTS)
    rng = np.random.default_rng(1)
    q, dq = rng.uniform(-1.0, 1.0, N_JOINTS), rng.uniform(-1.0, 1.0, N_JOINTS)
    settle = AccBoundsCalculator(limits, DT, settle=True)
    exact = AccBoundsCalculator(limits, DT)
    out = (np.empty(N_JOINTS), np.empty(N_JOINTS))
    timing = measure(lambda: settle(q, dq, out=out))
    exact_timing = measure(lambda: exact(q, dq, out=out))
    return Entry(
        "settle_single_call",
        "settling bounds for one 7-joint state (AccBoundsCalculator(settle=True) with out=)",
        timing,
        1,
        "call",
        "the exact bounds (Algorithm 3), same state, same call",
        exact_timing,
        1,
        extra={"cost_vs_exact": timing.median / exact_timing.median},
    )
