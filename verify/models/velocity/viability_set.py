"""The braking ramps of a velocity set, written here from the problem's definition
(``docs/velocity_oracles.md``), independently of ``core``: what the sampler places its
states by and the certificate's margin measures.

From the command ``v > 0`` the lowest continuation brakes by ``h_d = -ddq_min dt`` per step,
``v_k = max(v - k h_d, 0)``; the joint then travels ``dt S_d(v)`` further, with
``S_d(v) = sum_{k >= 0} max(v - k h_d, 0)``. The upper side of the interval at ``q`` is the
largest ``v`` with ``S_d(v) <= (q_max - q) / dt`` (:func:`ramp_speed`), capped by ``dq_max``
and ``dq_prev + h_u``; the lower side is its mirror image with ``h_u = ddq_max dt``.
"""

from __future__ import annotations

import numpy as np

from verify.models.velocity.keys import command_steps
from verify.sets.definition import ParameterSet


def ramp_travel(v, h: float) -> np.ndarray:
    """``S(v) = sum_{k >= 0} max(v - k h, 0)`` for ``v >= 0``: with ``j = floor(v / h)``,
    ``(j + 1) v - h j (j + 1) / 2`` (0 for ``v <= 0``)."""
    v = np.maximum(np.asarray(v, dtype=float), 0.0)
    j = np.floor(v / h)
    return (j + 1.0) * v - h * j * (j + 1.0) / 2.0


def ramp_speed(room, h: float) -> np.ndarray:
    """The largest ``v`` with ``S(v) <= room`` (``room`` in rad/s, a distance over ``dt``),
    ``room`` itself for ``room < 0``: on ``S(j h) <= room <= S((j + 1) h)``, ``S`` is the
    line ``(j + 1) v - h j (j + 1) / 2``. ``j`` is the largest with ``h j (j + 1) / 2 <=
    room``, from the root of that quadratic, then corrected by one step either way against
    the inequality itself."""
    room = np.asarray(room, dtype=float)
    r = np.maximum(room, 0.0)
    j = np.floor((np.sqrt(1.0 + 8.0 * r / h) - 1.0) / 2.0)
    j = np.where(h * (j + 1.0) * (j + 2.0) / 2.0 <= r, j + 1.0, j)
    j = np.maximum(np.where(h * j * (j + 1.0) / 2.0 > r, j - 1.0, j), 0.0)
    speed = (r + h * j * (j + 1.0) / 2.0) / (j + 1.0)
    return np.where(room < 0.0, room, speed)


def interval(q, dq_prev, params: ParameterSet) -> tuple[np.ndarray, np.ndarray]:
    """The exact interval of ``v_0`` at 1-D states, unrepaired (``lb > ub`` where empty)."""
    q, v = np.asarray(q, dtype=float), np.asarray(dq_prev, dtype=float)
    h_d, h_u = command_steps(params)
    up, down = (params.q_max - q) / params.dt, (q - params.q_min) / params.dt
    ub = np.minimum(np.minimum(ramp_speed(up, h_d), params.dq_max), v + h_u)
    lb = np.maximum(np.maximum(-ramp_speed(down, h_u), -params.dq_max), v - h_d)
    return lb, ub


def viability_margin(q, dq_prev, params: ParameterSet) -> np.ndarray:
    """The signed distance of the states to the kernel's boundary over ``dq_max``: the
    smallest of the room the lowest (highest) next command leaves under the upper (above the
    lower) side, ``min(ramp, dq_max) - (dq_prev - h_d)`` and its mirror, and the position
    margins over ``dt``; positive inside."""
    q, v = np.asarray(q, dtype=float), np.asarray(dq_prev, dtype=float)
    h_d, h_u = command_steps(params)
    up, down = (params.q_max - q) / params.dt, (q - params.q_min) / params.dt
    terms = np.stack(
        [
            np.minimum(ramp_speed(up, h_d), params.dq_max) - (v - h_d),
            (v + h_u) + np.minimum(ramp_speed(down, h_u), params.dq_max),
            up,
            down,
        ]
    )
    return terms.min(axis=0) / params.dq_max


def is_viable(q, dq_prev, params: ParameterSet) -> np.ndarray:
    """``q`` in ``[q_min, q_max]`` and the interval nonempty."""
    q = np.asarray(q, dtype=float)
    lb, ub = interval(q, dq_prev, params)
    return (params.q_min <= q) & (q <= params.q_max) & (lb <= ub)
