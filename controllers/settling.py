"""Arrival and settling at a position limit: the metrics of docs/metrics.md, "Settling".

The paper's Fig. 4c shows Algorithm 3's joint chattering at its limit: "the system never
reached the steady state (q_max, 0)" (Section V-A). These functions measure that on any run
given at the control steps: the positions and velocities at the ``N + 1`` samples, the
acceleration commanded over each of the ``N`` steps, per joint.

* Contact: the first step whose position, in continuous time (the step's parabola, eq. (5),
  or the extrema the caller measured otherwise), comes within :data:`CONTACT_DISTANCE` of
  the joint's range of either position limit.
* Acceleration RMS after contact: ``sqrt(mean(ddq_k^2))`` over the commands from that step
  to the end.
* Acceleration jumps: steps where the command changes by more than half the acceleration
  range, ``|ddq_k - ddq_{k-1}| > (ddq_max - ddq_min) / 2`` (with the command held before the
  run, where the caller gives it).
* Rest: the joint is at rest from sample ``k`` on when ``|dq_i| <= REST_TOLERANCE dq_max``
  at every sample ``i >= k`` and ``|ddq_i| <= REST_TOLERANCE ddq_max`` for every command
  ``i >= k``, ``k < N`` (it rests over at least the last step); the time to rest is the
  first such ``t_k``, "never" (``None``) where there is none.
* Rest gap: the distance of the final position to the nearest limit,
  ``min(q_max - q_N, q_N - q_min)`` (negative beyond a limit), and as a share of the range.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from core import JointLimits

from .scenarios.metrics import SettlingJointMetrics, SettlingMetrics
from .simulation import Trajectory, position_extrema

#: Contact: within this share of the joint's range of a position limit.
CONTACT_DISTANCE = 1e-6
#: Rest: ``|dq| <= REST_TOLERANCE dq_max`` and ``|ddq| <= REST_TOLERANCE ddq_max``.
REST_TOLERANCE = 1e-9


def _first(mask: np.ndarray) -> np.ndarray:
    """Per column, the first row where ``mask`` holds, ``-1`` where it never does."""
    first = np.argmax(mask, axis=0)
    return np.where(mask.any(axis=0), first, -1)


def contact_steps(low, high, limits: JointLimits) -> np.ndarray:
    """Per joint, the first step whose position range ``[low_k, high_k]`` comes within
    :data:`CONTACT_DISTANCE` of the range of a limit, ``-1`` if none does."""
    distance = CONTACT_DISTANCE * (limits.q_max - limits.q_min)
    near = (np.asarray(high) >= limits.q_max - distance) | (
        np.asarray(low) <= limits.q_min + distance
    )
    return _first(near)


def acceleration_jumps(ddq, limits: JointLimits, ddq_prev=None) -> np.ndarray:
    """Per joint, the steps where the command changes by more than half the acceleration
    range; ``ddq_prev`` is the command held before the run (none: the first step is not
    compared)."""
    commands = np.asarray(ddq, dtype=float)
    if ddq_prev is not None:
        commands = np.vstack([np.asarray(ddq_prev, dtype=float)[None], commands])
    half_range = 0.5 * (limits.ddq_max - limits.ddq_min)
    return np.count_nonzero(np.abs(np.diff(commands, axis=0)) > half_range, axis=0)


def rest_steps(dq, ddq, limits: JointLimits) -> np.ndarray:
    """Per joint, the first sample ``k < N`` from which it stays at rest to the end (module
    docstring), ``-1`` if there is none. ``dq`` has ``N + 1`` samples, ``ddq`` ``N`` steps."""
    dq, ddq = np.asarray(dq, dtype=float), np.asarray(ddq, dtype=float)
    still = np.abs(dq[:-1]) <= REST_TOLERANCE * limits.dq_max
    still &= np.abs(ddq) <= REST_TOLERANCE * limits.ddq_max
    still &= np.abs(dq[-1]) <= REST_TOLERANCE * limits.dq_max
    # At rest from k on: every step from k to the end is still.
    to_end = np.flip(np.logical_and.accumulate(np.flip(still, axis=0), axis=0), axis=0)
    return _first(to_end)


def rest_gaps(q_final, limits: JointLimits) -> np.ndarray:
    """Distance of ``q_final`` to the nearest position limit (negative: beyond it)."""
    q_final = np.asarray(q_final, dtype=float)
    return np.minimum(limits.q_max - q_final, q_final - limits.q_min)


def step_extrema(q_sub, dq_sub, ddq_sub, h: float, n_steps: int):
    """Each control step's lowest and highest position ``(N, n)`` from the motion within it
    given as ``pieces`` parabolas per step (sub-states ``q_sub, dq_sub`` at the piece
    starts, ``ddq_sub`` over each piece of duration ``h``)."""
    low, high = position_extrema(q_sub, dq_sub, ddq_sub, h)
    shape = (n_steps, -1, low.shape[-1])
    return low.reshape(shape).min(axis=1), high.reshape(shape).max(axis=1)


def _or_none(values: np.ndarray, present: np.ndarray) -> list:
    return [float(v) if p else None for v, p in zip(values, present, strict=True)]


def settling_metrics(
    t,
    q,
    dq,
    ddq,
    limits: JointLimits,
    joints: Sequence[int],
    ddq_prev=None,
    extrema: tuple[np.ndarray, np.ndarray] | None = None,
) -> SettlingMetrics:
    """The settling metrics of one run (module docstring), summarized over ``joints``.

    ``t, q, dq`` are the ``N + 1`` samples, ``ddq`` the ``N`` commands, ``ddq_prev`` the
    command held before the run. ``extrema`` are each step's lowest and highest position
    ``(N, n)``; by default those of the parabola of the held command (eq. (5)), exact when
    the acceleration is held over each step (:func:`step_extrema` for a motion given
    piece by piece).
    """
    if not joints:
        raise ValueError("settling_metrics needs at least one joint to summarize")
    t, q, dq, ddq = (np.asarray(x, dtype=float) for x in (t, q, dq, ddq))
    if extrema is None:
        extrema = position_extrema(q[:-1], dq[:-1], ddq, t[1] - t[0])
    contact = contact_steps(*extrema, limits)
    touched = contact >= 0
    after = np.arange(ddq.shape[0])[:, None] >= contact[None, :]
    squares = np.where(after, ddq * ddq, 0.0).sum(axis=0)
    rms = np.sqrt(squares / np.maximum(after.sum(axis=0), 1))
    jumps = acceleration_jumps(ddq, limits, ddq_prev)
    rest = rest_steps(dq, ddq, limits)
    rests = rest >= 0
    gap = rest_gaps(q[-1], limits)
    relative = gap / (limits.q_max - limits.q_min)
    per_joint = SettlingJointMetrics(
        contact_time=_or_none(t[contact], touched),
        acceleration_rms_after_contact=_or_none(rms, touched),
        acceleration_jumps=jumps.tolist(),
        rest_time=_or_none(t[rest], rests),
        rest_gap=_or_none(gap, rests),
        rest_gap_relative=_or_none(relative, rests),
    )
    joints = [int(j) for j in joints]
    all_rest = bool(rests[joints].all())
    touching = [j for j in joints if touched[j]]
    return SettlingMetrics(
        joints=joints,
        acceleration_rms_after_contact=max((float(rms[j]) for j in touching), default=None),
        acceleration_jumps=int(jumps[joints].sum()),
        rest_time=float(t[rest[joints]].max()) if all_rest else None,
        rest_gap=float(gap[joints].max()) if all_rest else None,
        rest_gap_relative=float(relative[joints].max()) if all_rest else None,
        per_joint=per_joint,
    )


def trajectory_settling(
    trajectory: Trajectory, limits: JointLimits, joints: Sequence[int], ddq_prev=None
) -> SettlingMetrics:
    """:func:`settling_metrics` of a simulated run (:func:`controllers.simulation.simulate`):
    contact on the applied motion piece by piece (with acceleration errors), the commands'
    RMS, jumps and rest."""
    tr = trajectory
    extrema = step_extrema(tr.q_sub[:-1], tr.dq_sub[:-1], tr.ddq_sub, tr.h, tr.ddq.shape[0])
    return settling_metrics(tr.t, tr.q, tr.dq, tr.ddq, limits, joints, ddq_prev, extrema)
