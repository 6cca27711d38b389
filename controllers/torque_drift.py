"""Drift of the joint acceleration while a torque is held: the error ``E`` of the robust bounds.

A torque controller holds ``tau`` over each control step ``dt``. The acceleration it commands
is ``ddq_0 = M(q_0)^-1 (tau - h(q_0, dq_0))`` (the QP (33) enforces ``tau = M ddq + h``), but
the applied acceleration ``ddq(t) = M(q(t))^-1 (tau - h(q(t), dq(t)))`` of the forward
dynamics (30) drifts as the state moves. The robust bounds see this as an acceleration error
``e(t) = ddq(t) - ddq_0`` and need a bound ``|e_i(t)| <= E_i`` over ``t in [0, dt]``.

First order (the jerk of a held torque). Differentiating ``tau = RNEA(q, dq, ddq)`` along
the motion with ``tau`` constant gives

    d/dt ddq = -M^-1 (dRNEA/dq dq + dRNEA/ddq ddq) = c(q, dq) + D(q, dq) ddq,
    c = -M^-1 (dRNEA/dq)(q, dq, 0) dq,        D = -M^-1 (dM/dt + dRNEA/ddq),

affine in the acceleration because ``RNEA`` is affine in it (``dRNEA/dq`` adds
``(dM/dq dq) ddq = dM/dt ddq`` to its value at zero acceleration; ``dM/dt = C + C^T`` with
pinocchio's Coriolis matrix). The same quantity is ``ddq_dq dq + ddq_dv ddq`` of
``pinocchio.computeABADerivatives``, which the tests use as an independent check. ``D`` is
linear in ``dq``: at rest the first-order drift vanishes. Over the acceleration box
``[ddq_lb, ddq_ub]`` the worst case is exact and closed form, per joint,

    J_i(q, dq) = max over the box of |c_i + sum_k D_ik a_k|
               = max(c_i + sum_k max(D_ik lb_k, D_ik ub_k), -c_i - sum_k min(D_ik lb_k, D_ik ub_k)).

Whole step (conservative). ``e_i(t) = t j_i(0) + r_i(t)``, where the remainder ``r`` is of
second order (``|r_i(t)| <= t^2/2 max |d^2/dt^2 ddq_i|``). Hence

    |e_i(t)| <= dt J_i(q_0, dq_0) + R_i,      R_i >= max over the step of |r_i(t)|,     (*)

for every command in the box. ``R`` is estimated like Algorithm 4: states uniform in the
position and velocity box (:func:`core.torque.sample_states`), commands uniform in the
acceleration box, the held-torque dynamics integrated over ``dt`` (RK4 on
``pinocchio.aba``, :class:`~controllers.dynamics_simulation.TorqueSimulator`) and
``r_i(t)`` read at the sub-steps; ``R`` is :data:`INFLATION` times the largest sample.
The factor covers what sampling misses (unsampled states and commands, the instants between
sub-steps). On the Baxter arm of Fig. 5 the largest sampled remainder grows by at most 1.4x
from 20 000 to 80 000 samples, or from one seed to another, and the integrated drift of
fresh samples stays below 0.7 of the bound (*); the tests check (*) on fresh samples
against an independent integration. Two uses:

* per step (:class:`HeldTorqueDrift`): ``E(q, dq) = dt J(q, dq) + R`` at the current state,
  over every acceleration the controller can command (the box, which contains the bounds
  it gives the QP). Exact in its first-order part; small where the arm moves slowly;
* offline, per joint (:class:`DriftEstimate`): ``E = dt max_samples J + R``, a single
  worst case over the whole box, the first-order maximum also inflated by
  :data:`INFLATION`. On Baxter it exceeds the braking capability of several joints
  (their robust kernel is empty); it is reported, the scenario uses the per-step bound.

Sampling is reproducible by index, as in Algorithm 4: state ``i`` is sample ``i`` of
:func:`core.torque.sample_states` with ``seed``; its command consumes the ``n`` uniform
doubles number ``n i`` to ``n (i + 1) - 1`` of ``PCG64(seed + 1)``. Samples are processed in
chunks of :data:`CHUNK_SIZE`; the result does not depend on it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from core.torque import sample_states

from .dynamics_simulation import TorqueSimulator
from .torque_bounds_cache import array_text, cached_arrays, settings_key

#: Factor applied to sampled maxima (module docstring).
INFLATION = 2.0
#: RK4 sub-steps of the integrated check (those of the Fig. 5 simulator).
N_SUBSTEPS = 10
#: Samples per chunk.
CHUNK_SIZE = 1024


def _symmetric(upper: np.ndarray) -> np.ndarray:
    """A symmetric matrix from pinocchio's upper triangle (crba, computeMinverse)."""
    return np.triu(upper) + np.triu(upper, 1).T


