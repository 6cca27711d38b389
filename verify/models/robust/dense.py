"""Robust dense-time oracle: robust problem (12) by simulating error profiles over the step.

**The model it checks.** A command ``a`` at the measured state ``(q, dq)`` is admissible
iff for every true state of the box ``[q - eq, q + eq] x [dq - edq, dq + edq]`` (its four
corners) and every error profile ``e`` of :func:`error_profiles` the step with acceleration
``a + e(t)`` stays in ``F`` (3) for all ``t in [0, dt]`` and its true end state lies in the
robust continuous-time kernel: ``Vc`` (8)-(10) with the braking capability ``ddq_max - E``
on both sides, written here from (8)-(9) and not taken from :mod:`core`.

That kernel contains every state from which some causal policy survives all errors (such a
policy survives in particular ``e = +E`` for ever, under which every command decelerates by
at most ``ddq_max - E``, so (8) with that capability is necessary; the lower side mirrors):
the oracle's interval contains the true robust one (an outer estimate, like the horizon
oracles' outer values), and equals it where the robust kernel of the discrete-time controller
is that continuous-time set (the analogue of ``V = Vc`` under (11)), which the horizon
oracles' closed bracket tests.

**Profiles.** By (5) with the error, the position and velocity offsets are
``D(t) = int_0^t (t - s) e(s) ds`` and ``V(t) = int_0^t e(s) ds``, monotone in ``e``, so the
constants ``+-E`` are the worst profiles for every constraint of each side, and the other
members of the family (ramps, piecewise constants switching at a quarter, half and three
quarters of the step, and a three-piece bang-bang) never bind: the family checks that claim
instead of assuming it. Each profile is piecewise linear and integrated exactly.

**Tolerance.** Every constraint is monotone in ``a`` for each corner and profile, so the
admissible set is an interval and :class:`~verify.oracles.dense_time.DenseTimeOracle`'s grid
plus bisection applies unchanged. Only the position is sampled, at the same geometric times;
its second derivative is ``a + e(t)``, at most ``ddq_max + E`` in size, so the chord argument
of the nominal oracle gives ``U <= U_sampled <= U + (ddq_max + E) (r - 1)^2 / (4 r)``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from verify.models.robust.horizon import robust_braking
from verify.models.robust.keys import StateErrors
from verify.oracles.base import Tolerance
from verify.oracles.dense_time import (
    BISECTION_TOL,
    FIRST_SAMPLE,
    N_GRID,
    N_SAMPLES,
    DenseTimeOracle,
    braking_speed,
)
from verify.sets.definition import ParameterSet


@dataclass(frozen=True)
class ErrorProfile:
    """A piecewise-linear error ``e(t)`` on ``[0, dt]``: knots ``(t_k, e_k)``, jumps allowed.

    Consecutive knots with equal times are a jump; between knots ``e`` is linear.
    """

    name: str
    knots: tuple[tuple[float, float], ...]

    def offsets(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(D(t), V(t))``: the position and velocity the error has added by time ``t``.

        A piece ``e = e0 + k (s - s0)`` on ``[s0, s0 + w]`` adds, with ``tau = t - s0`` and
        ``u = clip(tau, 0, w)``, ``int_0^u (tau - x)(e0 + k x) dx`` to ``D`` and
        ``e0 u + k u^2 / 2`` to ``V``.
        """
        d, v = np.zeros_like(t), np.zeros_like(t)
        for (s0, e0), (s1, e1) in itertools.pairwise(self.knots):
            if s1 <= s0:  # a jump
                continue
            k = (e1 - e0) / (s1 - s0)
            tau = t - s0
            u = np.clip(tau, 0.0, s1 - s0)
            d += e0 * (tau * u - u * u / 2) + k * (tau * u * u / 2 - u**3 / 3)
            v += e0 * u + k * u * u / 2
        return d, v


