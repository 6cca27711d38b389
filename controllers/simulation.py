"""Exact constant-acceleration simulation, eq. (1), and continuous-time violation metrics.

Within a control step the acceleration is constant, so the motion is exactly eq. (1) (the
double integrator (5) sampled at ``dt``) and the position between samples is the parabola

    q(t) = q_k + t dq_k + t^2 ddq_k / 2,    t in [0, dt].

Its extremum over the step is at the apex ``t* = -dq_k / ddq_k`` when that falls inside
``[0, dt]`` and at an endpoint otherwise, so a limit crossed and left again within one step
is detected even though both samples are inside. The velocity is linear in ``t``: its
endpoints are its extrema. Violations are in the units of the limit (rad, rad/s, rad/s^2)
and exactly ``0.0`` where nothing is violated. Everything here is generic in the number of
joints and the time step.

The samples are the simulator's floats; the apex is not a sample, and evaluated in floating
point it carries a few ulps of rounding, which matters for a controller that stops exactly
at a limit (Algorithm 3 does). Where an interior apex is within that rounding of a limit,
:func:`position_violation` computes it exactly from the samples (rational arithmetic) and
rounds it once, as if the simulator had sampled it: a violation is reported iff a sample
or a correctly rounded apex lies beyond the limit. (The exact parabola itself ends within
half an ulp of the next sample, not on it, so measuring below float resolution would
report differences that no sample shows.)

Acceleration errors (the robust bounds' error model): :func:`simulate` optionally adds to
each commanded acceleration a random error that is piecewise constant within the step
(:class:`AccelerationErrors`: ``pieces`` equal sub-intervals, each error uniform in
``[-E, E]``). Every piece is then again an exact parabola, eq. (1) with ``dt / pieces``, and
the metrics are evaluated piece by piece. Without errors the step is a single piece and the
simulation is bitwise the error-free one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from core import JointLimits
from core.limits import check_time_step


@dataclass(frozen=True)
class ControlStep:
    """One control step, as a controller returns it to :func:`simulate`.

    Attributes:
        ddq: Commanded acceleration, applied constant over the step, shape ``(n,)``.
        lb: Acceleration lower bounds given to the QP (after the incompatibility rule).
        ub: Acceleration upper bounds.
        repaired: Per joint, whether the provider's interval was empty and the policy replaced it.
        solver_status: The QP solver's status string.
        solver_failed: Whether the solver failed and the controller applied its safe action.
        seconds: Wall time of the step (bounds + QP).
    """

    ddq: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    repaired: np.ndarray
    solver_status: str
    solver_failed: bool
    seconds: float


Controller = Callable[[np.ndarray, np.ndarray], ControlStep]


@dataclass(frozen=True)
class AccelerationErrors:
    """Random acceleration errors ``|e(t)| <= E``, piecewise constant within each step.

    Attributes:
        bound: ``E`` per joint (or a scalar) [rad/s^2], >= 0.
        pieces: Equal sub-intervals of a step, each with its own error.
        seed: Seed of the error sequence (``numpy.random.PCG64``).
    """

    bound: np.ndarray | float
    pieces: int = 4
    seed: int = 0

    def __post_init__(self) -> None:
        bound = np.array(self.bound, dtype=float)
        if not (np.all(np.isfinite(bound)) and np.all(bound >= 0.0)):
            raise ValueError(f"error bound must be finite and >= 0, got {bound}")
        if self.pieces < 1:
            raise ValueError(f"pieces must be at least 1, got {self.pieces}")
        bound.setflags(write=False)
        object.__setattr__(self, "bound", bound)

    def sequence(self, n_steps: int, n_joints: int) -> np.ndarray:
        """The errors of a run, shape ``(n_steps, pieces, n_joints)``, uniform in ``[-E, E]``."""
        rng = np.random.Generator(np.random.PCG64(self.seed))
        bound = np.broadcast_to(self.bound, (n_joints,))
        return bound * rng.uniform(-1.0, 1.0, (n_steps, self.pieces, n_joints))


@dataclass(frozen=True)
class Trajectory:
    """A simulated run: ``N`` steps, states at ``N + 1`` instants, per joint.

    Attributes:
        dt: Control (and integration) time step.
        t: Sample times, shape ``(N + 1,)``.
        q: Positions at the samples, ``(N + 1, n)``.
        dq: Velocities at the samples, ``(N + 1, n)``.
        ddq: Accelerations applied over each step, ``(N, n)``.
        lb: Acceleration lower bounds of each step, ``(N, n)``.
        ub: Acceleration upper bounds of each step, ``(N, n)``.
        repaired: Where the empty-interval policy fired, ``(N, n)``.
        solver_failed: Steps where the QP failed and the safe action was used, ``(N,)``.
        solver_status: Solver status of each step.
        step_time: Wall time of each control step [s], ``(N,)``.
        q_sub: Positions at the ``N pieces + 1`` piece boundaries (``q`` without errors).
        dq_sub: Velocities at the piece boundaries.
        ddq_sub: Acceleration applied over each piece (command plus error),
            ``(N pieces, n)``.
    """

    dt: float
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    repaired: np.ndarray
    solver_failed: np.ndarray
    solver_status: tuple[str, ...]
    step_time: np.ndarray
    q_sub: np.ndarray
    dq_sub: np.ndarray
    ddq_sub: np.ndarray

    @property
    def h(self) -> float:
        """Duration of one piece: ``dt`` divided by the pieces per step."""
        return self.dt * self.ddq.shape[0] / self.ddq_sub.shape[0]

    def arrays(self) -> dict[str, np.ndarray]:
        """The numeric fields by name, for ``np.savez``."""
        names = (
            *("t", "q", "dq", "ddq", "lb", "ub", "repaired", "solver_failed", "step_time"),
            *("q_sub", "dq_sub", "ddq_sub"),
        )
        return {name: getattr(self, name) for name in names}


def integrate(q, dq, ddq, dt) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (1): the state after ``dt`` at constant acceleration ``ddq`` (exact)."""
    return q + dt * dq + (0.5 * dt * dt) * ddq, dq + dt * ddq


