"""Benchmarks of Algorithm 3: large batches, one 7-joint state, and scaling curves."""

from __future__ import annotations

from functools import partial

import numpy as np

from core import AccBoundsCalculator, JointLimits, naive_acc_bounds

from . import scalar_reference
from .entries import Entry
from .timing import measure


def _arm_limits(n_joints: int) -> JointLimits:
    return JointLimits(
        np.full(n_joints, -2.0),
        np.full(n_joints, 2.0),
        np.full(n_joints, 2.0),
        np.full(n_joints, 12.0),
    )


def _states(n_states: int, n_joints: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-2.0, 2.0, (n_states, n_joints)), rng.uniform(
        -2.0, 2.0, (n_states, n_joints)
    )


def _scalar_call(limits: JointLimits, dt: float):
    q_min, q_max = limits.q_min.tolist(), limits.q_max.tolist()
    dq_max, ddq_max = limits.dq_max.tolist(), limits.ddq_max.tolist()

    def call(q, dq):
        return scalar_reference.acc_bounds(q, dq, q_min, q_max, dq_max, ddq_max, dt)

    return call


def core_batch(quick: bool = False) -> Entry:
    """Joint-states per second on a large batch, against eq. (2) and the scalar loop."""
    dt, n_joints = 0.01, 7
    n_states = 20_000 if quick else 1_000_000 // n_joints
    limits = _arm_limits(n_joints)
    q, dq = _states(n_states, n_joints)
    calculator = AccBoundsCalculator(limits, dt)
    timing = measure(lambda: calculator(q, dq), repeats=5)
    naive = measure(lambda: naive_acc_bounds(q, dq, limits, dt), repeats=5)
    scalar = _scalar_call(limits, dt)
    few = 200 if quick else 2000
    q_list, dq_list = q[:few].tolist(), dq[:few].tolist()
    scalar_timing = measure(lambda: [scalar(a, b) for a, b in zip(q_list, dq_list, strict=True)])
    items = q.size
    return Entry(
        "core_batch",
        f"Algorithm 3 on {n_states} states x {n_joints} joints (AccBoundsCalculator)",
        timing,
        items,
        "joint-state",
        "scalar Python transcription of Algorithms 1-3",
        scalar_timing,
        few * n_joints,
        extra={
            "naive_eq2": {
                "median": naive.median,
                "seconds_per_item": naive.median / items,
                "exactness_cost": timing.median / naive.median,
            }
        },
    )


def core_single_call(quick: bool = False) -> Entry:
    """One 7-joint state, the controller's case, against the scalar transcription."""
    dt, n_joints = 0.01, 7
    limits = _arm_limits(n_joints)
    # A state well inside the viability kernel, as a controller sees it at almost every step.
    rng = np.random.default_rng(1)
    q, dq = rng.uniform(-1.0, 1.0, n_joints), rng.uniform(-1.0, 1.0, n_joints)
    calculator = AccBoundsCalculator(limits, dt)
    timing = measure(lambda: calculator(q, dq))
    naive = measure(lambda: naive_acc_bounds(q, dq, limits, dt))
    scalar = _scalar_call(limits, dt)
    q_list, dq_list = q.tolist(), dq.tolist()
    scalar_timing = measure(lambda: scalar(q_list, dq_list))
    return Entry(
        "core_single_call",
        "Algorithm 3 for one 7-joint state (AccBoundsCalculator.__call__)",
        timing,
        1,
        "call",
        "scalar Python transcription of Algorithms 1-3",
        scalar_timing,
        1,
        extra={"naive_eq2": {"median": naive.median}},
    )


def batch_scaling(quick: bool = False) -> dict:
    """Seconds per call against the number of joint-states (7 joints, 1 to 1e7 joint-states)."""
    dt, n_joints = 0.01, 7
    limits = _arm_limits(n_joints)
    calculator = AccBoundsCalculator(limits, dt)
    top = 5 if quick else 7
    sizes = [1] + [10**k for k in range(1, top + 1)]
    curve = []
    for size in sizes:
        n_states = max(1, size // n_joints)
        q, dq = _states(n_states, n_joints)
        if size == 1:
            q, dq = q[:, :1], dq[:, :1]
            calc = AccBoundsCalculator(_arm_limits(1), dt)
        else:
            calc = calculator
        timing = measure(partial(calc, q, dq), repeats=3, min_time=0.02)
        curve.append(
            {"joint_states": q.size, "median": timing.median, "rate": q.size / timing.median}
        )
    return {"n_joints": n_joints, "points": curve}


def joint_scaling(quick: bool = False) -> dict:
    """Seconds per single-state call against the number of joints."""
    dt = 0.01
    counts = [1, 2, 7, 16, 64] if quick else [1, 2, 4, 7, 16, 32, 64, 128]
    curve = []
    for n_joints in counts:
        calculator = AccBoundsCalculator(_arm_limits(n_joints), dt)
        q, dq = _states(1, n_joints, seed=2)
        timing = measure(partial(calculator, q[0], dq[0]), repeats=3, min_time=0.02)
        curve.append({"n_joints": n_joints, "median": timing.median})
    return {"points": curve}
