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

Whole step. ``e_i(t) = t j_i(0) + r_i(t)``, where the remainder ``r`` is of second order
(``|r_i(t)| <= t^2/2 max |d^2/dt^2 ddq_i|``). Hence

    |e_i(t)| <= dt J_i(q_0, dq_0) + R_i,      R_i >= max over the step of |r_i(t)|,     (*)

claimed on the box of the steps the controller of Fig. 5 can take: positions within the model's
limits, initial velocities within those of the speed band (below), commands ``ddq`` within the
acceleration box, **and** the torque ``tau = rnea(q, dq, ddq)`` that commands them within the
torque limits ``|tau| <= tau_max`` of the QP (33). The first-order part holds on the whole box;
the remainder's claim only within the torque limits: outside them, where the QP never commands,
an independent search found ``|r_i| = 1.047 R_i`` at ``right_e0``. ``R`` is **estimated and
searched, not proved**: the largest remainder an adversarial search finds, per speed band
(below) (:mod:`controllers.robust.drift_search`: corner-biased random points of the position,
velocity and command boxes, then Nelder-Mead on each joint's remainder from its best points),
each point's held-torque step integrated over ``dt`` (RK4 on ``pinocchio.aba``,
:class:`~controllers.dynamics_simulation.TorqueSimulator`) and ``r_i(t)`` read at the
sub-steps, times the margin :data:`MARGIN`. The search runs over the box without the torque
limits, a superset of the claimed one; the claim on the torque-limited box is tested by a
search confined to it (``tests/verify/test_drift_study.py``). The margin covers what the search
misses (its maximum is a lower estimate) and the instants between sub-steps; an estimate of a
small budget (the ``--quick`` scenario's) is a smoke test, not a bound (``docs/drift.md``).
Uniform sampling, as in Algorithm 4, is not enough here: the remainder is largest at extreme
velocities and commands, and on the Baxter arm of Fig. 5 the search finds remainders 2.0 to 5.0
times the largest of 20 000 uniform samples. ``python -m verify study drift`` checks the bound
with an independent search (another seed, the objective ``drift / E`` itself, the worst points
re-integrated by an adaptive solver) and reports the worst ratio per joint. A proof would need
bounds on the second derivatives of ``aba`` over the step's reachable box, which this module
does not attempt.

Speed bands. Below a third of the velocity limits the remainder is dominated by the
commands, not the speed, and is about 40 % of its box-wide maximum on Baxter. ``R`` is
therefore searched once per band of :data:`SPEED_BANDS`: band ``s`` restricts the *initial*
velocities to ``|dq_i| <= s dq_max_i`` (the positions and commands keep their whole boxes),
and a step from ``(q, dq)`` uses the ``R`` of the smallest band containing ``dq``. The last
band is the whole box. Two uses:

* per step (:class:`HeldTorqueDrift`): ``E(q, dq) = dt J(q, dq) + R`` at the current state,
  over every acceleration the controller can command (the box, which contains the bounds
  it gives the QP, within the torque limits of (33)). Exact in its first-order part; small
  where the arm moves slowly;
* offline, per joint (:class:`DriftEstimate`): ``E = dt max J + R``, a single worst case
  over the whole box, the first-order maximum (over the random points of the search) also
  times :data:`MARGIN`. On Baxter it exceeds the braking capability of several joints
  (their robust kernel is empty); it is reported, the scenario uses the per-step bound.

The search is reproducible: its points depend only on the seed and their index.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..dynamics_simulation import TorqueSimulator
from ..torque_bounds_cache import array_text, cached_arrays, settings_key
from .drift_search import SearchBudget, corner_biased_points, search

#: Factor applied to the searched maxima (module docstring).
MARGIN = 1.5
#: Initial-speed bands of ``R``, fractions of the velocity limits; the last is the whole box.
SPEED_BANDS = (0.3, 1.0)
#: RK4 sub-steps of the integrated check (those of the Fig. 5 simulator).
N_SUBSTEPS = 10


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


def drift_box(
    model: pin.Model, ddq_lb, ddq_ub, speed: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """The box of ``x = (q, dq, ddq)``: the model's position limits, ``speed`` times its
    velocity limits and the acceleration box of the commands, ``(lower, upper)``, ``3 nv``."""
    ddq_lb, ddq_ub = (np.broadcast_to(np.asarray(x, float), (model.nv,)) for x in (ddq_lb, ddq_ub))
    if not np.all(ddq_lb < ddq_ub):
        raise ValueError(f"the acceleration box is empty: {ddq_lb} > {ddq_ub}")
    velocity = speed * np.asarray(model.velocityLimit, dtype=float)
    lower = np.concatenate([model.lowerPositionLimit, -velocity, ddq_lb])
    upper = np.concatenate([model.upperPositionLimit, velocity, ddq_ub])
    return lower, upper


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


@dataclass(frozen=True, eq=False)
class DriftEstimate:
    """Searched drift bounds of a held torque over a state and acceleration box.

    Attributes:
        dt: Duration of the hold (the control step) [s].
        ddq_lb: Lower end of the acceleration box the commands lie in.
        ddq_ub: Upper end.
        dq_max: The velocity limits the speed bands are fractions of.
        max_box_jerk: Per joint, the largest ``J`` over the search's random points [rad/s^3].
        max_remainder: ``(bands, nv)``, per speed band of :data:`SPEED_BANDS` and joint, the
            largest second-order remainder found [rad/s^2].
        worst: ``(bands, nv, 3 nv)``, the ``(q, dq, ddq)`` of each ``max_remainder``.
        budget: The search's budget (per band).
        evaluations: Held-torque steps integrated by the searches.
        seed: Seed of the search.
        seconds: Wall time of the estimate.
    """

    dt: float
    ddq_lb: np.ndarray
    ddq_ub: np.ndarray
    dq_max: np.ndarray
    max_box_jerk: np.ndarray
    max_remainder: np.ndarray
    worst: np.ndarray
    budget: SearchBudget
    evaluations: int
    seed: int
    seconds: float

    @property
    def remainder_bounds(self) -> np.ndarray:
        """``(bands, nv)``: ``R = MARGIN * max_remainder`` per speed band."""
        return MARGIN * self.max_remainder

    @property
    def remainder_bound(self) -> np.ndarray:
        """``R`` over the whole box (the last band), the second-order term of (*)."""
        return self.remainder_bounds[-1]

    def remainder_at(self, dq) -> np.ndarray:
        """``R`` for a step from velocities ``dq``: the smallest band that contains them."""
        speed = float(np.max(np.abs(np.asarray(dq, dtype=float)) / self.dq_max))
        band = next((k for k, s in enumerate(SPEED_BANDS) if speed <= s), len(SPEED_BANDS) - 1)
        return self.remainder_bounds[band]

    @property
    def first_order(self) -> np.ndarray:
        """``dt max J``: the first-order box-wide worst case found [rad/s^2]."""
        return self.dt * self.max_box_jerk

    @property
    def offline_bound(self) -> np.ndarray:
        """Box-wide per-joint ``E = MARGIN dt max J + R`` [rad/s^2]."""
        return MARGIN * self.first_order + self.remainder_bound


def estimate_drift(
    model: pin.Model, ddq_lb, ddq_ub, dt: float, budget: SearchBudget, seed: int = 0
) -> DriftEstimate:
    """Search the largest remainder per speed band and the box jerk (module docstring)."""
    began = time.perf_counter()
    lower, upper = drift_box(model, ddq_lb, ddq_ub)
    simulator = TorqueSimulator(model, dt, N_SUBSTEPS)
    n = model.nv

    def remainder(x: np.ndarray) -> np.ndarray:
        return integrated_drift(simulator, x[:n], x[n : 2 * n], x[2 * n :]).remainder

    found = [
        search(remainder, *drift_box(model, ddq_lb, ddq_ub, speed), budget, seed)
        for speed in SPEED_BANDS
    ]
    values, arguments = np.array([f.values for f in found]), np.array([f.arguments for f in found])
    for k in range(1, len(SPEED_BANDS)):  # a band contains the smaller ones
        smaller = values[k - 1] > values[k]
        values[k, smaller], arguments[k, smaller] = (
            values[k - 1, smaller],
            arguments[k - 1, smaller],
        )
    data, box = model.createData(), (lower[2 * n :], upper[2 * n :])
    jerk = np.zeros(n)
    for x in corner_biased_points(lower, upper, budget.points, seed):
        jerk = np.maximum(jerk, box_jerk(*jerk_terms(model, data, x[:n], x[n : 2 * n]), *box))
    return DriftEstimate(
        float(dt),
        box[0].copy(),
        box[1].copy(),
        upper[n : 2 * n].copy(),
        jerk,
        values,
        arguments,
        budget,
        sum(f.evaluations for f in found),
        int(seed),
        time.perf_counter() - began,
    )


_ARRAYS = ("ddq_lb", "ddq_ub", "dq_max", "max_box_jerk", "max_remainder", "worst")


def cached_drift_estimate(
    model: pin.Model,
    ddq_lb,
    ddq_ub,
    dt: float,
    budget: SearchBudget,
    seed: int = 0,
    cache_dir=None,
) -> tuple[DriftEstimate, bool]:
    """:func:`estimate_drift` through the on-disk cache of :mod:`torque_bounds_cache`."""
    key = settings_key(
        model,
        "drift-search",
        f"box={array_text(ddq_lb)},{array_text(ddq_ub)}",
        f"dt={array_text(dt)}",
        f"budget={budget.points},{budget.starts},{budget.evaluations}",
        f"seed={int(seed)}",
        f"substeps={N_SUBSTEPS}",
        f"speed_bands={array_text(SPEED_BANDS)}",
    )

    def compute() -> dict[str, np.ndarray]:
        estimate = estimate_drift(model, ddq_lb, ddq_ub, dt, budget, seed)
        fields = {name: getattr(estimate, name) for name in _ARRAYS}
        scalars = {"evaluations": estimate.evaluations, "seconds": estimate.seconds}
        return {**fields, **{name: np.asarray(value) for name, value in scalars.items()}}

    fields, hit = cached_arrays("drift", key, compute, cache_dir)
    estimate = DriftEstimate(
        float(dt),
        **{name: fields[name] for name in _ARRAYS},
        budget=budget,
        evaluations=int(fields["evaluations"]),
        seed=int(seed),
        seconds=float(fields["seconds"]),
    )
    return estimate, hit


class HeldTorqueDrift:
    """Per-step drift bound ``E(q, dq) = dt J(q, dq) + R`` of (*), ``R`` of the speed band of
    ``dq`` (module docstring).

    Args:
        model: The robot.
        estimate: The searched estimate providing ``dt``, the acceleration box and ``R``.
    """

    def __init__(self, model: pin.Model, estimate: DriftEstimate) -> None:
        self.model = model
        self.data = model.createData()
        self.estimate = estimate

    def __call__(self, q, dq) -> np.ndarray:
        """``E`` per joint [rad/s^2] for any command of the box within the torque limits, held
        from ``(q, dq)`` ((*) of the module docstring)."""
        estimate = self.estimate
        c, D = jerk_terms(self.model, self.data, q, dq)
        jerk = box_jerk(c, D, estimate.ddq_lb, estimate.ddq_ub)
        return estimate.dt * jerk + estimate.remainder_at(dq)