def simulate(
    controller: Controller,
    q0,
    dq0,
    dt: float,
    n_steps: int,
    errors: AccelerationErrors | None = None,
) -> Trajectory:
    """Run ``controller`` for ``n_steps`` steps of ``dt`` from ``(q0, dq0)``, eq. (1).

    With ``errors``, each step's acceleration is the command plus the errors' piecewise
    constant profile (module docstring).
    """
    dt = check_time_step(dt)
    if n_steps < 1:
        raise ValueError(f"n_steps must be at least 1, got {n_steps}")
    q = np.array(q0, dtype=float)
    dq = np.array(dq0, dtype=float)
    n = q.size
    pieces = 1 if errors is None else errors.pieces
    error = np.zeros((n_steps, 1, n)) if errors is None else errors.sequence(n_steps, n)
    h = dt / pieces
    qs, dqs = np.empty((n_steps * pieces + 1, n)), np.empty((n_steps * pieces + 1, n))
    ddqs, lbs, ubs = (np.empty((n_steps, n)) for _ in range(3))
    applied = np.empty((n_steps * pieces, n))
    repaired = np.zeros((n_steps, n), dtype=bool)
    solver_failed = np.zeros(n_steps, dtype=bool)
    step_time = np.empty(n_steps)
    statuses = []
    qs[0], dqs[0] = q, dq
    for k in range(n_steps):
        step = controller(q, dq)
        ddqs[k], lbs[k], ubs[k], repaired[k] = step.ddq, step.lb, step.ub, step.repaired
        solver_failed[k], step_time[k] = step.solver_failed, step.seconds
        statuses.append(step.solver_status)
        for p in range(pieces):
            i = k * pieces + p
            applied[i] = step.ddq if errors is None else step.ddq + error[k, p]
            q, dq = integrate(q, dq, applied[i], h)
            qs[i + 1], dqs[i + 1] = q, dq
    t = dt * np.arange(n_steps + 1)
    return Trajectory(
        dt,
        t,
        qs[::pieces],
        dqs[::pieces],
        ddqs,
        lbs,
        ubs,
        repaired,
        solver_failed,
        tuple(statuses),
        step_time,
        qs,
        dqs,
        applied,
    )


