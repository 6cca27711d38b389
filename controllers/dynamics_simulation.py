"""Torque-level simulation of the rigid-body dynamics (30) for the task-space scenario (Fig. 5).

The controller holds its torque constant over each control step ``dt`` (zero-order hold).
Within the step the state ``x = (q, dq)`` follows ``ddq = M(q)^-1 (tau - h(q, dq))``, the
forward dynamics computed by ``pinocchio.aba``, integrated by classical fourth-order
Runge-Kutta with ``n_substeps`` equal sub-steps ``h = dt / n_substeps``:

    a1 = aba(q, v),                       a2 = aba(q + h/2 v, v + h/2 a1),
    a3 = aba(q + h/2 v + h^2/4 a1, v + h/2 a2),
    a4 = aba(q + h v + h^2/2 a2, v + h a3),
    q+ = q + h v + h^2/6 (a1 + a2 + a3),  v+ = v + h/6 (a1 + 2 a2 + 2 a3 + a4).

The local error is ``O(h^5)`` and the global one ``O(h^4)``: on the Baxter arm falling
freely for 1 s from joint speeds of 0.5 to 1 rad/s (energy about 73 J), the energy drifts
by 4e-7 J with ``h = 1 ms`` (10 sub-steps), 6e-6 J with 5 and 2e-4 J with 2
(``tests/controllers/test_dynamics_simulation.py`` checks the bound and the order).
``pinocchio.aba`` uses neither ``model.damping`` nor ``model.friction``: the simulated arm
is frictionless.

Positions are integrated as vectors, so the model must have ``nq == nv`` (revolute and
prismatic joints, as the Baxter arm). Between two sub-step samples the motion is summarised
by the constant acceleration that reproduces it, ``a_k = 2 (q_{k+1} - q_k - h dq_k) / h^2``
(the local parabola through both positions with the initial slope); it deviates from the
true motion by at most ``max|jerk| h^3 / 6`` (``2e-8`` rad for a jerk of 100 rad/s^3), which
is what the continuous-time violation metrics evaluated on it inherit.

``hold="acceleration"`` instead holds the acceleration ``aba(q_k, dq_k, tau_k)`` of the
step's start over the whole step and integrates it exactly (eq. (1)): Section IV's
assumption that a constant torque gives an approximately constant acceleration, made exact.
Comparing both holds separates the effect of that assumption from the bounds themselves.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class SubSteps:
    """The motion over one control step, sampled at its sub-steps.

    Attributes:
        q: Positions at the ``n_substeps + 1`` sub-step instants (first: the step's start).
        dq: Velocities at the same instants.
        ddq: Per sub-step, the constant acceleration reproducing it (module docstring),
            shape ``(n_substeps, n)``.
    """

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


class TorqueSimulator:
    """Zero-order-hold torque simulation of a ``pinocchio.Model`` (module docstring).

    Args:
        model: The robot, with ``nq == nv``.
        dt: Control time step [s] over which each torque is held.
        n_substeps: Runge-Kutta steps (or samples of the parabola) per control step.
        hold: ``"torque"`` (the physical zero-order hold, RK4) or ``"acceleration"`` (the
            initial acceleration held, Section IV's approximation).
    """

    HOLDS = ("torque", "acceleration")

    def __init__(
        self, model: pin.Model, dt: float, n_substeps: int = 10, hold: str = "torque"
    ) -> None:
        if model.nq != model.nv:
            raise ValueError(f"TorqueSimulator needs nq == nv, got nq={model.nq}, nv={model.nv}")
        if not dt > 0.0 or n_substeps < 1:
            raise ValueError(f"need dt > 0 and n_substeps >= 1, got {dt}, {n_substeps}")
        if hold not in self.HOLDS:
            raise ValueError(f"hold must be one of {self.HOLDS}, got {hold!r}")
        self.hold = hold
        self.model = model
        self.data = model.createData()
        self.dt = float(dt)
        self.n_substeps = int(n_substeps)
        self.h = self.dt / self.n_substeps

    def acceleration(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Forward dynamics ``M(q)^-1 (tau - h(q, dq))`` (articulated-body algorithm)."""
        return pin.aba(self.model, self.data, q, dq, tau).copy()

    def step(self, q, dq, tau) -> SubSteps:
        """Integrate one control step with the torque ``tau`` (or its acceleration) held."""
        q = np.array(q, dtype=float)
        dq = np.array(dq, dtype=float)
        tau = np.asarray(tau, dtype=float)
        if self.hold == "acceleration":
            return self._acceleration_step(q, dq, self.acceleration(q, dq, tau))
        h = self.h
        qs = np.empty((self.n_substeps + 1, q.size))
        dqs = np.empty_like(qs)
        qs[0], dqs[0] = q, dq
        aba = self.acceleration
        for k in range(self.n_substeps):
            a1 = aba(q, dq, tau)
            a2 = aba(q + 0.5 * h * dq, dq + 0.5 * h * a1, tau)
            a3 = aba(q + 0.5 * h * dq + 0.25 * h * h * a1, dq + 0.5 * h * a2, tau)
            a4 = aba(q + h * dq + 0.5 * h * h * a2, dq + h * a3, tau)
            q = q + h * dq + (h * h / 6.0) * (a1 + a2 + a3)
            dq = dq + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            qs[k + 1], dqs[k + 1] = q, dq
        ddqs = 2.0 * (qs[1:] - qs[:-1] - h * dqs[:-1]) / (h * h)
        return SubSteps(qs, dqs, ddqs)

    def _acceleration_step(self, q, dq, ddq) -> SubSteps:
        """Eq. (1) sampled at the sub-steps: exact for the held acceleration ``ddq``."""
        t = self.h * np.arange(self.n_substeps + 1)[:, None]
        qs = q + t * dq + 0.5 * t * t * ddq
        dqs = dq + t * ddq
        return SubSteps(qs, dqs, np.broadcast_to(ddq, (self.n_substeps, q.size)).copy())


@dataclass(frozen=True)
class TorqueTrajectory:
    """A closed-loop torque simulation.

    Attributes:
        t: Control instants ``k dt``, shape ``(n_steps + 1,)``.
        q: Positions at the control instants, shape ``(n_steps + 1, n)``.
        dq: Velocities at the control instants.
        tau: Torque held over each step, shape ``(n_steps, n)``.
        t_sub: Sub-step instants, shape ``(n_steps n_substeps + 1,)``.
        q_sub: Positions at the sub-step instants.
        dq_sub: Velocities at the sub-step instants.
        ddq_sub: Constant acceleration of each sub-step, shape ``(n_steps n_substeps, n)``.
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    t_sub: np.ndarray
    q_sub: np.ndarray
    dq_sub: np.ndarray
    ddq_sub: np.ndarray

    @property
    def h(self) -> float:
        """Sub-step duration [s]."""
        return float(self.t_sub[1] - self.t_sub[0])


def rollout(
    simulator: TorqueSimulator,
    policy: Callable[[np.ndarray, np.ndarray], np.ndarray],
    q0,
    dq0,
    n_steps: int,
) -> TorqueTrajectory:
    """Run ``policy(q, dq) -> tau`` in closed loop for ``n_steps`` control steps."""
    n, m = simulator.model.nv, simulator.n_substeps
    q = np.empty((n_steps + 1, n))
    dq = np.empty_like(q)
    tau = np.empty((n_steps, n))
    q_sub = np.empty((n_steps * m + 1, n))
    dq_sub = np.empty_like(q_sub)
    ddq_sub = np.empty((n_steps * m, n))
    q[0], dq[0] = q0, dq0
    q_sub[0], dq_sub[0] = q0, dq0
    for k in range(n_steps):
        tau[k] = policy(q[k], dq[k])
        sub = simulator.step(q[k], dq[k], tau[k])
        rows = slice(k * m + 1, (k + 1) * m + 1)
        q_sub[rows], dq_sub[rows] = sub.q[1:], sub.dq[1:]
        ddq_sub[k * m : (k + 1) * m] = sub.ddq
        q[k + 1], dq[k + 1] = sub.q[-1], sub.dq[-1]
    return TorqueTrajectory(
        t=simulator.dt * np.arange(n_steps + 1),
        q=q,
        dq=dq,
        tau=tau,
        t_sub=simulator.h * np.arange(n_steps * m + 1),
        q_sub=q_sub,
        dq_sub=dq_sub,
        ddq_sub=ddq_sub,
    )
