"""Exact certificates of an endpoint of the jerk-limited (or nominal) interval, in rationals.

The model of ``docs/jerk_oracles.md``: the command ``a_k`` is held over step ``k`` (positions
(5) in continuous time, velocities at the samples), ``|a_k| <= ddq_max``,
``|a_k - a_{k-1}| <= J dt`` with ``a_{-1} = ddq_prev``. Every number below is the exact
rational value of a float (the limits, ``dt``, the jerk step ``J dt`` as
:func:`~verify.models.jerk_limited.keys.jerk_step`, the state, the commands) in
:class:`fractions.Fraction`, so a check is a proof, not a measurement with a tolerance:

* :func:`beyond_upper_end`: ``a_0`` is inadmissible. It is outside the jerk window or the
  acceleration limits, or greedy braking from it, ``a_k = max(a_{k-1} - J dt, -ddq_max)``,
  crosses ``q_max`` (inside a step: its apex) or ``dq_max``. Greedy braking is step by step
  the lowest continuation of ``a_0`` (:mod:`verify.models.jerk_limited.greedy`), and its peaks rise
  with ``a_0``: no command at or above ``a_0`` has a feasible continuation.
* :func:`admissible`: ``a_0`` is admissible, shown by one continuation written out and checked
  against every limit: greedy braking toward one limit until the velocity has turned, the
  command ramped back to 0 by ``J dt`` per step, then a triangular pulse ``s, 2 s, .., k s,
  .., s`` (``s <= J dt``, ``k s <= ddq_max``) that cancels the velocity exactly, and rest with
  the command 0 for ever (admissible: the last command is within ``J dt`` of 0). Both
  directions of braking are tried (at a one-point interval only the one away from the
  nearer limit works).

The lower side is the mirror image (``q -> -q``, the limits swapped, ``dq, a -> -dq, -a``).
A set without a jerk limit is problem (4) itself, the same model with a jerk step of the whole
acceleration range ``2 ddq_max``, which no pair of admissible commands exceeds: greedy braking
is then full braking from the second step on, Algorithm 3's lowest continuation.
These prove facts of the infinite problem itself, not of a truncated program: a bracket of
the true endpoint that no solver tolerance enters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from verify.models.jerk_limited.greedy import braking_steps
from verify.models.jerk_limited.keys import has_jerk, jerk_step
from verify.sets.definition import ParameterSet

#: Steps a continuation may take, in units of
#: :func:`~verify.models.jerk_limited.greedy.braking_steps`.
MAX_BRAKING_RUNS = 4


@dataclass(frozen=True)
class ExactJoint:
    """One jerk-limited joint in exact rationals, possibly mirrored (``q -> -q``)."""

    q_min: Fraction
    q_max: Fraction
    dq_max: Fraction
    ddq_max: Fraction
    step: Fraction  # J dt
    dt: Fraction
    max_steps: int

    @classmethod
    def of(cls, params: ParameterSet, mirrored: bool = False) -> ExactJoint:
        """The joint of ``params`` (a jerk set, or a nominal one: module docstring)."""
        q_min, q_max = Fraction(params.q_min), Fraction(params.q_max)
        step = Fraction(jerk_step(params)) if has_jerk(params) else 2 * Fraction(params.ddq_max)
        if mirrored:
            q_min, q_max = -q_max, -q_min
        return cls(
            q_min,
            q_max,
            Fraction(params.dq_max),
            Fraction(params.ddq_max),
            step,
            Fraction(params.dt),
            MAX_BRAKING_RUNS * braking_steps(params),
        )


def step_extremes(q: Fraction, v: Fraction, a: Fraction, dt: Fraction) -> tuple[bool, bool]:
    """Whether ``q(t) = q + v t + a t^2 / 2`` has an interior maximum / minimum on ``(0, dt)``:
    the velocity ``v + a t`` changes sign at ``t = -v / a`` inside the step."""
    if a == 0 or v == 0 or -v / a >= dt:
        return False, False
    return a < 0 < v, v < 0 < a


def broken_limit(joint: ExactJoint, q, dq, a_prev, commands) -> str | None:
    """The first limit ``commands`` break from ``(q, dq, a_prev)``, exactly; ``None`` if none.

    Continuous-time positions in every step, velocities at every sample, acceleration and
    jerk limits; after the last command the joint must be at rest (``dq = 0``) with the last
    command within ``J dt`` of 0, so that it stays there with the command 0 for ever.
    """
    q, v, previous = Fraction(q), Fraction(dq), Fraction(a_prev)
    dt = joint.dt
    for k, a in enumerate(commands):
        if abs(a - previous) > joint.step:
            return f"jerk at step {k}"
        if abs(a) > joint.ddq_max:
            return f"acceleration at step {k}"
        peak, trough = step_extremes(q, v, a, dt)
        q_end, v_end = q + v * dt + a * dt * dt / 2, v + a * dt
        if q_end > joint.q_max or (peak and (joint.q_max - q) * 2 * -a < v * v):
            return f"q_max in step {k}"
        if q_end < joint.q_min or (trough and (q - joint.q_min) * 2 * a < v * v):
            return f"q_min in step {k}"
        if abs(v_end) > joint.dq_max:
            return f"dq_max at step {k + 1}"
        q, v, previous = q_end, v_end, a
    if v != 0 or abs(previous) > joint.step:
        return "not at rest at the end"
    return None


def beyond_upper_end(params: ParameterSet, q, dq, a_prev, a0, mirrored=False) -> str | None:
    """Why ``a_0 = a0`` and every larger command are inadmissible (module docstring), or
    ``None`` when greedy braking from ``a0`` meets the upper limits (no proof)."""
    joint = ExactJoint.of(params, mirrored)
    sign = -1 if mirrored else 1
    q, v, previous = (sign * Fraction(x) for x in (q, dq, a_prev))
    a = Fraction(a0)
    if a > previous + joint.step:
        return "outside the jerk window"
    if a > joint.ddq_max:
        return "outside the acceleration limits"
    dt = joint.dt
    for k in range(joint.max_steps):
        peak, _ = step_extremes(q, v, a, dt)
        q_end, v_end = q + v * dt + a * dt * dt / 2, v + a * dt
        if q_end > joint.q_max or (peak and (joint.q_max - q) * 2 * -a < v * v):
            return f"greedy braking crosses the position limit in step {k}"
        if v_end > joint.dq_max:
            return f"greedy braking crosses the velocity limit at step {k + 1}"
        if v_end <= 0 and a <= 0:
            return None  # stopped: from here on it only moves away from the upper limits
        q, v, a = q_end, v_end, max(a - joint.step, -joint.ddq_max)
    return None


def _pulse(v: Fraction, joint: ExactJoint) -> list[Fraction]:
    """Commands ``s, 2 s, .., k s, .., s`` whose sum times ``dt`` is ``-v >= 0``, each step
    within ``J dt`` (and of 0 at both ends), the peak ``k s`` within ``ddq_max``."""
    need = -v / joint.dt  # sum of the commands
    if need == 0:
        return []
    k = max(1, math.isqrt(math.ceil(need / joint.step)))
    while need / (k * k) > joint.step or need / k > joint.ddq_max:
        k += 1
    s = need / (k * k)
    return [s * i for i in range(1, k + 1)] + [s * i for i in range(k - 1, 0, -1)]


def braking_continuation(joint: ExactJoint, q, dq, a0) -> list[Fraction] | None:
    """Greedy braking from ``a0`` toward ``q_max`` until the velocity has turned, the command
    ramped back to 0, the pulse that stops the joint (module docstring); ``None`` if greedy
    braking does not turn within the step budget."""
    q, v, a = Fraction(q), Fraction(dq), Fraction(a0)
    dt = joint.dt
    commands = []
    while True:
        commands.append(a)
        q, v = q + v * dt + a * dt * dt / 2, v + a * dt
        if v <= 0 and a <= 0:
            break
        if len(commands) >= joint.max_steps:
            return None
        a = max(a - joint.step, -joint.ddq_max)
    while a < 0:
        a = min(a + joint.step, Fraction(0))
        commands.append(a)
        v += a * dt
    return commands + _pulse(v, joint)


def admissible(params: ParameterSet, q, dq, a_prev, a0) -> str | None:
    """How ``a_0 = a0`` is shown admissible (module docstring), or ``None`` if neither
    continuation meets every limit (no proof)."""
    for mirrored, toward in ((False, "q_max"), (True, "q_min")):
        joint = ExactJoint.of(params, mirrored)
        sign = -1 if mirrored else 1
        state = sign * Fraction(q), sign * Fraction(dq), sign * Fraction(a_prev)
        commands = braking_continuation(joint, state[0], state[1], sign * Fraction(a0))
        if commands is not None and broken_limit(joint, *state, commands) is None:
            return f"a continuation of {len(commands)} steps braking toward {toward}, then at rest"
    return None