def _step_positions(q, dq, ddq, dt):
    """Positions at the start, the end and the clipped apex of each step, and where the apex
    is strictly inside the step. The end is eq. (1), bitwise the simulator's next sample."""
    q, dq, ddq = (np.asarray(x, dtype=float) for x in (q, dq, ddq))
    t_apex = np.clip(np.divide(-dq, ddq, out=np.zeros_like(q), where=ddq != 0.0), 0.0, dt)
    q_apex = q + t_apex * dq + 0.5 * t_apex * t_apex * ddq
    q_end, _ = integrate(q, dq, ddq, dt)
    return q, q_end, q_apex, (t_apex > 0.0) & (t_apex < dt)


def position_extrema(q, dq, ddq, dt) -> tuple[np.ndarray, np.ndarray]:
    """Minimum and maximum of the parabola ``q(t)`` over each step ``[0, dt]``.

    ``q, dq, ddq`` are the states at the start of each step and its acceleration (equal
    shapes). The apex time is clipped to ``[0, dt]``: the clipped point is the apex when it
    is inside the step and an endpoint otherwise, and the extrema of a parabola over an
    interval are among its endpoints and its apex.
    """
    positions = _step_positions(q, dq, ddq, dt)[:3]
    return np.minimum.reduce(positions), np.maximum.reduce(positions)


def _rounded_apex(q: float, dq: float, ddq: float) -> float:
    """The apex position ``q - dq^2 / (2 ddq)``, exact, then rounded once to a float."""
    qf, dqf, ddqf = (Fraction(x) for x in (q, dq, ddq))
    return float(qf - dqf * dqf / (2 * ddqf))


def position_violation(q, dq, ddq, dt, limits: JointLimits) -> np.ndarray:
    """Largest excursion beyond ``[q_min, q_max]`` within each step (continuous time), >= 0.

    ``q, dq, ddq`` have shape ``(N, n)`` (or ``(n,)``): the state at the start of each step
    and its acceleration. Interior apexes within rounding of a limit are correctly rounded
    (module docstring), so that a violation is reported iff the apex, as a float, is beyond
    the limit.
    """
    q, q_end, q_apex, interior = _step_positions(q, dq, ddq, dt)
    dq, ddq = np.asarray(dq, dtype=float), np.asarray(ddq, dtype=float)
    rounding = 8.0 * np.finfo(float).eps * (np.abs(q) + np.abs(dt * dq) + np.abs(dt * dt * ddq))
    near = (np.abs(q_apex - limits.q_max) <= rounding) | (np.abs(q_apex - limits.q_min) <= rounding)
    for index in zip(*np.nonzero(interior & near), strict=True):
        q_apex[index] = _rounded_apex(q[index], dq[index], ddq[index])
    high = np.maximum.reduce([q, q_end, q_apex])
    low = np.minimum.reduce([q, q_end, q_apex])
    return np.maximum.reduce([np.zeros_like(q), high - limits.q_max, limits.q_min - low])


def velocity_violation(dq, ddq, dt, limits: JointLimits) -> np.ndarray:
    """Largest ``|dq(t)| - dq_max`` within each step (the endpoints, dq is linear), >= 0."""
    dq = np.asarray(dq, dtype=float)
    speed = np.maximum(np.abs(dq), np.abs(dq + dt * np.asarray(ddq, dtype=float)))
    return np.maximum(speed - limits.dq_max, 0.0)


def acceleration_violation(ddq, limits: JointLimits) -> np.ndarray:
    """Excursion of each step's acceleration beyond ``[ddq_min, ddq_max]``, >= 0."""
    ddq = np.asarray(ddq, dtype=float)
    return np.maximum.reduce([np.zeros_like(ddq), ddq - limits.ddq_max, limits.ddq_min - ddq])


