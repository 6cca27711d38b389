"""Benchmarks of the jerk-limited bounds (core.jerk.bounds): one 7-joint call, a large batch,
and one call with the FR3's velocity envelope.

``jerk_single_call`` times one call of :class:`core.JerkAccBoundsCalculator` for a 7-joint
state with FR3's published limits at 1 kHz, beside, in the same run and for the same state,
klimits 1.1.3's ``PosVelJerkLimitation.calculate_valid_acceleration_range`` (the peer that
returns per-joint acceleration ranges for position, velocity, acceleration and jerk limits,
for its own model; its ``soft_velocity_limits`` and ``soft_position_limits`` on, as
:class:`controllers.jerk.providers.KLimits` runs it), the same kernel run by the
interpreter (``NUMBA_DISABLE_JIT=1``, a scalar Python transcription of every formula, in a
subprocess) and Algorithm 3. The interpreted kernel must return the compiled one's bounds
before anything is timed. ``jerk_batch`` times 1e6 joint-states against Algorithm 3 on the
same states. ``envelope_single_call`` times the calculator for
:func:`controllers.franka_limits.fr3_limits` (with libfranka's velocity envelope,
docs/velocity_envelope.md) against the same calculator for those limits without the envelope,
on the same state, and, as an extra, on a state near the envelope.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

from core import AccBoundsCalculator, JerkAccBoundsCalculator, JointLimits

from .entries import Entry
from .timing import Timing, measure

DT = 1e-3

#: FR3 (Franka Research 3) joint limits: positions [rad], velocities [rad/s], 10 rad/s^2 and
#: 5000 rad/s^3 on every joint.
FR3_Q_MIN = [-2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159]
FR3_Q_MAX = [2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159]
FR3_DQ_MAX = [2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26]
FR3_DDQ_MAX, FR3_DDDQ_MAX = 10.0, 5000.0


def fr3_limits() -> JointLimits:
    return JointLimits(FR3_Q_MIN, FR3_Q_MAX, FR3_DQ_MAX, FR3_DDQ_MAX, dddq_max=FR3_DDDQ_MAX)


def fr3_state(rng: np.random.Generator, size: tuple[int, ...] = ()) -> tuple[np.ndarray, ...]:
    """States inside the limits, as a controller sees them at almost every step."""
    lo, hi = np.array(FR3_Q_MIN), np.array(FR3_Q_MAX)
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, (*size, 7))
    dq = np.array(FR3_DQ_MAX) * rng.uniform(-0.5, 0.5, (*size, 7))
    ddq = FR3_DDQ_MAX * rng.uniform(-0.5, 0.5, (*size, 7))
    return q, dq, ddq


#: The interpreted kernel: same state, bounds and seconds per call as JSON on stdout.
_INTERPRETED = """
import json, sys, timeit
import numpy as np
from verify.benchmarks.jerk_bench import DT, fr3_limits
from core import JerkAccBoundsCalculator
q, dq, ddq = (np.array(x) for x in json.loads(sys.argv[1]))
calculator = JerkAccBoundsCalculator(fr3_limits(), DT)
lb, ub = calculator(q, dq, ddq)
number = int(sys.argv[2])
samples = timeit.repeat(lambda: calculator(q, dq, ddq), number=number, repeat=5)
print(json.dumps({"lb": lb.tolist(), "ub": ub.tolist(), "samples": [s / number for s in samples]}))
"""


def interpreted_kernel(q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, number: int) -> dict:
    """Run :data:`_INTERPRETED` in a new process with numba's compilation disabled."""
    env = os.environ | {"NUMBA_DISABLE_JIT": "1"}
    state = json.dumps([q.tolist(), dq.tolist(), ddq.tolist()])
    result = subprocess.run(
        [sys.executable, "-c", _INTERPRETED, state, str(number)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(result.stdout)


def klimits_call(limits: JointLimits):
    """klimits 1.1.3 as :class:`controllers.jerk.providers.KLimits` runs it (its own example's
    settings, soft position and velocity limits on), for the same limits and time step."""
    from controllers.jerk.providers import klimits_limitation

    limitation = klimits_limitation(limits, DT)

    def call(q, dq, ddq):
        return limitation.calculate_valid_acceleration_range(q, dq, ddq, time_step_counter=0)

    return call


def jerk_single_call(quick: bool = False) -> Entry:
    """One 7-joint FR3 state at 1 kHz, beside klimits' call for the same state."""
    limits = fr3_limits()
    q, dq, ddq = fr3_state(np.random.default_rng(1))
    calculator = JerkAccBoundsCalculator(limits, DT)
    lb, ub = calculator(q, dq, ddq)
    interpreted = interpreted_kernel(q, dq, ddq, 20 if quick else 200)
    if not (
        np.allclose(interpreted["lb"], lb, rtol=0, atol=1e-12)
        and np.allclose(interpreted["ub"], ub, rtol=0, atol=1e-12)
    ):
        raise AssertionError("the interpreted kernel differs from the compiled one")
    klimits = klimits_call(limits)
    ranges, _ = klimits(q, dq, ddq)
    if np.shape(ranges) != (7, 2):
        raise AssertionError(f"klimits returned ranges of shape {np.shape(ranges)}")
    out = (np.empty(7), np.empty(7))
    timing = measure(lambda: calculator(q, dq, ddq, out=out))
    klimits_timing = measure(lambda: klimits(q, dq, ddq))
    nominal = AccBoundsCalculator(limits.without_jerk_limits(), DT)
    nominal_timing = measure(lambda: nominal(q, dq, out=out))
    python = Timing.from_samples(interpreted["samples"])
    return Entry(
        "jerk_single_call",
        "jerk-limited bounds for one 7-joint FR3 state at 1 kHz "
        "(JerkAccBoundsCalculator called with out=, compiled kernel)",
        timing,
        1,
        "call",
        "klimits 1.1.3 calculate_valid_acceleration_range (soft position and velocity limits "
        "on), same state and limits",
        klimits_timing,
        1,
        extra={
            "scalar_python": {
                "median": python.median,
                "ratio": python.median / timing.median,
            },
            "algorithm_3": {
                "median": nominal_timing.median,
                "cost_vs_algorithm_3": timing.median / nominal_timing.median,
            },
        },
    )


def jerk_batch(quick: bool = False) -> Entry:
    """Joint-states per second on 1e6 FR3 joint-states, against Algorithm 3 on the same states."""
    n_states = 20_000 if quick else 1_000_000 // 7
    limits = fr3_limits()
    q, dq, ddq = fr3_state(np.random.default_rng(2), (n_states,))
    calculator = JerkAccBoundsCalculator(limits, DT)
    nominal = AccBoundsCalculator(limits.without_jerk_limits(), DT)
    timing = measure(lambda: calculator(q, dq, ddq), repeats=5)
    nominal_timing = measure(lambda: nominal(q, dq), repeats=5)
    return Entry(
        "jerk_batch",
        f"jerk-limited bounds on {n_states} states x 7 joints (JerkAccBoundsCalculator, "
        "compiled kernel, one thread)",
        timing,
        q.size,
        "joint-state",
        "Algorithm 3 on the same states (AccBoundsCalculator, all cores above its threshold)",
        nominal_timing,
        q.size,
    )


def near_envelope_state(limits: JointLimits) -> tuple[np.ndarray, ...]:
    """Each joint 0.1 rad from its upper limit, 0.01 rad/s inside the envelope, the previous
    command 0: the envelope's bound is searched on every joint's upper side."""
    envelope = limits.velocity_envelope
    assert envelope is not None
    q = limits.q_max - 0.1
    return q, envelope.upper(q) - 0.01, np.zeros(limits.n_joints)


def envelope_single_call(quick: bool = False) -> Entry:
    """One 7-joint FR3 state at 1 kHz with the velocity envelope, against the same limits
    without it."""
    from controllers.franka_limits import fr3_limits as fr3_envelope_limits

    limits = fr3_envelope_limits()
    q, dq, ddq = fr3_state(np.random.default_rng(1))
    calculator = JerkAccBoundsCalculator(limits, DT)
    constant = JerkAccBoundsCalculator(limits.with_velocity_envelope(None), DT)
    out = (np.empty(7), np.empty(7))
    timing = measure(lambda: calculator(q, dq, ddq, out=out))
    constant_timing = measure(lambda: constant(q, dq, ddq, out=out))
    near = near_envelope_state(limits)
    near_timing = measure(lambda: calculator(*near, out=out))
    near_constant = measure(lambda: constant(*near, out=out))
    return Entry(
        "envelope_single_call",
        "jerk-limited bounds with the FR3's velocity envelope for one 7-joint state at 1 kHz "
        "(JerkAccBoundsCalculator for controllers.franka_limits.fr3_limits(), out=)",
        timing,
        1,
        "call",
        "the same calculator for those limits without the envelope, same state",
        constant_timing,
        1,
        extra={
            "cost_vs_constant": timing.median / constant_timing.median,
            "near_envelope": {
                "median": near_timing.median,
                "constant_median": near_constant.median,
                "cost_vs_constant": near_timing.median / near_constant.median,
            },
        },
    )
