"""The velocity problem truncated at ``N`` steps with rest at ``N``: what both velocity
oracles solve (``docs/velocity_oracles.md``).

The commands ``v_0 .. v_{N-1}`` of a velocity-commanded joint, ``q_{k+1} = q_k + dt v_k``
(linear within a step, so the samples ``k = 1 .. N`` are the whole position constraint),
``|v_k| <= dq_max``, ``ddq_min dt <= v_k - v_{k-1} <= ddq_max dt`` with ``v_{-1} = dq_prev``,
``q_min <= q_k <= q_max`` and ``v_{N-1} = 0``: maximise and minimise ``v_0``. A linear
program. Rest is invariant (``v = 0`` keeps every row), so each feasible truncated sequence
extends to an infinite one and the optimum is inside the true interval; and the witness of
each true end, braking the command as fast as allowed to 0, is at rest within
``ceil(dq_max / h)`` steps (``h = -ddq_min dt`` braking a positive command, ``ddq_max dt``
a negative one), so with :func:`horizon_steps` it fits and the optimum *is* the true end:
one variant, exact, no condition.

**Units of the programs.** Velocities in units of ``dq_max`` (``w = v / dq_max``), positions
from the state's ``q`` in units of ``dq_max dt`` (``p_k = (q_k - q) / (dq_max dt)``), so that
``p_{k+1} = p_k + w_k``, ``|w| <= 1`` and every row is of order one; the room to each limit
``(q_max - q) / (dq_max dt)`` is capped at ``N + 1`` (``|p_k| <= k`` never reaches it).

**Tolerance.** Each answer is checked a posteriori (:func:`residual`): every row recomputed
from the returned commands. An answer that meets every row within ``eps`` is feasible for
the problem whose limits are relaxed by ``eps`` (``eps dq_max`` on the velocity and the
command changes, ``eps dq_max dt`` on the positions; the residual ``|w_{N-1}| <= eps`` of
the rest row is then a last change to 0 within the relaxed limits, with no travel), whose
upper end exceeds the true one by at most ``eps dq_max (1 + N / 2)`` (the braking-ramp
bound ``min_j R / (j + 1) + h j / 2`` grows by ``eps (1 + j / 2)`` at the minimising ``j <=
N``; the velocity and command rows by ``eps``). On the other side the solver's duality gap
bounds how far below the optimum it stops. :func:`accepted_residual` is the ``eps`` that
keeps the sum within :data:`TOLERANCE` ``dq_max``; a larger residual is retried with
tighter settings and otherwise reported as the solve's failure.
"""

from __future__ import annotations

import math
import time
from abc import abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from verify import interrupt
from verify.models.velocity.keys import command_steps, ddq_min, is_velocity_set
from verify.oracles.base import INFEASIBLE, OK, Oracle, OracleResult, Tolerance
from verify.sets.definition import ParameterSet, full_braking_steps

#: The values of a velocity set's state, in the order the velocity oracles' ``solve`` takes
#: them: the position and the last velocity command.
VELOCITY_STATE_NAMES = ("q", "dq_prev")
#: The oracles' tolerance, in units of ``dq_max``.
TOLERANCE = 1e-7
#: The part of :data:`TOLERANCE` left to the solver's duality gap.
GAP_SHARE = 0.1
#: The senses of the optimisation of ``v_0``.
SENSES = ("max", "min")


def horizon_steps(params: ParameterSet) -> int:
    """``N = max(ceil(dq_max / (-ddq_min dt)), ceil(dq_max / (ddq_max dt))) + 2``: the
    longest braking ramp to rest, then the rest row ``v_{N-1} = 0`` and one spare step
    (:func:`verify.sets.definition.full_braking_steps` rounds the quotient)."""
    down = full_braking_steps(params.dq_max, -ddq_min(params), params.dt)
    up = full_braking_steps(params.dq_max, params.ddq_max, params.dt)
    return max(down, up) + 2


def accepted_residual(n_steps: int) -> float:
    """The largest residual an answer may have, in the programs' units: ``eps`` with
    ``eps (1 + N / 2) = (1 - GAP_SHARE) TOLERANCE``."""
    return (1.0 - GAP_SHARE) * TOLERANCE / (1.0 + n_steps / 2.0)


@dataclass(frozen=True)
class ScaledState:
    """One state in the programs' units: the last command ``w_prev``, the room to the upper
    and lower limits ``up, down`` (capped), the steps ``d = h_d / dq_max`` and ``u = h_u /
    dq_max``."""

    w_prev: float
    up: float
    down: float
    d: float
    u: float


def scaled_state(params: ParameterSet, n_steps: int, q: float, dq_prev: float) -> ScaledState:
    """The state ``(q, dq_prev)`` of ``params`` in the programs' units."""
    v, dt, cap = params.dq_max, params.dt, n_steps + 1.0
    h_d, h_u = command_steps(params)
    return ScaledState(
        w_prev=dq_prev / v,
        up=min((params.q_max - q) / (v * dt), cap),
        down=min((q - params.q_min) / (v * dt), cap),
        d=h_d / v,
        u=h_u / v,
    )