def impact_velocity(q, dq, ddq, dt, q_limit: float, tol: float = 1e-9) -> float | None:
    """Speed of one joint when it first reaches ``q_limit`` (an upper limit), or ``None``.

    ``q, dq, ddq`` are one joint's per-step start states and accelerations, shape ``(N,)``.
    The joint reaches the limit in the first step whose position maximum comes within
    ``tol`` of it (so that a joint stopping exactly at the limit, up to rounding, counts);
    the speed is taken at the first time in that step where ``q(t)`` equals
    ``min(q_limit, max q(t))``: the crossing speed if it crosses, 0 if it arrives at rest
    at the apex. ``None`` if the joint never gets within ``tol`` of the limit.
    """
    q, dq, ddq = (np.asarray(x, dtype=float) for x in (q, dq, ddq))
    _, high = position_extrema(q, dq, ddq, dt)
    reached = np.flatnonzero(high >= q_limit - tol)
    if reached.size == 0:
        return None
    k = reached[0]
    d = min(q_limit, high[k]) - q[k]
    if d <= 0.0:
        return max(float(dq[k]), 0.0)
    v, a = dq[k], ddq[k]
    # First root of a t^2 / 2 + v t - d = 0 in rationalised form (no cancellation, a = 0 ok).
    t = 2.0 * d / (v + np.sqrt(max(v * v + 2.0 * a * d, 0.0)))
    return max(float(v + a * min(t, dt)), 0.0)


def trajectory_metrics(trajectory: Trajectory, limits: JointLimits, impact_joint: int = 0):
    """Violations, rule/solver counters, step timing and the impact velocity of one run.

    Returns a JSON-ready dict: ``max_position_violation``, ``max_velocity_violation``,
    ``max_acceleration_violation`` (continuous time, units of the limit, 0.0 if none),
    ``steps_with_violation``, ``repaired_bounds`` (joint-steps where the rule fired),
    ``acceleration_jumps`` (joint-steps where the acceleration changes by more than half its
    range ``(ddq_max - ddq_min) / 2``, the discontinuities of Fig. 4c),
    ``solver_failures``, ``solver_statuses``, ``step_time_median_ms``, ``step_time_p90_ms``
    and ``impact_velocity`` of joint ``impact_joint`` at its upper limit.

    Positions and velocities are measured piece by piece on the applied motion (with
    acceleration errors, see :func:`simulate`); the acceleration violation and the jumps are
    those of the commands (an error is not the controller's to respect). A step counts as
    violating if any of its pieces does.
    """
    q, dq, ddq, h = trajectory.q_sub[:-1], trajectory.dq_sub[:-1], trajectory.ddq_sub, trajectory.h
    command = trajectory.ddq
    pieces = ddq.shape[0] // command.shape[0]
    position = position_violation(q, dq, ddq, h, limits)
    velocity = velocity_violation(dq, ddq, h, limits)
    acceleration = acceleration_violation(command, limits)
    half_range = 0.5 * (limits.ddq_max - limits.ddq_min)
    motion = ((position > 0.0) | (velocity > 0.0)).reshape(command.shape[0], pieces, -1)
    violated = (motion.any(axis=1) | (acceleration > 0.0)).any(axis=1)
    statuses, counts = np.unique(np.array(trajectory.solver_status, dtype=str), return_counts=True)
    j = impact_joint
    impact = impact_velocity(q[:, j], dq[:, j], ddq[:, j], h, float(limits.q_max[j]))
    return {
        "max_position_violation": float(position.max(initial=0.0)),
        "max_velocity_violation": float(velocity.max(initial=0.0)),
        "max_acceleration_violation": float(acceleration.max(initial=0.0)),
        "steps_with_violation": int(np.count_nonzero(violated)),
        "repaired_bounds": int(np.count_nonzero(trajectory.repaired)),
        "acceleration_jumps": int(np.count_nonzero(np.abs(np.diff(command, axis=0)) > half_range)),
        "solver_failures": int(np.count_nonzero(trajectory.solver_failed)),
        "solver_statuses": dict(zip(statuses.tolist(), counts.tolist(), strict=True)),
        "step_time_median_ms": 1e3 * float(np.median(trajectory.step_time)),
        "step_time_p90_ms": 1e3 * float(np.percentile(trajectory.step_time, 90)),
        "impact_velocity": impact,
    }