def jerk_terms(model: pin.Model, data: pin.Data, q, dq) -> tuple[np.ndarray, np.ndarray]:
    """``(c, D)`` with ``d/dt ddq = c + D ddq`` when the torque is held (module docstring)."""
    q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    dtau_dq, dtau_dv, _ = pin.computeRNEADerivatives(model, data, q, dq, np.zeros(model.nv))
    dtau_dq, dtau_dv = dtau_dq.copy(), dtau_dv.copy()
    coriolis = pin.computeCoriolisMatrix(model, data, q, dq).copy()
    inverse = _symmetric(pin.computeMinverse(model, data, q))
    return -inverse @ (dtau_dq @ dq), -inverse @ (coriolis + coriolis.T + dtau_dv)


def box_jerk(c, D, ddq_lb, ddq_ub) -> np.ndarray:
    """``J_i = max |c_i + (D a)_i|`` over the box ``ddq_lb <= a <= ddq_ub`` (exact)."""
    low, high = D * ddq_lb, D * ddq_ub
    return np.maximum(
        c + np.maximum(low, high).sum(axis=-1), -c - np.minimum(low, high).sum(axis=-1)
    )


def sample_commands(start: int, count: int, seed: int, ddq_lb, ddq_ub) -> np.ndarray:
    """Commands ``start`` to ``start + count - 1``, uniform in the box (module docstring)."""
    ddq_lb, ddq_ub = np.asarray(ddq_lb, dtype=float), np.asarray(ddq_ub, dtype=float)
    bit_generator = np.random.PCG64(seed + 1)
    bit_generator.advance(ddq_lb.size * start)
    u = np.random.Generator(bit_generator).random((count, ddq_lb.size))
    return ddq_lb + (ddq_ub - ddq_lb) * u


@dataclass(frozen=True)
class StepDrift:
    """The integrated drift of one held-torque step, per joint.

    Attributes:
        drift: ``max_t |ddq(t) - ddq_0|`` over the sub-step instants.
        first_order: ``dt |j(0)|``, the first-order estimate for this command.
        remainder: ``max_t |ddq(t) - ddq_0 - t j(0)|``, the second-order remainder.
    """

    drift: np.ndarray
    first_order: np.ndarray
    remainder: np.ndarray


def integrated_drift(simulator: TorqueSimulator, q, dq, ddq) -> StepDrift:
    """Hold the torque that commands ``ddq`` at ``(q, dq)`` for one step; measure the drift."""
    model, data = simulator.model, simulator.data
    tau = pin.rnea(model, data, q, dq, ddq).copy()
    c, D = jerk_terms(model, data, q, dq)
    jerk = c + D @ ddq
    sub = simulator.step(q, dq, tau)
    t = simulator.h * np.arange(1, simulator.n_substeps + 1)[:, None]
    ddq_t = np.array(
        [simulator.acceleration(qt, vt, tau) for qt, vt in zip(sub.q[1:], sub.dq[1:], strict=True)]
    )
    error = ddq_t - ddq
    return StepDrift(
        drift=np.abs(error).max(axis=0),
        first_order=simulator.dt * np.abs(jerk),
        remainder=np.abs(error - t * jerk).max(axis=0),
    )


def _chunk(simulator, start, count, seed, ddq_lb, ddq_ub):
    """Per joint over one chunk: the largest box jerk ``J`` and the largest remainder."""
    model, data = simulator.model, simulator.data
    q, dq = sample_states(model, start, count, seed)
    commands = sample_commands(start, count, seed, ddq_lb, ddq_ub)
    jerk = np.zeros(model.nv)
    remainder = np.zeros(model.nv)
    for i in range(count):
        jerk = np.maximum(jerk, box_jerk(*jerk_terms(model, data, q[i], dq[i]), ddq_lb, ddq_ub))
        step = integrated_drift(simulator, q[i], dq[i], commands[i])
        remainder = np.maximum(remainder, step.remainder)
    return jerk, remainder


