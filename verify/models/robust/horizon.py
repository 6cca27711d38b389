"""Robust problem (4) truncated at ``N`` steps: scenario (outer) and tube (inner) programs.

**Error model** (per joint, :class:`StateErrors`). The applied acceleration is the command
plus ``e(t)`` with ``|e(t)| <= E`` at every instant; at step 0 the true state is within
``(eq, edq)`` of the measured one (the *state box*); after step 0 the controller sees the
true state at every step end and chooses its next command from it (a causal policy). The
robust maximum of ``a_0`` is the largest command at the measured state such that for every
true state in the box and every error signal such a policy keeps ``F`` (3) in continuous
time forever with commands in ``[-ddq_max, ddq_max]``; the minimum is the mirror.

**Order structure.** By (5) with the error, ``q(t) = q_k + t dq_k + t^2 a_k / 2 + D(t)`` and
``dq(t) = dq_k + t a_k + V(t)``, where ``D(t) = int_0^t (t - s) e(s) ds`` and
``V(t) = int_0^t e(s) ds`` both grow with ``e``. So for fixed commands the trajectory is
monotone in the initial state and in the error signal, and every signal lies pointwise
between its two constant extremes: the *edges* ``e = +E`` (the highest position and velocity
at every instant) and ``e = -E`` (the lowest). The upper constraints (``q <= q_max``,
``dq <= dq_max``) hold for every signal iff they hold on the upper edge from the upper corner
``(q + eq, dq + edq)`` of the state box; the lower ones mirror. The constraints of one edge
are those of the nominal problem with the command shifted by ``+-E``, so they keep the exact
continuous-time certificate (one rotated cone per step and side) of
:mod:`verify.oracles.horizon_problem`. The next states are not one edge, though: the signals that
switch sign inside the step reach a lens of ``(D(h), V(h))`` strictly inside the box
``[-E h^2 / 2, E h^2 / 2] x [-E h, E h]``, of which only the two diagonal corners are
reachable, so no finite set of signals is exact for the recourse problem. Hence a bracket:

* **Outer (scenario relaxation).** Keep only the realisations "true initial state = a corner
  of the state box, error = ``+E`` or ``-E`` for ever", up to 8 branches; each branch gets
  its own commands from step 1 on (it ignores that the controller cannot tell branches apart
  before their states differ, a further relaxation) and no terminal constraint. Every robust
  policy yields, on each branch, a feasible command sequence, so the feasible set of ``a_0``
  contains the robust one: ``ub_outer >= true ub`` and ``lb_outer <= true lb``.
* **Inner (tube restriction).** The next true state lies in the box ``B_1`` spanned by the
  upper edge from the upper corner and the lower edge from the lower corner (a superset of
  the reachable set). From each of its 4 corners an open-loop tube of ``n_cycle`` steps
  follows; by monotonicity every signal's trajectory lies between the tube's two edges, so
  the upper constraints on the upper edge and the lower ones on the lower edge hold for all
  errors (exactly). Each tube must end with both edges inside the next box (decision
  variables), whose 4 corners start the next tubes, for the ``N - 1`` steps after step 0;
  from the corners of the last box, ``n_cycle``-step tubes must end inside that box again.
  That certifies a policy for ever: a state in a box is a convex combination of its
  corners; the same combination of the corners' commands gives, for any one signal, the
  same combination of the corners' trajectories (the dynamics are affine and the signal is
  shared), which meets every (convex) constraint and ends in the next box (convex); the
  controller re-plans on observing the state at each box. So every ``a_0`` feasible here is
  robustly feasible: ``ub_inner <= true ub``, ``lb_inner >= true lb``. Where the binding
  side is one limit and the other is far, the upper corners of the boxes follow the upper
  edge from the upper corner, i.e. the outer scenario "upper corner, ``+E`` for ever", so
  both programs share their binding constraints and the bracket closes. Re-planning every
  ``n_cycle`` steps keeps the tubes thin (their spread grows as ``2 E t`` in velocity): one
  open-loop tube over the whole horizon could not settle into a cycling box in time.

* **Inner beyond a cycling box (disturbance feedback).** A box cycles into itself only if
  ``E <= (sqrt 5 - 2) ddq_max``. Beyond it :meth:`RobustHorizon.feedback` is the inner
  program: commands affine in the observed disturbances of the earlier steps, every
  constraint robust over their boxes, ending in the deadbeat set ``X_f`` of
  :func:`deadbeat_scope`, robustly invariant iff ``E <= ddq_max / 3``; beyond that the oracles
  report the inner solves "outside scope".

With all errors zero, the outer program is the nominal outer one (one branch) and the inner
one is the nominal problem with boxes instead of states between its tubes and a cycling box
instead of ``dq_N = 0`` (each box can shrink to a state, and a state at rest is a one-point
cycle), so both are exact from ``N >= N*``.

Both programs are written once, against :class:`Builder` (cvxpy for Clarabel in
:mod:`verify.models.robust.socp`, CasADi for Ipopt in :mod:`verify.models.robust.ipopt`),
in the near-limit frame of :mod:`verify.oracles.horizon_problem` (symmetric under the mirror, which
swaps the corners and the sign of ``e``). Step 0 is the exact interval of
:func:`robust_first_step_bounds`, imposed as the bounds of ``a_0``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, Protocol

from core import JointLimits
from verify.models.robust.keys import StateErrors
from verify.oracles.base import Tolerance
from verify.oracles.horizon_problem import (
    first_step_bounds,
    frame_limits,
    in_feasible_set,
    position_margins,
    recursion_residuals,
    to_frame,
)
from verify.oracles.step_units import StepUnits
from verify.sets.definition import ParameterSet, braking_capability, stopping_horizon

#: Sides of the problem, as in :mod:`verify.oracles.horizon_problem`.
UPPER, LOWER = "upper", "lower"


#: The nominal case: no error at all (the oracles' default).
NO_ERRORS = StateErrors()


def robust_braking(params: ParameterSet, errors: StateErrors) -> float:
    """:func:`~verify.sets.definition.braking_capability` ``ddq_max - E`` of ``errors``; raises
    ``ValueError`` if it is not positive (no robust kernel: full braking need not slow down)."""
    braking = braking_capability(params.ddq_max, errors.ddq)
    if braking <= 0.0:
        raise ValueError(f"E = {errors.ddq} >= ddq_max = {params.ddq_max}: no robust braking")
    return braking


def robust_stopping_steps(params: ParameterSet, errors: StateErrors) -> int:
    """The :func:`~verify.sets.definition.stopping_horizon` ``N*`` with the robust braking
    ``ddq_max - E`` (:func:`robust_braking`)."""
    return stopping_horizon(params.dq_max, robust_braking(params, errors), params.dt)


def box_in_feasible_set(q: float, dq: float, params: ParameterSet, errors: StateErrors) -> bool:
    """Eq. (3) for every true state of the box: its four corners in ``F``."""
    return all(
        in_feasible_set(q + sq * errors.q, dq + sv * errors.dq, params.limits)
        for sq, sv in itertools.product((-1.0, 1.0), repeat=2)
    )


def robust_first_step_bounds(
    q: float, dq: float, limits: JointLimits, dt: float, errors: StateErrors
) -> tuple[float, float]:
    """The exact interval of ``a_0`` keeping step 0 in the position limits for all errors.

    The upper margin is worst on the upper edge from the upper corner: command ``a_0 + E``
    from ``(q + eq, dq + edq)``; so the upper end is that of
    :func:`~verify.oracles.horizon_problem.first_step_bounds` at the corner, minus ``E``. Calling it
    with ``ddq_max + E`` clips the shifted end at ``ddq_max`` itself. The lower end mirrors.
    """
    e, eq, edq = errors.ddq, errors.q, errors.dq
    wide = JointLimits(limits.q_min[0], limits.q_max[0], limits.dq_max[0], limits.ddq_max[0] + e)
    hi = first_step_bounds(q + eq, dq + edq, wide, dt)[1] - e
    lo = first_step_bounds(q - eq, dq - edq, wide, dt)[0] + e
    return lo, hi


class Builder(Protocol):
    """What the programs need from a modelling layer (cvxpy or CasADi)."""

    def variables(self, n: int, name: str, lower: float, upper: float):
        """A vector of ``n`` variables with bounds (``+-inf`` allowed)."""

    def equal(self, expr) -> None:
        """``expr == 0`` elementwise."""

    def nonneg(self, expr) -> None:
        """``expr >= 0`` elementwise."""

    def certificate(self, c0, c1, c2) -> None:
        """``c0 + c1 t + c2 t^2 >= 0`` for all ``t in [0, dt]`` (the cone of each step)."""

    def stack(self, exprs: list):
        """A vector of the scalar expressions ``exprs``."""

    def lift(self, expr, lower: float):
        """``expr`` as the modelling layer solves it best, with ``expr >= lower``: new
        variables equal to it where a sum over many variables inside a nonlinear constraint
        would couple them all (CasADi), else ``expr`` itself (cvxpy)."""


@dataclass(frozen=True)
class RobustHorizon:
    """The robust truncated (4) in the near-limit frame; see the module docstring.

    ``limits`` are the frame limits, ``n_steps`` the horizon ``N`` (step 0 and ``N - 1``
    steps after it) and ``n_cycle`` the length of the inner program's tubes between boxes
    and of the last box's cycle.
    """

    limits: JointLimits
    dt: float
    errors: StateErrors
    n_steps: int
    n_cycle: int

    def __post_init__(self) -> None:
        if self.n_steps < 2 or self.n_cycle < 1:
            raise ValueError(
                f"need n_steps >= 2 and n_cycle >= 1, got {self.n_steps} and {self.n_cycle}"
            )

    def _step(self, q, dq, acc):
        """The state after one step of constant acceleration ``acc``, recursion (1)."""
        h = self.dt
        return q + h * dq + 0.5 * h * h * acc, dq + h * acc

    def _trajectory(self, b: Builder, start, commands, n: int, error: float, sides, name: str):
        """States of ``n`` steps from ``start`` under ``commands + error``; the end state.

        Every state is a variable with the bounds of ``F`` (the frame limits and
        ``|dq| <= dq_max``, exact in continuous time for the velocity); the position of each
        step is certified on the ``sides`` given.
        """
        lim = self.limits
        q = b.variables(n + 1, f"{name}_q", lim.q_min[0], lim.q_max[0])
        dq = b.variables(n + 1, f"{name}_dq", -lim.dq_max[0], lim.dq_max[0])
        b.equal(q[0] - start[0])
        b.equal(dq[0] - start[1])
        if n == 0:
            return q[0], dq[0]
        acc = commands + error
        for residual in recursion_residuals(q, dq, acc, self.dt):
            b.equal(residual)
        margins = position_margins(q[:n], dq[:n], acc, lim)
        for side in sides:
            b.certificate(*margins[side])
        return q[n], dq[n]

    def _tube(self, b: Builder, start, n: int, name: str):
        """An open-loop tube of ``n`` steps from ``start``: its (upper, lower) edge ends."""
        e = self.errors.ddq
        commands = b.variables(n, f"{name}_a", -self.limits.ddq_max[0], self.limits.ddq_max[0])
        if e == 0.0:
            end = self._trajectory(b, start, commands, n, 0.0, (UPPER, LOWER), name)
            return end, end
        upper = self._trajectory(b, start, commands, n, e, (UPPER,), f"{name}_up")
        lower = self._trajectory(b, start, commands, n, -e, (LOWER,), f"{name}_lo")
        return upper, lower

    def outer(self, b: Builder, q0, dq0, a0) -> None:
        """The scenario relaxation: branches (corner of the state box, ``e = +-E``)."""
        e, eq, edq = self.errors.ddq, self.errors.q, self.errors.dq
        signs = itertools.product((-1.0, 1.0), repeat=3)
        branches = sorted({(sq * eq, sv * edq, se * e) for sq, sv, se in signs})
        lim, n = self.limits, self.n_steps - 1
        for i, (dq_off, dv_off, error) in enumerate(branches):
            start = self._step(q0 + dq_off, dq0 + dv_off, a0 + error)
            commands = b.variables(n, f"outer{i}_a", -lim.ddq_max[0], lim.ddq_max[0])
            self._trajectory(b, start, commands, n, error, (UPPER, LOWER), f"outer{i}")

    def _box(self, b: Builder, name: str):
        """A box of states ``(q_lo, q_hi, v_lo, v_hi)``, its bounds decision variables."""
        lim = self.limits
        q = b.variables(2, f"{name}_q", lim.q_min[0], lim.q_max[0])
        dq = b.variables(2, f"{name}_dq", -lim.dq_max[0], lim.dq_max[0])
        b.nonneg(q[1] - q[0])
        b.nonneg(dq[1] - dq[0])
        return q[0], q[1], dq[0], dq[1]

    def _tubes_into(self, b: Builder, corners, n: int, box, name: str) -> None:
        """From each corner an ``n``-step tube whose two edges end inside ``box``."""
        q_lo, q_hi, v_lo, v_hi = box
        for i, corner in enumerate(corners):
            (q_up, dq_up), (q_down, dq_down) = self._tube(b, corner, n, f"{name}_{i}")
            for expr in (q_hi - q_up, v_hi - dq_up, q_down - q_lo, dq_down - v_lo):
                b.nonneg(expr)

    def inner(self, b: Builder, q0, dq0, a0) -> None:
        """The inner program: :meth:`tubes` where a cycling box exists, else :meth:`feedback`.

        A cycling box needs ``E <= (sqrt 5 - 2) ddq_max`` (:func:`cycling_box_scope`); the
        feedback program needs :func:`deadbeat_scope`, which the caller checks.
        """
        if cycling_box_scope(self.limits, self.errors):
            self.tubes(b, q0, dq0, a0)
        else:
            self.feedback(b, q0, dq0, a0)

    def tubes(self, b: Builder, q0, dq0, a0) -> None:
        """The tube restriction: from the corners of ``B_1``, box to box, into a cycling box.

        The ``N - 1`` steps after step 0 are cut into tubes of ``n_cycle`` steps (the last
        one shorter); each level's tubes start at the corners of the previous box and end in
        the next, and the last box's corners cycle back into it.
        """
        e, eq, edq = self.errors.ddq, self.errors.q, self.errors.dq
        high = self._step(q0 + eq, dq0 + edq, a0 + e)
        low = self._step(q0 - eq, dq0 - edq, a0 - e)
        corners = [
            ((high if i else low)[0], (high if j else low)[1]) for i, j in _pairs(e or eq or edq)
        ]
        full, rest = divmod(self.n_steps - 1, self.n_cycle)
        for level, n in enumerate([self.n_cycle] * full + ([rest] if rest else [])):
            box = self._box(b, f"box{level}")
            self._tubes_into(b, corners, n, box, f"tube{level}")
            corners = list(itertools.product(box[:2], box[2:]))
        self._tubes_into(b, corners, self.n_cycle, box, "cycle")

    def feedback(self, b: Builder, q0, dq0, a0) -> None:
        """Affine disturbance feedback over the horizon into the deadbeat set ``X_f``.

        The disturbance of step 0 is ``z_0 = A d + w_0`` (``d`` the state error, ``w_0`` the
        error offsets of the step); that of step ``j >= 1`` is ``w_j``. Each is observed when
        its step ends (``z_j = x_{j+1} - A x_j - B u_j``). Step ``k >= 1`` commands
        ``u_k = v_k + sum_{j<k} M_kj z_j`` with gains ``M_kj = (g_0 / h^2, g_1 / h)``,
        ``|g| <= GAIN_BOUND``; the state is ``x_k = xbar_k + sum_{j<k} P_kj z_j``, affine in
        the gains. Every constraint holds for every disturbance of its box: a term
        ``c . z_j`` is bounded by the sum over the generators of ``z_j``'s set (the columns of
        ``A`` scaled by ``(eq, edq)`` and the axes scaled by ``(E h^2 / 2, E h)``) of
        ``|c . generator|``, each by a variable ``tau >= +-(c . generator)``. In step ``k`` the
        margin ``q_max - q(t)`` is at least the quadratic with ``c0 = q_max - qbar_k - T_q``,
        ``c1 = -(vbar_k + T_v)``, ``c2 = -(v_k + E + T_u) / 2`` (``T`` the bounds of the
        disturbance terms of the position, velocity and command; ``D(t) <= E t^2 / 2``), so
        the step's certificate on it is sufficient; the lower side mirrors. At step ``N`` the
        terms of ``z_0 .. z_{N-2}`` must lie on ``m = (h^2 / 2, -h)`` and, with the nominal
        state, give ``x_N in (q_c, 0) + [-sigma, sigma] m + W``: the set ``X_f`` of
        :func:`deadbeat_scope`, which the deadbeat feedback keeps for ever.
        """
        lim, h, err = self.limits, self.dt, self.errors
        e, d_max = err.ddq, float(lim.ddq_max[0])
        q_min, q_max, v_max = float(lim.q_min[0]), float(lim.q_max[0]), float(lim.dq_max[0])
        offsets = ((1.0, 0.0, 0.5 * e * h * h), (0.0, 1.0, e * h))
        first = ((1.0, 0.0, err.q), (h, 1.0, err.dq), *offsets)
        generators = [[g for g in first if g[2] > 0.0]]
        n = self.n_steps
        xbar = self._step(q0, dq0, a0)
        identity = ((1.0, 0.0), (0.0, 1.0))
        states = [[identity]]  # states[k - 1][j]: ((P_qq, P_qv), (P_vq, P_vv))

        def bound(coefficients, name: str):
            """A bound of ``sum_j coefficients[j] . z_j`` over the disturbance sets."""
            total = 0.0
            for j, (cq, cv) in enumerate(coefficients):
                for i, (gq, gv, radius) in enumerate(generators[j]):
                    term = radius * (gq * cq + gv * cv)
                    if isinstance(term, float):  # no decision variable in it
                        total = total + abs(term)
                        continue
                    tau = b.variables(1, f"{name}_{j}_{i}", 0.0, math.inf)[0]
                    b.nonneg(tau - term)
                    b.nonneg(tau + term)
                    total = total + tau
            return total

        c0: dict[str, list] = {UPPER: [], LOWER: []}
        c1: dict[str, list] = {UPPER: [], LOWER: []}
        c2: dict[str, list] = {UPPER: [], LOWER: []}
        for k in range(1, n):
            p_k = states[k - 1]
            g = b.variables(2 * k, f"gain{k}", -GAIN_BOUND, GAIN_BOUND)
            m_k = [(g[2 * j] / (h * h), g[2 * j + 1] / h) for j in range(k)]
            v_k = b.variables(1, f"v{k}", -d_max, d_max)[0]
            t_q = bound([row[0] for row in p_k], f"tq{k}")
            t_v = bound([row[1] for row in p_k], f"tv{k}")
            t_u = bound(m_k, f"tu{k}")
            b.nonneg(d_max - v_k - t_u)
            b.nonneg(d_max + v_k - t_u)
            for sign, side, limit in ((1.0, UPPER, q_max), (-1.0, LOWER, q_min)):
                b.nonneg(v_max - sign * xbar[1] - t_v)
                c0[side].append(sign * (limit - xbar[0]) - t_q)
                c1[side].append(-sign * xbar[1] - t_v)
                c2[side].append(-0.5 * (sign * v_k + e + t_u))
            xbar = self._step(xbar[0], xbar[1], v_k)
            # x_{k+1} = A x_k + B u_k + z_k: the terms of z_j (j < k), then z_k itself.
            states.append(
                [
                    (
                        (
                            pq[0] + h * pv[0] + 0.5 * h * h * mq,
                            pq[1] + h * pv[1] + 0.5 * h * h * mv,
                        ),
                        (pv[0] + h * mq, pv[1] + h * mv),
                    )
                    for (pq, pv), (mq, mv) in zip(p_k, m_k, strict=True)
                ]
                + [identity]
            )
            generators.append(list(offsets))
        for side in (UPPER, LOWER):  # c0 >= 0: the certificate's y, a margin
            b.certificate(
                b.lift(b.stack(c0[side]), 0.0),
                b.lift(b.stack(c1[side]), -math.inf),
                b.lift(b.stack(c2[side]), -math.inf),
            )
        self._enter_deadbeat_set(b, xbar, states[-1][:-1], generators, bound)

    def _enter_deadbeat_set(self, b: Builder, xbar, terms, generators, bound) -> None:
        """``x_N - z_{N-1} in (q_c, 0) + [-sigma, sigma] m`` for every ``z_0 .. z_{N-2}``."""
        lim, h = self.limits, self.dt
        sigma = float(lim.ddq_max[0]) - 2.0 * self.errors.ddq
        rho = deadbeat_reach(lim, h, self.errors)
        q_c = b.variables(1, "q_c", lim.q_min[0] + rho, lim.q_max[0] - rho)[0]
        for pq, pv in terms:  # each column on m (not each generator: no redundant rows)
            for i in (0, 1):
                b.equal(pq[i] + 0.5 * h * pv[i])
        b.equal(xbar[0] - q_c + 0.5 * h * xbar[1])
        t_v = bound([pv for _, pv in terms], "terminal")
        b.nonneg(sigma * h - xbar[1] - t_v)
        b.nonneg(sigma * h + xbar[1] - t_v)


#: Bound of the normalised feedback gains ``(g_0, g_1)`` of :meth:`RobustHorizon.feedback`
#: (the deadbeat gains are ``(-1, -1.5)``); a bound keeps the program an inner one.
GAIN_BOUND = 10.0


def cycling_box_scope(limits: JointLimits, errors: StateErrors) -> bool:
    """``r^2 + 4 r - 1 <= 0`` for ``r = E / ddq_max``: a box can cycle into itself."""
    r = errors.ddq / float(limits.ddq_max[0])
    return r * r + 4.0 * r - 1.0 <= 0.0


def deadbeat_reach(limits: JointLimits, dt: float, errors: StateErrors) -> float:
    """``(2 ddq_max - E) dt^2``: how far the position strays from ``q_c`` inside ``X_f``.

    Inside a step from ``(q_c, 0) + w + s m`` with ``|s| <= sigma = ddq_max - 2 E``,
    ``|q(t) - q_c| <= (3 E + 2 sigma) dt^2``.
    """
    return (2.0 * float(limits.ddq_max[0]) - errors.ddq) * dt * dt


def deadbeat_scope(limits: JointLimits, dt: float, errors: StateErrors) -> str | None:
    """Why the deadbeat terminal set ``X_f`` is not certified, or ``None`` if it is.

    ``X_f = (q_c, 0) + W + [-sigma, sigma] m``, ``W`` the box ``[-E h^2/2, E h^2/2] x
    [-E h, E h]``, ``m = (h^2 / 2, -h)``, ``sigma = ddq_max - 2 E``. The feedback
    ``u = K (x - (q_c, 0))``, ``K = (-1 / h^2, -3 / (2 h))``, is deadbeat (``(A + B K)^2 = 0``,
    ``(A + B K) x = (K (A + B K) x) m``); on ``X_f`` it commands ``|u| <= 2 E + sigma =
    ddq_max`` and maps ``X_f`` into ``W + [-E, E] m``, inside ``X_f`` iff ``sigma >= E``,
    i.e. ``E <= ddq_max / 3``. Inside a step ``|dq(t)| <= 2 ddq_max h`` and
    ``|q(t) - q_c| <=`` :func:`deadbeat_reach`: the velocity limit and the position range
    must hold them.
    """
    d, e = float(limits.ddq_max[0]), errors.ddq
    if 3.0 * e > d:
        return f"outside scope: E = {e:g} > ddq_max / 3 = {d / 3.0:g} (no deadbeat terminal set)"
    if 2.0 * d * dt > float(limits.dq_max[0]):
        return f"outside scope: 2 ddq_max dt = {2.0 * d * dt:g} > dq_max (deadbeat terminal set)"
    if 2.0 * deadbeat_reach(limits, dt, errors) > float(limits.q_max[0] - limits.q_min[0]):
        return "outside scope: the position range is shorter than the deadbeat terminal set"
    return None


def inner_scope(params: ParameterSet, errors: StateErrors | None = None) -> str | None:
    """Why the robust inner program certifies no terminal set for ``params`` and ``errors``
    (default: the set's own; neither a cycling box, :func:`cycling_box_scope`, nor
    :func:`deadbeat_scope`), or ``None``: a set with a reason gets no inner answer at any
    state, so a campaign refuses it at load."""
    limits = frame_limits(params)
    errors = StateErrors.of(params) if errors is None else errors
    if cycling_box_scope(limits, errors):
        return None
    return deadbeat_scope(limits, params.dt, errors)


def _pairs(spread: float):
    """The corners of ``B_1`` as (position high?, velocity high?); one if it is a point."""
    return list(itertools.product((0, 1), repeat=2)) if spread else [(1, 1)]


def robust_start(
    q: float, dq: float, params: ParameterSet, limits: JointLimits, errors: StateErrors
):
    """``(q0, dq0, mirrored, (lo, hi))`` in the frame, or ``None`` if the box is infeasible.

    ``None`` when a corner of the state box is outside ``F`` or the robust step-0 interval
    (:func:`robust_first_step_bounds`) is empty.
    """
    if not box_in_feasible_set(q, dq, params, errors):
        return None
    q0, dq0, mirrored = to_frame(q, dq, params)
    lo, hi = robust_first_step_bounds(q0, dq0, limits, params.dt, errors)
    return (q0, dq0, mirrored, (lo, hi)) if lo <= hi else None


def robust_tolerance(nominal: Tolerance) -> Tolerance:
    """The nominal horizon oracle's tolerance, with why it carries over to these programs."""
    return Tolerance(
        nominal.value,
        nominal.justification
        + " The robust programs keep both premises: step 0 is the exact robust interval of "
        "a_0 (a bound), and every tube, box and cycle starts at step 1 or later, so each of "
        "their cones binds at t >= h from the start. Measured against the robust dense "
        "oracle on the Fig. 4 joint with E = 0.6, 2.4 and state noise: at most 7.5e-6.",
    )


