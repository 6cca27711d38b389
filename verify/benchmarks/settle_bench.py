"""Benchmarks of the settling bounds (docs/settling_bounds.md): one call beside the exact call.

The baseline is the exact call on the same state in the same run, so each entry's ratio is
exact / settle: at least 1/1.5 (``cost_vs_exact`` at most 1.5) is the target. Algorithm 3's
model on the benchmark arm of :mod:`core_bench`; the jerk-limited one on the FR3 at 1 kHz of
:mod:`jerk_bench`.
"""

from __future__ import annotations

import numpy as np

from core import AccBoundsCalculator, JerkAccBoundsCalculator

from . import jerk_bench
from .core_bench import DT, N_JOINTS, _arm_limits
from .entries import Entry
from .timing import measure


def _beside_exact(name: str, description: str, baseline: str, settle, exact) -> Entry:
    """Time ``settle()`` and ``exact()`` (one call each, into preallocated arrays)."""
    timing = measure(settle)
    exact_timing = measure(exact)
    return Entry(
        name,
        description,
        timing,
        1,
        "call",
        baseline,
        exact_timing,
        1,
        extra={"cost_vs_exact": timing.median / exact_timing.median},
    )


def settle_single_call(quick: bool = False) -> Entry:
    """One 7-joint state: ``AccBoundsCalculator(..., settle=True)`` against the exact one."""
    limits = _arm_limits(N_JOINTS)
    rng = np.random.default_rng(1)
    q, dq = rng.uniform(-1.0, 1.0, N_JOINTS), rng.uniform(-1.0, 1.0, N_JOINTS)
    settle = AccBoundsCalculator(limits, DT, settle=True)
    exact = AccBoundsCalculator(limits, DT)
    out = (np.empty(N_JOINTS), np.empty(N_JOINTS))
    return _beside_exact(
        "settle_single_call",
        "settling bounds for one 7-joint state (AccBoundsCalculator(settle=True) with out=)",
        "the exact bounds (Algorithm 3), same state, same call",
        lambda: settle(q, dq, out=out),
        lambda: exact(q, dq, out=out),
    )


def jerk_settle_single_call(quick: bool = False) -> Entry:
    """One 7-joint FR3 state at 1 kHz: the jerk-limited settling bounds against the exact ones."""
    limits = jerk_bench.fr3_limits()
    q, dq, ddq = jerk_bench.fr3_state(np.random.default_rng(1))
    settle = JerkAccBoundsCalculator(limits, jerk_bench.DT, settle=True)
    exact = JerkAccBoundsCalculator(limits, jerk_bench.DT)
    out = (np.empty(7), np.empty(7))
    return _beside_exact(
        "jerk_settle_single_call",
        "jerk-limited settling bounds for one 7-joint FR3 state at 1 kHz "
        "(JerkAccBoundsCalculator(settle=True) called with out=)",
        "the exact jerk-limited bounds, same state, same call",
        lambda: settle(q, dq, ddq, out=out),
        lambda: exact(q, dq, ddq, out=out),
    )
