"""Exact certificates of an endpoint of the settling interval, in rationals.

The model of a settle set (``docs/settling_oracles.md``): the command ``a_0`` is held over
step 0 (positions (5) in continuous time, the velocity at the sample), ``|a_0| <= ddq_max``,
and from the next state ``(q_1, dq_1)`` the joint must come to rest at a sample inside its
limits without reversing. Toward ``q_max`` from ``dq_1 = w > 0`` the stop of least distance
brakes at ``-ddq_max`` while more than ``ddq_max dt`` of velocity is left and takes the rest
in one last step (:func:`shortest_stop_commands`): every stop ending at rest at a sample has
velocities at the samples, hence positions, at least its. Every number is the exact rational
of a float (:class:`fractions.Fraction`), so a check is a proof:

* :func:`beyond_upper_end`: ``a_0`` and every larger command are inadmissible: beyond the
  acceleration limit, step 0 crosses ``q_max`` or ``dq_max``, or the shortest stop from the
  next state crosses ``q_max``. Each of these only gets worse as ``a_0`` grows.
* :func:`admissible`: ``a_0`` is admissible, shown by the continuation written out (``a_0``,
  then the shortest stop toward the limit ``dq_1`` heads to, then rest) and checked against
  every limit by :func:`verify.models.jerk_limited.endpoint.broken_limit`.

The lower side is the mirror image (``q -> -q``, the limits swapped, ``dq, a -> -dq, -a``).
A jerk settle set is not covered: its stop also ramps the command, and these functions refuse
it.
"""

from __future__ import annotations

from fractions import Fraction

from verify.models.jerk_limited.endpoint import ExactJoint, broken_limit, step_extremes
from verify.models.jerk_limited.keys import has_jerk
from verify.sets.definition import ParameterSet


def _joint(params: ParameterSet, mirrored: bool = False) -> ExactJoint:
    if has_jerk(params):
        raise ValueError(f"parameter set {params.name!r}: no exact settling check with jerk")
    return ExactJoint.of(params, mirrored)


def shortest_stop_commands(joint: ExactJoint, w: Fraction) -> list[Fraction]:
    """The commands of the shortest stop at a sample from velocity ``w >= 0`` (toward
    ``q_max``): ``-ddq_max`` while more than ``ddq_max dt`` is left, then ``-w_left / dt``."""
    commands, drop = [], joint.ddq_max * joint.dt
    while w > drop:
        commands.append(-joint.ddq_max)
        w -= drop
    return [*commands, -w / joint.dt] if w > 0 else commands


def _travel(joint: ExactJoint, v: Fraction, commands: list[Fraction]) -> Fraction:
    """The displacement of ``commands`` from velocity ``v`` (recursion (1))."""
    dt, distance = joint.dt, Fraction(0)
    for a in commands:
        distance += v * dt + a * dt * dt / 2
        v += a * dt
    return distance


def beyond_upper_end(params: ParameterSet, q, dq, a0, mirrored: bool = False) -> str | None:
    """Why ``a_0 = a0`` and every larger command are inadmissible (module docstring), or
    ``None`` when none of the upper-side conditions fails (no proof)."""
    joint = _joint(params, mirrored)
    sign = -1 if mirrored else 1
    q, v, a = sign * Fraction(q), sign * Fraction(dq), Fraction(a0)
    dt = joint.dt
    if a > joint.ddq_max:
        return "outside the acceleration limits"
    peak, _ = step_extremes(q, v, a, dt)
    q_1, v_1 = q + v * dt + a * dt * dt / 2, v + a * dt
    if q_1 > joint.q_max or (peak and (joint.q_max - q) * 2 * -a < v * v):
        return "step 0 crosses the position limit"
    if v_1 > joint.dq_max:
        return "step 0 crosses the velocity limit"
    if v_1 > 0:
        stop = shortest_stop_commands(joint, v_1)
        if q_1 + _travel(joint, v_1, stop) > joint.q_max:
            return f"the shortest stop at a sample ({len(stop)} steps) crosses the position limit"
    return None


def admissible(params: ParameterSet, q, dq, a0) -> str | None:
    """How ``a_0 = a0`` is shown admissible (module docstring), or ``None`` if the
    continuation breaks a limit (no proof)."""
    dt = Fraction(params.dt)
    v_1 = Fraction(dq) + Fraction(a0) * dt
    mirrored = v_1 < 0
    joint = _joint(params, mirrored)
    sign = -1 if mirrored else 1
    stop = shortest_stop_commands(joint, sign * v_1)
    commands = [sign * Fraction(a0), *stop]
    if broken_limit(joint, sign * Fraction(q), sign * Fraction(dq), commands[0], commands):
        return None
    toward = "q_min" if mirrored else "q_max"
    return f"a_0, then the shortest stop of {len(stop)} steps toward {toward}, at rest"
