"""The jerk-limited problem truncated at ``N`` steps: what the jerk horizon oracles add.

The program is the nominal truncated (4) of :mod:`verify.oracles.horizon_problem` (recursion (1),
velocity limits at the samples, the continuous-time position certificate of each step
``k >= 1``, one rotated cone per step and side, and the exact step-0 interval of ``a_0``),
in the same near-limit frame, with the jerk limit ``J`` and the previous command
``a_prev`` (``docs/jerk_oracles.md``):

* **Step 0**: ``a_0`` in the jerk window ``[a_prev - J dt, a_prev + J dt]``, intersected with
  the exact step-0 interval (:meth:`JerkHorizonMixin.start`); an empty intersection is
  infeasible without a solve. ``a_prev`` enters only there.
* **Later steps**: ``|a_k - a_{k-1}| <= J dt`` for ``k = 1 .. N - 1`` (linear,
  :func:`jerk_residuals`).
* **Variants.** *Inner*: ``dq_N = 0`` and ``|a_{N-1}| <= J dt``, i.e. at rest at ``N`` with the
  command ``a_N = 0`` admissible; the joint then stays at rest with zero acceleration for
  ever, so every feasible truncated sequence extends to an infinite one and the optimum
  under-estimates the true bound. *Outer*: no terminal constraint; it only asks for ``N``
  feasible steps and over-estimates it.

**Stopping horizon** (:attr:`~verify.sets.definition.ParameterSet.stopping_steps` of a jerk
set): greedy braking from any state of the
state box reaches ``-ddq_max`` within ``ceil(2 ddq_max / (J dt))`` steps and stops within
``ceil(dq_max / (ddq_max dt))`` more; from a stop at ``-ddq_max`` the joint comes to rest with
zero acceleration by ramping up (``ddq_max / (J dt)`` steps, reverse speed
``ddq_max^2 / (2 J)``) and cancelling that speed with a triangular pulse (about
``1.42 ddq_max / (J dt)`` steps). So ``N = ceil(dq_max / (ddq_max dt)) + 5 ceil(ddq_max /
(J dt)) + 4`` fits the continuation that realises the bound under the jerk condition; at
1 kHz on the Franka sets that is 145 to 536 steps. The measured gap between the inner and
outer values says whether it is long enough.
"""

from __future__ import annotations

from typing import Any, ClassVar

from verify.models.jerk_limited.keys import has_jerk, jerk_step
from verify.oracles.base import Tolerance
from verify.oracles.step_units import SI, StepUnits
from verify.sets.definition import ParameterSet

#: The values of a jerk set's state, in the order the jerk oracles' ``solve`` takes them.
JERK_STATE_NAMES = ("q", "dq", "ddq_prev")


def horizon_tolerance(
    params: ParameterSet, eps: float, floor: float, extra: float, what: str
) -> Tolerance:
    """``max(floor ddq_max, 2 eps / dt^2 + extra)``: the nominal horizon oracles' argument
    (:mod:`verify.oracles.horizon_problem`: step 0 is its exact interval; every later certificate
    binds at ``t >= dt``, where a position residual ``eps`` moves ``a_0`` by at most
    ``2 eps / dt^2``) at the solver's position residual ``eps`` (``what`` says where it comes
    from). At 1 kHz ``2 / dt^2 = 2e6``, so the residual must be ~1e-11 rad or below for a
    tolerance of a few 1e-6 ddq_max; the jerk rows are linear and in rad/s^2."""
    bound = 2.0 * eps / (params.dt * params.dt) + extra
    value = max(floor * params.ddq_max, bound)
    return Tolerance(
        value,
        f"{what}: position residual eps = {eps:g} rad; step 0 is its exact interval of a_0 "
        "(within the jerk window), every later certificate binds at t >= dt, where a change "
        "delta of a_0 moves the positions by at least delta dt^2 / 2, so eps costs at most "
        f"2 eps / dt^2 = {2.0 * eps / params.dt**2:.2g} rad/s^2 (dt = {params.dt:g} s)"
        + (f", plus {extra:g}" if extra else "")
        + f"; tolerance max({floor:g} ddq_max, that) = {value:.2g} rad/s^2. The jerk rows "
        "are linear, in rad/s^2, met to the same residual.",
    )


def jerk_window(a_prev: float, params: ParameterSet) -> tuple[float, float]:
    """``[a_prev - J dt, a_prev + J dt]``: the commands one step may follow ``a_prev`` with."""
    return a_prev - jerk_step(params), a_prev + jerk_step(params)


def jerk_residuals(a):
    """``a_k - a_{k-1}`` for ``k = 1 .. N - 1``: each within ``[-J dt, J dt]``."""
    return a[1:] - a[:-1]


class JerkHorizonMixin:
    """The jerk limit on a horizon oracle (put first among the bases).

    Args:
        params: A jerk set.
        n_steps: Horizon ``N`` (default ``params.stopping_steps``, the jerk ``N*``).
        solver_options: As the base oracle's.
    """

    params: ParameterSet
    state_names: ClassVar[tuple[str, ...]] = JERK_STATE_NAMES

    def __init__(
        self,
        params: ParameterSet,
        n_steps: int | None = None,
        solver_options: dict[str, Any] | None = None,
    ) -> None:
        if not has_jerk(params):
            raise ValueError(f"parameter set {params.name!r} has no jerk limit")
        self._ddq_prev = self._frame_ddq_prev = 0.0
        super().__init__(params, n_steps, solver_options)  # type: ignore[call-arg]

    def program_units(self) -> StepUnits:
        """SI units, whatever the magnitudes: Ipopt's tolerance (``2 eps / dt^2`` with its
        tightened settings, :mod:`verify.models.jerk_limited.ipopt`) was derived and measured in SI
        units on the 1 kHz sets, and its jerk rows are written in them. The SOCP overrides
        this with step units (:mod:`verify.models.jerk_limited.socp`: in SI its position residuals
        of ~1e-11 rad cost up to 7e-5 rad/s^2 at 1 kHz)."""
        return SI

    def start(self, q: float, dq: float):
        """The base's start, with ``a_0`` also in the jerk window of the frame's ``a_prev``."""
        begin = super().start(q, dq)  # type: ignore[misc]
        if begin is None:
            return None
        q0, dq0, mirrored, (lo, hi) = begin
        #: ``a_prev`` in the near-limit frame of the current solve.
        self._frame_ddq_prev = -self._ddq_prev if mirrored else self._ddq_prev
        w_lo, w_hi = jerk_window(self._frame_ddq_prev, self.params)
        lo, hi = max(lo, w_lo), min(hi, w_hi)
        return (q0, dq0, mirrored, (lo, hi)) if lo <= hi else None

    def take_state(self, values: tuple[float, ...]) -> None:
        """The previous command ``ddq_prev`` of the state ``(q, dq, ddq_prev)``."""
        self._ddq_prev = values[2]
