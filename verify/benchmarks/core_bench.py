"""Benchmarks of Algorithm 3: large batches, one 7-joint state, and scaling curves. Every
baseline is checked to compute the bounds core computes before it is timed."""

from __future__ import annotations

from functools import partial

import numpy as np

from core import AccBoundsCalculator, JointLimits, acc_bounds_with_info, naive_acc_bounds

from . import numpy_transcription, scalar_reference
from .entries import Entry
from .timing import measure

DT, N_JOINTS = 0.01, 7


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


def _numpy_call(limits: JointLimits, dt: float):
    def call(q, dq):
        return numpy_transcription.acc_bounds(
            q, dq, limits.q_min, limits.q_max, limits.dq_max, limits.ddq_max, dt
        )

    return call


def check_same_bounds(name: str, baseline, q, dq, limits: JointLimits, dt: float) -> None:
    """Raise unless ``baseline`` gives core's bounds wherever core's interval is not repaired.

    The transcriptions use the paper's quadratic formula (28), which loses digits near the
    boundary of Vc, hence a tolerance of 1e-9 of the acceleration scale; where core repaired
    an empty interval the paper's algorithm has no answer to compare with.
    """
    info = acc_bounds_with_info(q, dq, limits, dt)
    lb, ub = (np.asarray(bound, dtype=float) for bound in baseline(q, dq))
    keep = ~info.repaired
    tol = 1e-9 * float(np.max(limits.ddq_max))
    for side, got, expected in (("lb", lb, info.lb), ("ub", ub, info.ub)):
        error = float(np.max(np.abs(got[keep] - expected[keep]), initial=0.0))
        if not error <= tol:
            raise AssertionError(f"{name} differs from core on {side} by {error} > {tol}")


def core_batch(quick: bool = False) -> Entry:
    """Joint-states per second on 1e6 joint-states, against a plain numpy transcription."""
    n_states = 20_000 if quick else 1_000_000 // N_JOINTS
    limits = _arm_limits(N_JOINTS)
    q, dq = _states(n_states, N_JOINTS)
    calculator = AccBoundsCalculator(limits, DT)
    transcription = _numpy_call(limits, DT)
    scalar = _scalar_call(limits, DT)
    few = 200 if quick else 2000
    q_list, dq_list = q[:few].tolist(), dq[:few].tolist()

    def scalar_loop():
        return [scalar(a, b) for a, b in zip(q_list, dq_list, strict=True)]

    def scalar_bounds(*_):
        lower, upper = zip(*scalar_loop(), strict=True)
        return np.array(lower), np.array(upper)

    check_same_bounds("numpy transcription", transcription, q, dq, limits, DT)
    check_same_bounds("scalar loop", scalar_bounds, q[:few], dq[:few], limits, DT)
    timing = measure(lambda: calculator(q, dq), repeats=5)
    numpy_timing = measure(lambda: transcription(q, dq), repeats=5)
    naive = measure(lambda: naive_acc_bounds(q, dq, limits, DT), repeats=5)
    scalar_timing = measure(scalar_loop)
    items = q.size
    return Entry(
        "core_batch",
        f"Algorithm 3 on {n_states} states x {N_JOINTS} joints (AccBoundsCalculator, "
        "compiled kernel, all cores)",
        timing,
        items,
        "joint-state",
        "plain numpy transcription of Algorithms 1-3 (one np.where per branch)",
        numpy_timing,
        items,
        extra={
            "scalar_python": {
                "median": scalar_timing.median,
                "seconds_per_item": scalar_timing.median / (few * N_JOINTS),
                "ratio": scalar_timing.median / (few * N_JOINTS) / (timing.median / items),
            },
            "naive_eq2": {
                "median": naive.median,
                "seconds_per_item": naive.median / items,
                "exactness_cost": timing.median / naive.median,
            },
        },
    )


def core_single_call(quick: bool = False) -> Entry:
    """One 7-joint state, the controller's case, against the scalar transcription.

    Timed both ways: allocating the bounds (the entry's figure) and into preallocated
    arrays (``out_arrays``, with its ratio to the transcription and its speed-up over
    allocating, at least 1 when ``out=`` is the cheaper form).
    """
    limits = _arm_limits(N_JOINTS)
    # A state well inside the viability kernel, as a controller sees it at almost every step.
    rng = np.random.default_rng(1)
    q, dq = rng.uniform(-1.0, 1.0, N_JOINTS), rng.uniform(-1.0, 1.0, N_JOINTS)
    calculator = AccBoundsCalculator(limits, DT)
    scalar = _scalar_call(limits, DT)
    q_list, dq_list = q.tolist(), dq.tolist()
    check_same_bounds("scalar transcription", lambda *_: scalar(q_list, dq_list), q, dq, limits, DT)
    out = (np.empty(N_JOINTS), np.empty(N_JOINTS))
    timing = measure(lambda: calculator(q, dq))
    out_timing = measure(lambda: calculator(q, dq, out=out))
    info_timing = measure(lambda: calculator.with_info(q, dq))
    naive = measure(lambda: naive_acc_bounds(q, dq, limits, DT))
    scalar_timing = measure(lambda: scalar(q_list, dq_list))
    return Entry(
        "core_single_call",
        "Algorithm 3 for one 7-joint state (AccBoundsCalculator.__call__, compiled kernel)",
        timing,
        1,
        "call",
        "scalar Python transcription of Algorithms 1-3",
        scalar_timing,
        1,
        extra={
            "out_arrays": {
                "median": out_timing.median,
                "ratio": scalar_timing.median / out_timing.median,
                "speedup_over_allocating": timing.median / out_timing.median,
            },
            "with_info": {"median": info_timing.median},
            "naive_eq2": {"median": naive.median},
        },
    )


def batch_scaling(quick: bool = False) -> dict:
    """Seconds per call against the number of joint-states (7 joints, 1 to 1e7 joint-states)."""
    limits = _arm_limits(N_JOINTS)
    calculator = AccBoundsCalculator(limits, DT)
    top = 5 if quick else 7
    sizes = [1] + [10**k for k in range(1, top + 1)]
    curve = []
    for size in sizes:
        n_states = max(1, size // N_JOINTS)
        q, dq = _states(n_states, N_JOINTS)
        if size == 1:
            q, dq = q[:, :1], dq[:, :1]
            calc = AccBoundsCalculator(_arm_limits(1), DT)
        else:
            calc = calculator
        timing = measure(partial(calc, q, dq), repeats=3, min_time=0.02)
        curve.append(
            {"joint_states": q.size, "median": timing.median, "rate": q.size / timing.median}
        )
    return {"n_joints": N_JOINTS, "points": curve}


def joint_scaling(quick: bool = False) -> dict:
    """Seconds per single-state call against the number of joints."""
    counts = [1, 2, 7, 16, 64] if quick else [1, 2, 4, 7, 16, 32, 64, 128]
    curve = []
    for n_joints in counts:
        calculator = AccBoundsCalculator(_arm_limits(n_joints), DT)
        q, dq = _states(1, n_joints, seed=2)
        timing = measure(partial(calculator, q[0], dq[0]), repeats=3, min_time=0.02)
        curve.append({"n_joints": n_joints, "median": timing.median})
    return {"points": curve}
