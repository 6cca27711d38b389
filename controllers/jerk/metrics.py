"""What a jerk-limited run measured, per joint: violations, impact, tracking, step time.

The model is the simulator's (:mod:`controllers.simulation`): the acceleration ``a_k`` held
over step ``k``, the position in continuous time (each step's parabola), the velocity at the
step ends. The jerk is the finite difference the robot's interface checks,
``|a_k - a_{k-1}| / dt`` with ``a_{-1}`` the acceleration held before the run. Violations are
in the units of the limit (rad, rad/s, rad/s^2, rad/s^3) and exactly ``0.0`` where none.

A command is *unsafe* when the state it was chosen at is jerk viable and the command lies
outside the exact jerk-limited interval there (:func:`core.jerk_acc_bounds`) by more than
:data:`controllers.jerk.admitted.UNSAFE_TOLERANCE`: after it a violation is unavoidable,
whatever comes next, though it may show only steps later.

For limits with a position-dependent velocity envelope (:class:`core.VelocityEnvelope`), the
velocity at every sample after a command is also measured against it,
``max(dq_k - upper(q_k), lower(q_k) - dq_k, 0)`` (:func:`envelope_metrics`, the typed
:class:`~controllers.scenarios.metrics.EnvelopeMetrics`).

Over several runs (:func:`jerk_metrics` of a list) the per-step values are pooled: worst
violations and impact speeds over all runs, counts summed, tracking error and step times over
all steps. The metrics are the typed :class:`~controllers.scenarios.metrics.JerkMetrics`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

import core
from core import JointLimits

from ..scenarios.metrics import EnvelopeMetrics, JerkJointMetrics, JerkMetrics
from ..simulation import (
    Trajectory,
    acceleration_violation,
    impact_velocity,
    position_violation,
    velocity_violation,
)
from .admitted import UNSAFE_TOLERANCE
from .window import jerk_limit

#: A joint-step counts as over the jerk limit when it exceeds it by more than this [rad/s^3]
#: (the scale of the rounding of ``(a_k - a_{k-1}) / dt`` at 1 kHz is 1e-12).
JERK_COUNT_TOLERANCE = 1e-9
#: A joint-step counts as outside the velocity envelope when beyond it by more than this
#: [rad/s].
ENVELOPE_COUNT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class JerkRun:
    """One simulated run: the trajectory, the acceleration held before it, the reference
    positions of each step, ``(N, n)``, and the wall time of each step's interval alone [s]
    (empty for a method that computes the command itself)."""

    trajectory: Trajectory
    ddq0: np.ndarray
    references: np.ndarray
    bounds_time: np.ndarray = field(default_factory=lambda: np.empty(0))


def jerk_violation(ddq, ddq0, dt: float, limits: JointLimits) -> np.ndarray:
    """``max(|a_k - a_{k-1}| / dt - dddq_max, 0)`` per step and joint, ``(N, n)``."""
    commands = np.vstack([np.asarray(ddq0, dtype=float)[None], np.asarray(ddq, dtype=float)])
    return np.maximum(np.abs(np.diff(commands, axis=0)) / dt - jerk_limit(limits), 0.0)


def unsafe_commands(run: JerkRun, limits: JointLimits) -> np.ndarray:
    """Where a command was unsafe (module docstring), ``(N, n)``."""
    t = run.trajectory
    previous = np.vstack([np.asarray(run.ddq0, dtype=float)[None], t.ddq[:-1]])
    exact = core.jerk_acc_bounds_with_info(t.q[:-1], t.dq[:-1], previous, limits, t.dt)
    outside = (t.ddq < exact.lb - UNSAFE_TOLERANCE) | (t.ddq > exact.ub + UNSAFE_TOLERANCE)
    return outside & ~exact.repaired


def joint_impact_velocity(trajectory: Trajectory, limits: JointLimits, j: int) -> float | None:
    """Joint ``j``'s speed when it first reached either position limit (the faster of its
    arrivals at ``q_max`` and, mirrored, at ``q_min``), ``None`` if it reached neither."""
    q, dq, ddq = trajectory.q[:-1, j], trajectory.dq[:-1, j], trajectory.ddq[:, j]
    upper = impact_velocity(q, dq, ddq, trajectory.dt, float(limits.q_max[j]))
    lower = impact_velocity(-q, -dq, -ddq, trajectory.dt, -float(limits.q_min[j]))
    speeds = [s for s in (upper, lower) if s is not None]
    return max(speeds) if speeds else None


def _worst(values: Sequence[float | None]) -> float | None:
    present = [v for v in values if v is not None]
    return max(present) if present else None


def jerk_metrics(runs: Sequence[JerkRun], limits: JointLimits) -> JerkMetrics:
    """The metrics of one method over ``runs`` (pooled, module docstring)."""
    if not runs:
        raise ValueError("jerk_metrics needs at least one run")
    keys = ("pos", "vel", "acc", "jerk", "err", "unsafe")
    per_step: dict[str, list[np.ndarray]] = {k: [] for k in keys}
    impacts, repaired, failures, times = [], 0, 0, []
    for run in runs:
        t = run.trajectory
        start, ddq = t.q[:-1], t.ddq
        per_step["pos"].append(position_violation(start, t.dq[:-1], ddq, t.dt, limits))
        per_step["vel"].append(velocity_violation(t.dq[:-1], ddq, t.dt, limits))
        per_step["acc"].append(acceleration_violation(ddq, limits))
        per_step["jerk"].append(jerk_violation(ddq, run.ddq0, t.dt, limits))
        per_step["unsafe"].append(unsafe_commands(run, limits))
        target = np.clip(run.references, limits.q_min, limits.q_max)
        per_step["err"].append(t.q[1:] - target)
        impacts.append([joint_impact_velocity(t, limits, j) for j in range(limits.n_joints)])
        repaired += int(np.count_nonzero(t.repaired))
        failures += int(np.count_nonzero(t.solver_failed))
        times.append(t.step_time)
    pos, vel, acc, jerk, err, unsafe = (np.vstack(per_step[k]) for k in keys)
    over = np.count_nonzero(jerk > JERK_COUNT_TOLERANCE, axis=0)
    unsafe_count = np.count_nonzero(unsafe, axis=0)
    joint_impacts = [_worst([run[j] for run in impacts]) for j in range(limits.n_joints)]
    step_time = np.concatenate(times)
    per_joint = JerkJointMetrics(
        position_violation=pos.max(axis=0).tolist(),
        velocity_violation=vel.max(axis=0).tolist(),
        acceleration_violation=acc.max(axis=0).tolist(),
        jerk_violation=jerk.max(axis=0).tolist(),
        steps_over_jerk_limit=over.tolist(),
        unsafe_commands=unsafe_count.tolist(),
        impact_velocity=joint_impacts,
        tracking_error_rms=np.sqrt(np.mean(err * err, axis=0)).tolist(),
    )
    return JerkMetrics(
        max_position_violation=float(pos.max()),
        max_velocity_violation=float(vel.max()),
        max_acceleration_violation=float(acc.max()),
        max_jerk_violation=float(jerk.max()),
        steps_over_jerk_limit=int(over.sum()),
        unsafe_commands=int(unsafe_count.sum()),
        max_impact_velocity=_worst(joint_impacts),
        tracking_error_rms=float(np.sqrt(np.mean(err * err))),
        repaired_bounds=repaired,
        solver_failures=failures,
        step_time_median_ms=1e3 * float(np.median(step_time)),
        step_time_p90_ms=1e3 * float(np.percentile(step_time, 90)),
        per_joint=per_joint,
    )


def envelope_violation(trajectory: Trajectory, envelope: core.VelocityEnvelope) -> np.ndarray:
    """``max(dq_k - upper(q_k), lower(q_k) - dq_k, 0)`` at the samples after each command,
    ``(N, n)``."""
    q, dq = trajectory.q[1:], trajectory.dq[1:]
    return np.maximum(np.maximum(dq - envelope.upper(q), envelope.lower(q) - dq), 0.0)


def envelope_metrics(runs: Sequence[JerkRun], envelope: core.VelocityEnvelope) -> EnvelopeMetrics:
    """The velocities of ``runs`` against ``envelope``, pooled (module docstring)."""
    if not runs:
        raise ValueError("envelope_metrics needs at least one run")
    excess = np.vstack([envelope_violation(run.trajectory, envelope) for run in runs])
    outside = np.count_nonzero(excess > ENVELOPE_COUNT_TOLERANCE, axis=0)
    return EnvelopeMetrics(
        max_envelope_violation=float(excess.max()),
        steps_outside_envelope=int(outside.sum()),
        per_joint_envelope_violation=excess.max(axis=0).tolist(),
        per_joint_steps_outside_envelope=outside.tolist(),
    )