class RobustHorizonMixin:
    """What the robust horizon oracles add to a nominal :class:`HorizonOracle` back end.

    Mixed in before the back end (``class RobustSocp(RobustHorizonMixin, SocpHorizonOracle)``):
    the errors (by default those of the parameter set, :meth:`StateErrors.of`), the horizon
    (by default the robust ``N*``, :func:`robust_stopping_steps`) and ``n_cycle``, the length
    of the inner program's tubes between boxes and of the terminal box's cycle (by default
    ``ceil(n_steps / 4)``); the start of a solve (:func:`robust_start`: the whole state box
    in ``F`` and the robust step-0 interval); and the tolerance (:func:`robust_tolerance`).
    The back end builds :meth:`program`'s ``outer``/``inner`` instead of the nominal ones.
    """

    params: ParameterSet
    limits: JointLimits
    n_steps: int
    units: StepUnits
    program_limits: JointLimits
    program_dt: float

    def __init__(
        self,
        params: ParameterSet,
        errors: StateErrors | None = None,
        n_steps: int | None = None,
        n_cycle: int | None = None,
        solver_options: dict[str, Any] | None = None,
    ) -> None:
        self.errors = StateErrors.of(params) if errors is None else errors
        n_star = robust_stopping_steps(params, self.errors)  # raises if E >= ddq_max
        n_steps = n_star if n_steps is None else int(n_steps)
        self.n_cycle = math.ceil(n_steps / 4) if n_cycle is None else int(n_cycle)
        super().__init__(params, n_steps, solver_options)  # type: ignore[call-arg]

    def program(self) -> RobustHorizon:
        """The robust truncated (4) of this oracle, in the near-limit frame and the units of
        the back end's programs (:meth:`HorizonOracle.program_units`)."""
        units, errors = self.units, self.errors
        return RobustHorizon(
            self.program_limits,
            self.program_dt,
            StateErrors(
                errors.ddq / units.acceleration,
                errors.q / units.position,
                errors.dq / units.velocity,
            ),
            self.n_steps,
            self.n_cycle,
        )

    def start(self, q: float, dq: float) -> tuple[float, float, bool, tuple[float, float]] | None:
        """:func:`robust_start`: ``None`` if the box leaves ``F`` or step 0 has no command."""
        return robust_start(q, dq, self.params, self.limits, self.errors)

    def tolerance(self) -> Tolerance:
        return robust_tolerance(super().tolerance())  # type: ignore[misc]

    def _solve_one(self, variant: str, sense: str) -> tuple[float, str]:
        """The back end's solve, but "outside scope" for an inner one with no certified
        terminal set (neither a cycling box nor :func:`deadbeat_scope`)."""
        if variant == "inner":
            reason = inner_scope(self.params, self.errors)
            if reason is not None:
                return math.nan, f"{self.name} inner {sense}: {reason}"  # type: ignore[attr-defined]
        return super()._solve_one(variant, sense)  # type: ignore[misc]
