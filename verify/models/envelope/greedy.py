"""The envelope model's dense oracle: the reference of
:mod:`verify.models.jerk_limited.envelope_greedy` (greedy braking simulated over the whole
stop, libfranka's formula written out) at one state, by multisection on ``a_0``.

Each side's bound is the largest command of the window whose greedy braking keeps that
side's constraints (:func:`verify.models.jerk_limited.envelope_greedy.upper_side_holds`,
monotone in ``a_0``: ``docs/velocity_envelope.md`` §1), bracketed by :data:`GRID` candidates
a round until the bracket is below :data:`BRACKET` of the window. Like the jerk greedy
oracle it is exact for each side and for the two-sided problem where the other side's
recovery fits (an outer estimate elsewhere); the state is unsaveable where the two sides
leave no command. Also the kernel's boundary velocity (:func:`boundary_velocity`), for the
sampler and the viability margin.
"""

from __future__ import annotations

import math
import time
from functools import partial
from typing import ClassVar

import numpy as np

from verify.models.envelope.keys import envelope
from verify.models.jerk_limited.envelope_greedy import (
    EnvelopeJoint,
    greedy_envelope_interval,
    horizon_steps,
    upper_side_holds,
)
from verify.models.jerk_limited.horizon import JERK_STATE_NAMES
from verify.models.jerk_limited.keys import jerk_step
from verify.oracles.base import INFEASIBLE, OK, Oracle, OracleResult, Tolerance
from verify.oracles.horizon_problem import in_feasible_set
from verify.sets.definition import ParameterSet

#: Candidates of ``a_0`` per multisection round.
GRID = 33
#: Multisection stops when the bracket is this fraction of ``ddq_max``.
BRACKET = 1e-12
#: The tolerance of the oracle, a fraction of the acceleration range ``2 ddq_max``: the
#: simulation runs in absolute positions (no near-limit frame), whose rounding over a stop of
#: a few hundred steps moves the bound by up to ``2 * 3 n eps |q| / dt^2`` (2e-7 rad/s^2 at
#: ``|q|`` = 3 rad, 1 kHz), and the multisection bracket adds 1e-11.
TOLERANCE = 1e-6


def envelope_joint(params: ParameterSet, n: int = 1) -> EnvelopeJoint:
    """The set's joint, its limits and envelope repeated ``n`` times."""
    env = envelope(params)
    full = lambda x: np.full(n, float(np.asarray(x).reshape(-1)[0]))  # noqa: E731
    return EnvelopeJoint(
        full(params.q_min),
        full(params.q_max),
        full(params.dq_max),
        full(params.ddq_max),
        full(-params.ddq_max),
        full(params.options["jerk_max"]),
        full(env.v_max),
        full(env.offset),
        full(env.decel),
        full(env.q_upper),
        full(env.q_lower),
        full(env.margin),
    )


def supremum(holds, lo: np.ndarray, hi: np.ndarray, width: float) -> np.ndarray:
    """The largest ``x`` in ``[lo, hi]`` (per item) with ``holds(x)`` for a monotone (down-set)
    predicate, by multisection of :data:`GRID` points to a bracket ``width``; ``lo`` where
    it holds nowhere (callers check ``holds(lo)``)."""
    a, b = lo.astype(float), hi.astype(float)
    grid = np.linspace(0.0, 1.0, GRID)
    while np.any(b - a > width):
        x = a[:, None] + (b - a)[:, None] * grid[1:]
        ok = holds(x)
        k = ok.sum(axis=1)  # down-set: the first k candidates hold
        a, b = (
            np.where(k > 0, x[np.arange(a.size), np.maximum(k - 1, 0)], a),
            np.where(k < GRID - 1, x[np.arange(a.size), np.minimum(k, GRID - 2)], b),
        )
    return a


def _widened(joint: EnvelopeJoint) -> EnvelopeJoint:
    """``joint`` with each item repeated for the ``GRID - 1`` candidates of a round."""
    return EnvelopeJoint(*(_columns(getattr(joint, f)) for f in joint.__dataclass_fields__))


def _columns(x: np.ndarray) -> np.ndarray:
    """``x`` (per item) repeated for the ``GRID - 1`` candidates of a round, flat."""
    return np.broadcast_to(x[:, None], (x.size, GRID - 1)).ravel()


