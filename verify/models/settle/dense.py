"""Dense-time settle oracle: problem (12) with the settling set in place of ``Vc``.

The one-step problem of :mod:`verify.oracles.dense_time` (step 0's position sampled at
geometric times, velocity and acceleration limits exact, each side bisected on its own
constraints), whose next state must lie in the *settling set*: the states from which the
joint can come to rest at a sample, inside its limits, without reversing
(``docs/settling_oracles.md``). Toward ``q_max`` from ``dq_1 = w > 0`` the stop that covers
the least distance brakes at ``-ddq_max`` while the velocity left exceeds one step's
``ddq_max dt`` and takes the rest in one last step: any stop ending at rest at a sample with
accelerations ``>= -ddq_max`` has velocities at the samples at least those of this one, and
positions at least its. So the upper-side condition is ``q_max - q_1 >= D(w)`` with ``D(w)``
the distance of that stop, computed here by simulating it step by step
(:func:`shortest_stop`), not by the closed form's formula; ``w <= 0`` heads away from
``q_max`` and meets it. Both ``q_max - q_1`` (decreasing) and ``D(w)`` (increasing) are
monotone in ``a``, so the sides keep the structure the base oracle bisects. The lower side
is the mirror. The stop stays within ``|dq| <= w <= dq_max``.

**Error bound.** The base oracle's sampling and bisection terms, plus the rounding of the
simulated distance: at most ``n`` steps (``n = ceil(dq_max / (ddq_max dt))``), each a few
roundings relative to the distance ``R`` covered (at most one braking distance
``dq_max^2 / (2 ddq_max)`` plus a step), so at most ``4 n eps R``; raising ``a_0`` by
``delta`` moves ``q_max - q_1 - D(w)`` by at least ``delta dt^2 / 2``, so that rounding
moves the bound by at most ``2 * 4 n eps R / dt^2``.
"""

from __future__ import annotations

import numpy as np

from verify.oracles.base import Tolerance
from verify.oracles.dense_time import DenseTimeOracle
from verify.sets.definition import full_braking_steps


def shortest_stop(w, brake: float, dt: float) -> np.ndarray:
    """The distance of the shortest stop ending at rest at a sample from velocity ``w >= 0``
    (elementwise): ``-brake`` while more than ``brake dt`` is left, the rest in one step."""
    v = np.maximum(np.asarray(w, dtype=float), 0.0)
    distance = np.zeros_like(v)
    drop = brake * dt
    while np.any(v > 0.0):
        step = np.minimum(v, drop)  # the velocity lost in this step
        distance += dt * (v - 0.5 * step)
        v = np.where(v > drop, v - drop, 0.0)
    return distance


class SettleDenseTimeOracle(DenseTimeOracle):
    """Problem (12) with the settling set, the position sampled (module docstring)."""

    name = "settle_dense"

    def next_state_sides(self, room_up, room_lo, dq_1) -> tuple[np.ndarray, np.ndarray]:
        """The next state in the settling set: ``room >= D(speed toward that limit)``, each
        side (module docstring)."""
        brake, dt = self.params.ddq_max, self.params.dt
        return (
            room_up >= shortest_stop(dq_1, brake, dt),
            room_lo >= shortest_stop(-dq_1, brake, dt),
        )

    def tolerance(self) -> Tolerance:
        base = super().tolerance()
        p = self.params
        n = full_braking_steps(p.dq_max, p.ddq_max, p.dt)
        reach = p.dq_max**2 / (2.0 * p.ddq_max) + p.dq_max * p.dt
        rounding = 2.0 * 4.0 * n * np.finfo(float).eps * reach / (p.dt * p.dt)
        return Tolerance(
            base.value + rounding,
            f"{base.justification} The next state must lie in the settling set: the shortest "
            f"stop at a sample is simulated over at most n = {n} steps, its rounding at most "
            f"4 n eps R with R = dq_max^2 / (2 ddq_max) + dq_max dt = {reach:.3g} rad, which "
            f"moves a bound by at most 2 * 4 n eps R / dt^2 = {rounding:.3g} (added).",
        )