def error_profiles(ddq: float, dt: float) -> tuple[ErrorProfile, ...]:
    """The family checked: constants, ramps and piecewise constants within ``[-E, E]``, with
    ``E = ddq`` (:attr:`StateErrors.ddq`)."""
    e, h = ddq, dt
    if e == 0.0:
        return (ErrorProfile("zero", ((0.0, 0.0), (h, 0.0))),)
    family = []
    for sign in (1.0, -1.0):
        c = sign * e
        family.append(ErrorProfile(f"constant {c:+g}", ((0.0, c), (h, c))))
        family.append(ErrorProfile(f"ramp {-c:+g} to {c:+g}", ((0.0, -c), (h, c))))
        for f in (0.25, 0.5, 0.75):
            family.append(
                ErrorProfile(
                    f"{c:+g} then {-c:+g} at {f:g} dt", ((0.0, c), (f * h, c), (f * h, -c), (h, -c))
                )
            )
        third = ((0.0, c), (h / 3, c), (h / 3, -c), (2 * h / 3, -c), (2 * h / 3, c), (h, c))
        family.append(ErrorProfile(f"{c:+g}, {-c:+g}, {c:+g} in thirds", third))
    return tuple(family)


class RobustDenseTimeOracle(DenseTimeOracle):
    """Robust (12) over the state box and :func:`error_profiles`, sampled and bisected.

    ``errors`` default to those of the parameter set (:meth:`StateErrors.of`).
    """

    name = "robust_dense"

    def __init__(
        self,
        params: ParameterSet,
        errors: StateErrors | None = None,
        n_samples: int = N_SAMPLES,
        first_sample: float = FIRST_SAMPLE,
        n_grid: int = N_GRID,
    ) -> None:
        super().__init__(params, n_samples, first_sample, n_grid)
        errors = StateErrors.of(params) if errors is None else errors
        self.errors = errors
        self.braking = robust_braking(params, errors)
        self.profiles = error_profiles(errors.ddq, params.dt)
        at = np.append(self.times, params.dt)  # the samples, then the end of the step
        self._offsets = [profile.offsets(at) for profile in self.profiles]
        spread = sorted(
            {(sq * errors.q, sv * errors.dq) for sq, sv in itertools.product((-1.0, 1.0), repeat=2)}
        )
        self.corners = tuple(spread)

    def tolerance(self) -> Tolerance:
        ddq, e, r = self.params.ddq_max, self.errors.ddq, self.ratio
        sampling = (ddq + e) * (r - 1.0) ** 2 / (4.0 * r)
        bisection = 2.0 * BISECTION_TOL * ddq
        return Tolerance(
            sampling + bisection,
            f"geometric position samples with ratio r = {r:.6g}: the second derivative of the "
            f"position is a + e(t), at most ddq_max + E = {ddq + e:g} in size, so the sampled "
            f"bounds exceed those of the robust (12) by at most (ddq_max + E) (r - 1)^2 / (4 r) "
            f"= {sampling:.3g} (chord error over the sensitivity t^2 / 2 at the binding time), "
            f"plus two bisection brackets, {bisection:.3g}; velocities, the robust kernel and "
            "the acceleration limits are checked exactly, every profile integrated in closed "
            "form.",
        )

    def _sides(self, q: float, dq: float, a) -> tuple[np.ndarray, np.ndarray]:
        """Whether the robust upper-side and lower-side constraints hold at ``a``."""
        limits, h, b = self.params.limits, self.params.dt, self.braking
        q_min, q_max, dq_max = limits.q_min[0], limits.q_max[0], limits.dq_max[0]
        a = np.asarray(a, dtype=float)
        t = self.times
        upper = np.ones(a.shape, dtype=bool)
        lower = np.ones(a.shape, dtype=bool)
        for (dq_off, dv_off), (d, v) in itertools.product(self.corners, self._offsets):
            qc, vc = q + dq_off, dq + dv_off
            # Positions by (5) plus the profile's offsets, as margins to the limits.
            travel = t * vc + 0.5 * t * t * a[..., None] + d[:-1]
            end = h * vc + 0.5 * h * h * a + d[-1]
            dq_1 = vc + h * a + v[-1]
            room_up, room_lo = q_max - qc - end, qc + end - q_min
            upper &= (
                (qc <= q_max)
                & (vc <= dq_max)
                & (travel.max(axis=-1) <= q_max - qc)
                & (dq_1 <= dq_max)
                & (dq_1 <= braking_speed(b, room_up))  # (8), braking b
            )
            lower &= (
                (qc >= q_min)
                & (vc >= -dq_max)
                & (travel.min(axis=-1) >= q_min - qc)
                & (dq_1 >= -dq_max)
                & (dq_1 >= -braking_speed(b, room_lo))  # (9), braking b
            )
        return upper, lower
