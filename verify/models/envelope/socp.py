"""Envelope horizon oracle: the jerk SOCP (Clarabel) with the velocity envelope at every sample.

:class:`~verify.models.jerk_limited.socp.JerkSocpHorizonOracle` (step units, settings,
retries, tolerance) plus, at the samples ``k = 1 .. N``, the envelope of
:mod:`verify.models.envelope.program`: ``|v_k| <= V - margin``, and per side the branch cone
(inner variant: the restriction) or the concave envelope of the clamped branch (outer
variant: the relaxation). Each cone ``w^2 <= 2 decel rho`` is the rotated cone
``||(2 w, x - y)||_2 <= x + y`` with ``x = min(rho / kappa, y)`` and ``y = 2 decel kappa = V -
margin + c``: the room capped where the branch reaches ``V`` (beyond it ``|v| <= V - margin``
implies the branch; the relaxation's tangent point lies below it), so both factors are at
most ``y``. Uncapped, with ``x = rho`` and ``y = 2 decel``, the factors differed by up to
1e6 in step units, and some "optimal" inner values were off by up to 4e-4 rad/s^2 at
gaps of 1e-11 (FR3-like joints, states riding the envelope). The frame's rooms ``r0`` and
the hull's ``slope`` and ``r_t - r0`` are DPP parameters, set per state from its frame
(mirrored or not), so the problems are compiled once.

Not an oracle of the campaign (the envelope model lists ``socp`` as not applicable): capped,
Clarabel still ends "almost solved" at the jerk settings on about a third of the envelope
states (docs/envelope_oracles.md, "SOCP"); where it solves it agrees with the closed form,
which ``tests/verify/test_envelope_oracles.py`` checks.
"""

from __future__ import annotations

import cvxpy as cp

from verify.models.envelope import program
from verify.models.envelope.keys import envelope
from verify.models.jerk_limited.socp import JERK_CLARABEL_OPTIONS, JerkSocpHorizonOracle
from verify.oracles.base import INFEASIBLE, OK

#: Further settings of the outer variant, tried after the jerk ones: its hull cones end
#: "almost solved" or in a numerical error at gaps of 1e-11 on some states, and a failed
#: outer solve would end the state's solves before the inner one. They solve at 1e-9 with the
#: jerk regularisation or at Clarabel's own settings (1e-8), less accurately: the outer value
#: is only the bracket's far end, never compared, and the inner variant keeps the jerk
#: settings (at these looser settings its values were off by up to 4e-4 rad/s^2 on boundary
#: states where Ipopt, the greedy reference and the closed form agree).
FALLBACK_OPTIONS: tuple[dict[str, float], ...] = (
    {**JERK_CLARABEL_OPTIONS, "tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9},
    {},
)


class EnvelopeSocpHorizonOracle(JerkSocpHorizonOracle):
    """The jerk-limited truncated problem with the envelope, by Clarabel (module docstring)."""

    name = "envelope_socp"

    def build(self) -> None:
        self.envelope = envelope(self.params)
        self.side_params = {
            side: {key: cp.Parameter(name=f"{key}_{side}") for key in ("r0", "slope", "t", "lift")}
            for side in program.ENVELOPE_SIDES
        }
        super().build()

    def _build(self, variant: str, sense) -> cp.Problem:
        jerk = super()._build(variant, sense)
        named = {v.name(): v for v in jerk.variables()}
        q, dq = named["q"], named["dq"]
        u, env = self.units, self.envelope
        decel = float(env.decel[0]) / u.acceleration
        c = program.branch_offset(env) / u.velocity
        speed = program.envelope_speed(env) / u.velocity
        constraints = [cp.abs(dq) <= speed]
        # w^2 <= (rho / kappa) (2 decel kappa): both factors reach speed + c at the room where
        # the branch meets V, so the cone is balanced where it can bind
        y = speed + c
        kappa = y / (2.0 * decel)
        for side, sign in program.ENVELOPE_SIDES.items():
            par = self.side_params[side]
            room = par["r0"] - sign * q
            w = cp.Variable(self.n_steps, name=f"w_{side}")
            if variant == "inner":  # the restriction: the branch, no clamp
                rho, lift = room, 0.0
            else:  # the relaxation: the concave envelope of the clamped branch
                sigma = cp.Variable(self.n_steps, nonneg=True, name=f"sigma_{side}")
                constraints += [sigma >= par["t"] + sign * q, sigma <= par["lift"]]
                rho, lift = room + sigma, par["slope"] * sigma
            # the room capped where the branch reaches V (beyond, |v| <= V - margin implies it)
            x = cp.Variable(self.n_steps, name=f"x_{side}")
            constraints += [w >= sign * dq + c + lift, x <= rho / kappa, x <= y]
            constraints.append(cp.SOC(x + y, cp.vstack([2.0 * w, x - y]), axis=0))
        problem = cp.Problem(jerk.objective, [*jerk.constraints, *constraints])
        assert problem.is_dcp(dpp=True), "the envelope truncated problem must be DPP"  # type: ignore[call-arg]
        return problem

    def _solve_one(self, variant: str, sense: str) -> tuple[float, str]:
        """The jerk attempts, then, for the outer variant, :data:`FALLBACK_OPTIONS`."""
        value, status = super()._solve_one(variant, sense)
        if variant == "inner" or status in (OK, INFEASIBLE):
            return value, status
        for options in FALLBACK_OPTIONS:
            value, again = self.attempt(variant, sense, options)
            if again in (OK, INFEASIBLE):
                return value, again
            status += f"; retried: {again}"
        return value, status

    def start(self, q: float, dq: float):
        """The jerk start, and the envelope's parameters of the state's frame."""
        begin = super().start(q, dq)
        if begin is not None:
            self.set_frame(begin[2])
        return begin

    def set_frame(self, mirrored: bool) -> None:
        """The rooms and hulls of the frame (:func:`verify.models.envelope.program.sides`), in
        the units of the programs."""
        u, span = self.units, self.params.q_max - self.params.q_min
        for name, side in program.sides(self.params, self.envelope, mirrored).items():
            h = program.hull(self.envelope, side.r_lo, span)
            par = self.side_params[name]
            par["r0"].value = side.r0 / u.position
            par["slope"].value = h.slope * u.position / u.velocity
            par["t"].value = (h.r_t - side.r0) / u.position
            par["lift"].value = (h.r_t - side.r_lo) / u.position