def residual(w: np.ndarray, s: ScaledState) -> float:
    """The largest violation by the commands ``w`` (programs' units) of any row of the
    truncated problem: velocity, command change (from ``w_prev``), position (the sums of the
    commands) and rest."""
    w = np.asarray(w, dtype=float)
    change = np.diff(np.concatenate([[s.w_prev], w]))
    p = np.cumsum(w)
    worst = max(
        float(np.max(np.abs(w))) - 1.0,
        float(np.max(change)) - s.u,
        -s.d - float(np.min(change)),
        float(np.max(p)) - s.up,
        -s.down - float(np.min(p)),
        abs(float(w[-1])),
    )
    return max(worst, 0.0)


def tolerance(params: ParameterSet, n_steps: int, solver: str, gap: str) -> Tolerance:
    """:data:`TOLERANCE` ``dq_max``, with the argument of the module docstring at the
    oracle's accepted residual; ``gap`` says what bounds the solver's duality gap."""
    eps = accepted_residual(n_steps)
    return Tolerance(
        TOLERANCE * params.dq_max,
        f"{solver}: every answer's rows are recomputed from its commands and accepted at a "
        f"residual eps <= {eps:.3g} (units dq_max and dq_max dt); such an answer is feasible "
        "for the limits relaxed by eps, whose upper end exceeds the true one by at most "
        f"eps (1 + N / 2) dq_max = {eps * (1 + n_steps / 2) * params.dq_max:.3g} rad/s "
        f"(N = {n_steps}: the braking ramp min_j R / (j + 1) + h j / 2 grows by eps (1 + "
        f"j / 2), j <= N); {gap}. Tolerance {TOLERANCE:g} dq_max = "
        f"{TOLERANCE * params.dq_max:.3g} rad/s.",
    )


class VelocityHorizonOracle(Oracle):
    """The truncated problem with rest at ``N`` (module docstring), solved by a back end:
    :meth:`build` once, :meth:`attempt` per solve, sense and settings.

    Args:
        params: A velocity set.
        n_steps: Horizon ``N`` (default :func:`horizon_steps`).
    """

    state_names = VELOCITY_STATE_NAMES
    #: The number of settings :meth:`attempt` takes, tried in order until an answer passes
    #: :func:`residual` within :func:`accepted_residual` or the program is infeasible.
    N_ATTEMPTS: ClassVar[int] = 2

    def __init__(self, params: ParameterSet, n_steps: int | None = None) -> None:
        if not is_velocity_set(params):
            raise ValueError(f"parameter set {params.name!r} is not a velocity set")
        super().__init__(params)
        self.n_steps = horizon_steps(params) if n_steps is None else int(n_steps)
        if self.n_steps < 1:
            raise ValueError(f"the horizon needs at least one step, got n_steps={n_steps}")
        self.build()

    @abstractmethod
    def build(self) -> None:
        """Compile the programs (called once, by the constructor)."""

    @abstractmethod
    def attempt(self, s: ScaledState, sense: str, index: int) -> tuple[np.ndarray | None, str]:
        """The commands ``w`` of one solve (``sense`` of ``w_0``) with the settings
        ``index``: ``(w, OK)``, ``(None, INFEASIBLE)`` or ``(None, the failure)``; solver
        errors are returned, not raised."""

    def _solve_sense(self, s: ScaledState, sense: str) -> tuple[float, str]:
        """The optimal ``v_0`` of ``sense`` [rad/s] from the first attempt that passes the
        residual check or proves infeasibility, else every attempt's failure."""
        failures = []
        limit = accepted_residual(self.n_steps)
        for index in range(self.N_ATTEMPTS):
            w, status = self.attempt(s, sense, index)
            interrupt.check()  # CasADi aborts a solve on Ctrl-C but swallows the exception
            if status == INFEASIBLE:
                return math.nan, INFEASIBLE
            if w is not None:
                eps = residual(w, s)
                if eps <= limit:
                    return float(w[0]) * self.params.dq_max, OK
                status = f"residual {eps:.3g} above {limit:.3g}"
            failures.append(status)
        return math.nan, f"{self.name} {sense}: {'; retried: '.join(failures)}"

    def solve(self, *state: float) -> OracleResult:
        """Both ends at ``(q, dq_prev)``; a position outside ``[q_min, q_max]`` is infeasible
        without a solve (the kernel holds ``q`` inside the limits), and an infeasible or
        failed first solve ends the state."""
        start = time.perf_counter()
        q, dq_prev = self.state_values(state)
        values: dict[str, float] = {}
        status = OK
        if not self.params.q_min <= q <= self.params.q_max:
            status = INFEASIBLE
        else:
            s = scaled_state(self.params, self.n_steps, q, dq_prev)
            for sense in SENSES:
                values[sense], status = self._solve_sense(s, sense)
                if status != OK:
                    break
        ok = status == OK
        return OracleResult(
            lb=values["min"] if ok else math.nan,
            ub=values["max"] if ok else math.nan,
            status=status,
            solve_time=time.perf_counter() - start,
        )