@dataclass(frozen=True, eq=False)
class DriftEstimate:
    """Sampled drift bounds of a held torque over a state and acceleration box.

    Attributes:
        dt: Duration of the hold (the control step) [s].
        ddq_lb: Lower end of the acceleration box the commands lie in.
        ddq_ub: Upper end.
        max_box_jerk: Per joint, the largest sampled ``J`` [rad/s^3].
        max_remainder: Per joint, the largest sampled second-order remainder [rad/s^2].
        n_samples: Sampled states (each with one command).
        seed: Seed of the samplers.
        seconds: Wall time of the estimate.
    """

    dt: float
    ddq_lb: np.ndarray
    ddq_ub: np.ndarray
    max_box_jerk: np.ndarray
    max_remainder: np.ndarray
    n_samples: int
    seed: int
    seconds: float

    @property
    def remainder_bound(self) -> np.ndarray:
        """``R = INFLATION * max_remainder``, the second-order term of (*)."""
        return INFLATION * self.max_remainder

    @property
    def first_order(self) -> np.ndarray:
        """``dt max J``: the uninflated first-order box-wide worst case [rad/s^2]."""
        return self.dt * self.max_box_jerk

    @property
    def offline_bound(self) -> np.ndarray:
        """Box-wide per-joint ``E = INFLATION dt max J + R`` [rad/s^2]."""
        return INFLATION * self.first_order + self.remainder_bound


def estimate_drift(
    model: pin.Model, ddq_lb, ddq_ub, dt: float, n_samples: int, seed: int = 0
) -> DriftEstimate:
    """Sample the first-order box jerk and the integrated remainder (module docstring)."""
    began = time.perf_counter()
    if n_samples <= 0:
        raise ValueError(f"n_samples must be positive, got {n_samples}")
    ddq_lb, ddq_ub = (np.broadcast_to(np.asarray(x, float), (model.nv,)) for x in (ddq_lb, ddq_ub))
    if not np.all(ddq_lb < ddq_ub):
        raise ValueError(f"the acceleration box is empty: {ddq_lb} > {ddq_ub}")
    simulator = TorqueSimulator(model, dt, N_SUBSTEPS)
    results = [
        _chunk(simulator, start, min(CHUNK_SIZE, n_samples - start), seed, ddq_lb, ddq_ub)
        for start in range(0, n_samples, CHUNK_SIZE)
    ]
    jerk, remainder = (np.max(column, axis=0) for column in zip(*results, strict=True))
    return DriftEstimate(
        float(dt),
        ddq_lb.copy(),
        ddq_ub.copy(),
        jerk,
        remainder,
        int(n_samples),
        int(seed),
        time.perf_counter() - began,
    )


_ARRAYS = ("ddq_lb", "ddq_ub", "max_box_jerk", "max_remainder")


def cached_drift_estimate(
    model: pin.Model, ddq_lb, ddq_ub, dt: float, n_samples: int, seed: int = 0, cache_dir=None
) -> tuple[DriftEstimate, bool]:
    """:func:`estimate_drift` through the on-disk cache of :mod:`torque_bounds_cache`."""
    key = settings_key(
        model,
        "drift",
        f"box={array_text(ddq_lb)},{array_text(ddq_ub)}",
        f"dt={array_text(dt)}",
        f"n={int(n_samples)}",
        f"seed={int(seed)}",
        f"substeps={N_SUBSTEPS}",
    )

    def compute() -> dict[str, np.ndarray]:
        estimate = estimate_drift(model, ddq_lb, ddq_ub, dt, n_samples, seed)
        fields = {name: getattr(estimate, name) for name in _ARRAYS}
        return {**fields, "seconds": np.asarray(estimate.seconds)}

    fields, hit = cached_arrays("drift", key, compute, cache_dir)
    estimate = DriftEstimate(
        float(dt),
        **{name: fields[name] for name in _ARRAYS},
        n_samples=int(n_samples),
        seed=int(seed),
        seconds=float(fields["seconds"]),
    )
    return estimate, hit


class HeldTorqueDrift:
    """Per-step drift bound ``E(q, dq) = dt J(q, dq) + R`` of (*) (module docstring).

    Args:
        model: The robot.
        estimate: The sampled estimate providing ``dt``, the acceleration box and ``R``.
    """

    def __init__(self, model: pin.Model, estimate: DriftEstimate) -> None:
        self.model = model
        self.data = model.createData()
        self.estimate = estimate

    def __call__(self, q, dq) -> np.ndarray:
        """``E`` per joint [rad/s^2] for any command in the box, held from ``(q, dq)``."""
        estimate = self.estimate
        c, D = jerk_terms(self.model, self.data, q, dq)
        jerk = box_jerk(c, D, estimate.ddq_lb, estimate.ddq_ub)
        return estimate.dt * jerk + estimate.remainder_bound
