"""Benchmark of the velocity-commanded bounds (core.velocity): one 7-joint call.

``velocity_single_call`` times one call of :class:`core.VelocityBoundsCalculator` for a
7-joint Panda state at 1 kHz (Franka's position, velocity and acceleration limits) beside,
in the same run and for the same state, what a pink user calls for the same three limits:
pink 4.4.0's ``ConfigurationLimit``, ``VelocityLimit`` and ``AccelerationLimit``, each one's
``compute_qp_inequalities`` (the rows pink stacks into its QP). Both are set up once,
outside the timed call, as a control loop does.
"""

from __future__ import annotations

import numpy as np

from controllers.franka_limits import PANDA
from controllers.panda import panda_arm, panda_limits
from core import VelocityBoundsCalculator

from .entries import Entry
from .timing import measure

DT = 1e-3


def panda_velocity_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A state inside the limits, as a velocity-commanded loop sees it at almost every step:
    the position and the last velocity command."""
    lo, hi = np.array(PANDA.q_min), np.array(PANDA.q_max)
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, 7)
    return q, np.array(PANDA.dq_max) * rng.uniform(-0.5, 0.5, 7)


def pink_limits_call(q: np.ndarray, v_prev: np.ndarray):
    """pink's three limits for the Panda at ``q`` after the command ``v_prev``, called as
    pink's ``build_ik`` calls them."""
    from controllers.peers import import_peer

    pink = import_peer("pink")
    model = panda_arm()
    configuration = pink.Configuration(model, model.createData(), q)
    acceleration = pink.limits.AccelerationLimit(model, np.asarray(PANDA.ddq_max, dtype=float))
    acceleration.set_last_integration(v_prev, DT)
    limits = (pink.limits.ConfigurationLimit(model), pink.limits.VelocityLimit(model), acceleration)

    def call():
        return [limit.compute_qp_inequalities(configuration, DT) for limit in limits]

    return call


def velocity_single_call(quick: bool = False) -> Entry:
    """One 7-joint Panda state at 1 kHz, beside pink's three limits for the same state."""
    q, v_prev = panda_velocity_state(np.random.default_rng(3))
    calculator = VelocityBoundsCalculator(panda_limits().without_jerk_limits(), DT)
    out = (np.empty(7), np.empty(7))
    calculator(q, v_prev, out=out)
    if not np.all(out[0] <= out[1]):
        raise AssertionError("the benchmark state is outside the velocity model's viable set")
    pink = pink_limits_call(q, v_prev)
    rows = sum(g.shape[0] for g, _ in pink())
    timing = measure(lambda: calculator(q, v_prev, out=out))
    pink_timing = measure(pink)
    return Entry(
        "velocity_single_call",
        "velocity-commanded bounds for one 7-joint Panda state at 1 kHz "
        "(VelocityBoundsCalculator called with out=, compiled kernel)",
        timing,
        1,
        "call",
        f"pink 4.4.0 ConfigurationLimit + VelocityLimit + AccelerationLimit "
        f"compute_qp_inequalities, same state and limits ({rows} rows)",
        pink_timing,
        1,
    )
