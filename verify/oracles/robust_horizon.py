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
:mod:`verify.oracles.horizon`. The next states are not one edge, though: the signals that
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

With all errors zero, the outer program is the nominal outer one (one branch) and the inner
one is the nominal problem with boxes instead of states between its tubes and a cycling box
instead of ``dq_N = 0`` (each box can shrink to a state, and a state at rest is a one-point
cycle), so both are exact from ``N >= N*``.

Both programs are written once, against :class:`Builder` (cvxpy for Clarabel in
:mod:`verify.oracles.robust_socp`, CasADi for Ipopt in :mod:`verify.oracles.robust_ipopt`),
in the near-limit frame of :mod:`verify.oracles.horizon` (symmetric under the mirror, which
swaps the corners and the sign of ``e``). Step 0 is the exact interval of
:func:`robust_first_step_bounds`, imposed as the bounds of ``a_0``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, Protocol

from core import JointLimits
from verify.oracles.base import Tolerance
from verify.oracles.horizon import (
    first_step_bounds,
    in_feasible_set,
    position_margins,
    recursion_residuals,
    to_frame,
)
from verify.parameters import ParameterSet

#: Sides of the problem, as in :mod:`verify.oracles.horizon`.
UPPER, LOWER = "upper", "lower"


@dataclass(frozen=True)
class StateErrors:
    """Error bounds of one joint: acceleration ``E``, measured position and velocity.

    ``accel`` bounds ``|e(t)|`` (rad/s^2) inside every step; ``position`` and ``velocity``
    are the half-widths of the state box around the measured state at step 0.
    """

    accel: float = 0.0
    position: float = 0.0
    velocity: float = 0.0

    def __post_init__(self) -> None:
        for field in ("accel", "position", "velocity"):
            value = float(getattr(self, field))
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"StateErrors.{field} must be finite and >= 0, got {value}")
            object.__setattr__(self, field, value)

    @property
    def zero(self) -> bool:
        return self.accel == self.position == self.velocity == 0.0

    @classmethod
    def of(cls, params: ParameterSet) -> StateErrors:
        """The errors a parameter set carries (``accel_error``, ``position_error``, ...)."""
        return cls(params.accel_error, params.position_error, params.velocity_error)


#: The nominal case: no error at all (the oracles' default).
NO_ERRORS = StateErrors()


def braking_capability(params: ParameterSet, errors: StateErrors) -> float:
    """``ddq_max - E``: the deceleration a full-braking command guarantees against ``e``."""
    return params.ddq_max - errors.accel


def robust_stopping_steps(params: ParameterSet, errors: StateErrors) -> int:
    """``ceil(dq_max / ((ddq_max - E) dt)) + 2``: the nominal ``N*`` with the robust braking."""
    braking = braking_capability(params, errors)
    if braking <= 0.0:
        raise ValueError(f"E = {errors.accel} >= ddq_max = {params.ddq_max}: no robust braking")
    return math.ceil(params.dq_max / (braking * params.dt) - 1e-12) + 2


def box_in_feasible_set(q: float, dq: float, params: ParameterSet, errors: StateErrors) -> bool:
    """Eq. (3) for every true state of the box: its four corners in ``F``."""
    return all(
        in_feasible_set(q + sq * errors.position, dq + sv * errors.velocity, params.limits)
        for sq, sv in itertools.product((-1.0, 1.0), repeat=2)
    )


def robust_first_step_bounds(
    q: float, dq: float, limits: JointLimits, dt: float, errors: StateErrors
) -> tuple[float, float]:
    """The exact interval of ``a_0`` keeping step 0 in the position limits for all errors.

    The upper margin is worst on the upper edge from the upper corner: command ``a_0 + E``
    from ``(q + eq, dq + edq)``; so the upper end is that of
    :func:`~verify.oracles.horizon.first_step_bounds` at the corner, minus ``E``. Calling it
    with ``ddq_max + E`` clips the shifted end at ``ddq_max`` itself. The lower end mirrors.
    """
    e, eq, edq = errors.accel, errors.position, errors.velocity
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
        e = self.errors.accel
        commands = b.variables(n, f"{name}_a", -self.limits.ddq_max[0], self.limits.ddq_max[0])
        if e == 0.0:
            end = self._trajectory(b, start, commands, n, 0.0, (UPPER, LOWER), name)
            return end, end
        upper = self._trajectory(b, start, commands, n, e, (UPPER,), f"{name}_up")
        lower = self._trajectory(b, start, commands, n, -e, (LOWER,), f"{name}_lo")
        return upper, lower

    def outer(self, b: Builder, q0, dq0, a0) -> None:
        """The scenario relaxation: branches (corner of the state box, ``e = +-E``)."""
        e, eq, edq = self.errors.accel, self.errors.position, self.errors.velocity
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
        """The tube restriction: from the corners of ``B_1``, box to box, into a cycling box.

        The ``N - 1`` steps after step 0 are cut into tubes of ``n_cycle`` steps (the last
        one shorter); each level's tubes start at the corners of the previous box and end in
        the next, and the last box's corners cycle back into it.
        """
        e, eq, edq = self.errors.accel, self.errors.position, self.errors.velocity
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
        """The robust truncated (4) of this oracle, in the near-limit frame."""
        return RobustHorizon(self.limits, self.params.dt, self.errors, self.n_steps, self.n_cycle)

    def start(self, q: float, dq: float) -> tuple[float, float, bool, tuple[float, float]] | None:
        """:func:`robust_start`: ``None`` if the box leaves ``F`` or step 0 has no command."""
        return robust_start(q, dq, self.params, self.limits, self.errors)

    def tolerance(self) -> Tolerance:
        return robust_tolerance(super().tolerance())  # type: ignore[misc]