def _side_bound(q, dq, lo, hi, joint: EnvelopeJoint, dt: float, width: float) -> np.ndarray:
    """The largest ``a_0`` in ``[lo, hi]`` whose greedy braking keeps the upper side
    (``-inf``: none, ``hi``: all), by :func:`supremum` to a bracket ``width``."""
    steps = horizon_steps(joint, dq, dt)
    wide = _widened(joint)

    def holds(a0):
        ok = upper_side_holds(_columns(q), _columns(dq), a0.ravel(), wide, dt, steps)
        return ok.reshape(a0.shape)

    all_ok = upper_side_holds(q, dq, hi, joint, dt, steps)
    none_ok = ~upper_side_holds(q, dq, lo, joint, dt, steps)
    found = supremum(holds, lo, hi, width)
    return np.where(all_ok, hi, np.where(none_ok, -np.inf, found))


def greedy_bounds(q, dq, a_prev, params: ParameterSet):
    """``(L, U, saveable)`` at 1-D arrays of states:
    :func:`~verify.models.jerk_limited.envelope_greedy.greedy_envelope_interval` with each
    side found by multisection (:func:`_side_bound`, bracket :data:`BRACKET` of ``ddq_max``)."""
    q, dq, a_prev = (np.asarray(x, dtype=float) for x in (q, dq, a_prev))
    side = partial(_side_bound, width=BRACKET * params.ddq_max)
    return greedy_envelope_interval(q, dq, a_prev, envelope_joint(params, q.size), params.dt, side)


def boundary_velocity(params: ParameterSet, q, a) -> np.ndarray:
    """``dq*``: the largest ``dq`` in ``[-dq_max, dq_max]`` whose upper side (envelope
    included) holds at the lowest command after ``a`` (``-inf`` if none)."""
    q, a = np.asarray(q, dtype=float), np.asarray(a, dtype=float)
    if not q.size:
        return np.empty(0)
    joint, dt = envelope_joint(params, q.size), params.dt
    lowest = np.maximum(a - jerk_step(params), -params.ddq_max)
    top = np.full(q.size, params.dq_max)
    steps = horizon_steps(joint, top, dt)
    wide = _widened(joint)

    def holds(v):
        ok = upper_side_holds(_columns(q), v.ravel(), _columns(lowest), wide, dt, steps)
        return ok.reshape(v.shape)

    found = supremum(holds, -top, top, 1e-12 * params.dq_max)
    none = ~upper_side_holds(q, -top, lowest, joint, dt, steps)
    every = upper_side_holds(q, top, lowest, joint, dt, steps)
    return np.where(every, top, np.where(none, -np.inf, found))


class EnvelopeGreedyOracle(Oracle):
    """The greedy reference with the envelope at one state (module docstring)."""

    name = "envelope_greedy"
    state_names: ClassVar[tuple[str, ...]] = JERK_STATE_NAMES

    def tolerance(self) -> Tolerance:
        value = TOLERANCE * 2.0 * self.params.ddq_max
        return Tolerance(
            value,
            "greedy braking with the envelope simulated over the whole stop in absolute "
            "positions: rounding of a few hundred steps at |q| of a few rad, through the "
            "sensitivity 2 / dt^2 of a sample k >= 1, and the multisection bracket "
            f"{BRACKET:g} ddq_max; tolerance {TOLERANCE:g} of the acceleration range "
            f"2 ddq_max = {value:.2g} rad/s^2. Exact for each side; for the two-sided "
            "problem where the other side's recovery fits (docs/velocity_envelope.md §2).",
        )

    def solve(self, *state: float) -> OracleResult:
        start = time.perf_counter()
        q, dq, ddq_prev = self.state_values(state)
        if not in_feasible_set(q, dq, self.params.limits):
            return OracleResult(math.nan, math.nan, status=INFEASIBLE)
        lower, upper, saveable = greedy_bounds([q], [dq], [ddq_prev], self.params)
        if not saveable[0]:
            return OracleResult(math.nan, math.nan, status=INFEASIBLE)
        return OracleResult(
            float(lower[0]), float(upper[0]), status=OK, solve_time=time.perf_counter() - start
        )
