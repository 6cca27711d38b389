"""The differential-IK loop and what it measures.

The robot is velocity commanded: the command ``v_k`` is held over step ``k``,
``q_{k+1} = q_k + dt v_k`` (linear within the step, so the samples bound the position), and
the acceleration is the command change ``(v_k - v_{k-1}) / dt`` with ``v_{-1} = 0`` (the run
starts at rest). Where the QP has no solution the previous configuration is held with zero
velocity (``v_k = 0``) and the step is counted as a failure.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from core import JointLimits

from ..simulation import acceleration_violation
from .metrics import IKRunMetrics

#: Chattering is counted within this distance of a position limit [rad].
CHATTER_DISTANCE = 1e-2
#: A command change below this share of the acceleration limit has no sign (rounding).
CHATTER_FLOOR = 1e-3


@dataclass(frozen=True)
class IKRecord:
    """One run: ``q`` ``(N + 1, n)`` from the start, the commands ``v`` ``(N, n)``, the failed
    steps ``(N,)`` and each step's wall time ``(N,)`` [s]."""

    q: np.ndarray
    v: np.ndarray
    failed: np.ndarray
    seconds: np.ndarray

    def arrays(self) -> dict[str, np.ndarray]:
        """The fields by name, for ``np.savez``."""
        return {"q": self.q, "v": self.v, "failed": self.failed, "step_time": self.seconds}


def simulate_ik(step, q0: np.ndarray, targets: np.ndarray, dt: float) -> IKRecord:
    """Run ``step`` (an :class:`~controllers.scenarios.ik_steps.IKStep`) from ``q0`` at rest,
    with target ``targets[k]`` at step ``k``; the wall time is the step's call alone."""
    n_steps, n = targets.shape[0], q0.shape[0]
    q = np.empty((n_steps + 1, n))
    v = np.zeros((n_steps, n))
    failed = np.zeros(n_steps, dtype=bool)
    seconds = np.empty(n_steps)
    q[0] = q0
    v_prev = np.zeros(n)
    for k in range(n_steps):
        step.set_target(targets[k])
        start = time.perf_counter()
        command = step(q[k], v_prev, dt)
        seconds[k] = time.perf_counter() - start
        if command is None:
            failed[k] = True
        else:
            v[k] = command
        q[k + 1] = q[k] + dt * v[k]
        v_prev = v[k]
    return IKRecord(q, v, failed, seconds)


def accelerations(v: np.ndarray, dt: float) -> np.ndarray:
    """The command changes ``(v_k - v_{k-1}) / dt``, from rest."""
    return np.diff(v, axis=0, prepend=np.zeros((1, v.shape[1]))) / dt


def chattering(q: np.ndarray, a: np.ndarray, limits: JointLimits) -> int:
    """Joint-steps where the acceleration ``a`` ``(N, n)`` changes sign from the step before
    while the joint (``q`` ``(N, n)`` at the step) is within :data:`CHATTER_DISTANCE` of a
    position limit; changes below :data:`CHATTER_FLOOR` of the limit have no sign."""
    floor = CHATTER_FLOOR * limits.ddq_max
    sign = np.where(np.abs(a) > floor, np.sign(a), 0.0)
    near = np.minimum(limits.q_max - q, q - limits.q_min) < CHATTER_DISTANCE
    flips = sign[1:] * sign[:-1] < 0
    return int((flips & near[1:]).sum())


def ik_run_metrics(
    record: IKRecord, limits: JointLimits, dt: float, tracking_error: float
) -> IKRunMetrics:
    """What one run measured (:class:`~controllers.scenarios.metrics.IKRunMetrics`)."""
    q, v = record.q, record.v
    a = accelerations(v, dt)
    position = np.maximum(q - limits.q_max, limits.q_min - q)
    velocity = np.abs(v) - limits.dq_max
    acceleration = acceleration_violation(a, limits)
    ratio = np.where(a >= 0.0, a / limits.ddq_max, a / limits.ddq_min)
    failures = np.flatnonzero(record.failed)
    ms = 1e3 * record.seconds
    return IKRunMetrics(
        dt=dt,
        steps=int(v.shape[0]),
        qp_failures=int(failures.size),
        first_failure_step=int(failures[0]) if failures.size else None,
        max_position_violation=_worst(position),
        max_velocity_violation=_worst(velocity),
        max_acceleration_violation=_worst(acceleration),
        max_acceleration_ratio=float(ratio.max()),
        chattering=chattering(q[:-1], a, limits),
        tracking_error=float(tracking_error),
        step_time_median_ms=float(np.median(ms)),
        step_time_p90_ms=float(np.percentile(ms, 90)),
    )


def _worst(excess: np.ndarray) -> float:
    """The largest excess over a limit, ``0.0`` when nothing is violated."""
    return max(float(excess.max()), 0.0)
