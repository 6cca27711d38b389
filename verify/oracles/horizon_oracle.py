"""The base class of the oracles that solve problem (4) truncated at ``N`` steps.

A horizon oracle is built once per parameter set (its solver problems are compiled in
:meth:`HorizonOracle.build`) and solves each state four times: ``a_0`` maximised and
minimised for the *outer* variant (no terminal constraint) and the *inner* one
(``dq_N = 0``), see :mod:`verify.oracles.horizon_problem`. What differs between back ends is how one
attempt at one of these solves runs (:meth:`HorizonOracle.attempt`) and which attempts are
tried in order (:attr:`HorizonOracle.attempts`); the frame, the exact step-0 interval, the
order of the solves, the retries and the result are shared here.

Solver settings are two class attributes a subclass sets: :attr:`HorizonOracle.DEFAULT_OPTIONS`
(the back end's settings) and :attr:`HorizonOracle.RETRY_OPTIONS` (overrides of them tried,
in order, after an attempt neither optimal nor infeasible); :meth:`HorizonOracle.option_sets`
merges them. A program with other numerics (the robust programs of
:mod:`verify.models.robust.horizon`) tunes both in its subclass, not the retry loop.
The state a program starts from is :meth:`HorizonOracle.start`: the nominal one is the
state itself in the near-limit frame with the exact step-0 interval of ``a_0``.
"""

from __future__ import annotations

import itertools
import time
from abc import abstractmethod
from collections.abc import Sequence
from typing import Any, ClassVar

from verify import interrupt
from verify.oracles.base import INFEASIBLE, OK, Oracle, OracleResult
from verify.oracles.horizon_problem import (
    VARIANTS,
    first_step_bounds,
    frame_limits,
    horizon_length,
    horizon_result,
    in_feasible_set,
    to_frame,
)
from verify.oracles.step_units import StepUnits, program_units
from verify.sets.definition import ParameterSet

#: The senses of the optimisation of ``a_0``.
SENSES = ("max", "min")


class HorizonOracle(Oracle):
    """Truncated (4) at ``n_steps`` steps (default ``N*``): 4 solves per state.

    Args:
        params: The parameter set.
        n_steps: Horizon ``N`` (default ``params.stopping_steps``, i.e. ``N*``).
        solver_options: Override entries of :attr:`DEFAULT_OPTIONS` (e.g. ``{"max_iter": 1}``).
    """

    #: The back end's solver settings.
    DEFAULT_OPTIONS: ClassVar[dict[str, Any]]
    #: Overrides of the settings, tried in order after an attempt that is neither optimal
    #: nor infeasible (each on top of the settings, not of the previous retry).
    RETRY_OPTIONS: ClassVar[tuple[dict[str, Any], ...]] = ()

    def __init__(
        self,
        params: ParameterSet,
        n_steps: int | None = None,
        solver_options: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(params)
        self.n_steps = horizon_length(params, n_steps)
        self.solver_options = {**self.DEFAULT_OPTIONS, **(solver_options or {})}
        #: The limits in the near-limit frame (:func:`verify.oracles.horizon_problem.frame_limits`).
        self.limits = frame_limits(params)
        #: The units the back end writes its programs in (:meth:`program_units`), and the
        #: frame limits and time step in them.
        self.units = self.program_units()
        self.program_limits = self.units.limits(self.limits)
        self.program_dt = params.dt / self.units.time
        self.build()

    def program_units(self) -> StepUnits:
        """The units of the programs: step units outside the magnitudes the solvers'
        settings were tuned on, SI inside (:func:`verify.oracles.step_units.program_units`). A
        back end writes its programs with :attr:`program_limits` and :attr:`program_dt`,
        converts the state and step-0 interval in :meth:`prepare` and the optimal ``a_0``
        back in :meth:`attempt` (by :attr:`units`)."""
        p = self.params
        return program_units(p.q_max - p.q_min, p.dq_max, p.ddq_max, p.dt)

    def in_program_units(
        self, q0: float, dq0: float, a0: tuple[float, float]
    ) -> tuple[float, float, tuple[float, float]]:
        """A frame state and step-0 interval in the units of the programs."""
        u = self.units
        return q0 / u.position, dq0 / u.velocity, (a0[0] / u.acceleration, a0[1] / u.acceleration)

    def option_sets(self) -> tuple[dict[str, Any], ...]:
        """The settings, then each of :attr:`RETRY_OPTIONS` on top of them."""
        return (self.solver_options, *({**self.solver_options, **o} for o in self.RETRY_OPTIONS))

    @property
    def attempts(self) -> Sequence[Any]:
        """The attempts at one solve, tried in order until one is optimal or infeasible.

        By default one per entry of :meth:`option_sets`.
        """
        return self.option_sets()

    @abstractmethod
    def build(self) -> None:
        """Compile the solver problems of both variants (called once, by the constructor)."""

    @abstractmethod
    def prepare(self, q0: float, dq0: float, a0: tuple[float, float]) -> None:
        """Set the frame state ``(q0, dq0)`` and the step-0 interval ``a0`` for the solves."""

    @abstractmethod
    def attempt(self, variant: str, sense: str, attempt: Any) -> tuple[float, str]:
        """One try at ``sense(a_0)`` of ``variant``: ``(value, OK)``, ``(nan, INFEASIBLE)``
        or ``(nan, description of the failure)``; solver errors are returned, not raised."""

    def _solve_one(self, variant: str, sense: str) -> tuple[float, str]:
        """The first attempt that is optimal or infeasible, else every attempt's failure.

        Raises:
            KeyboardInterrupt: a signal arrived during an attempt (:mod:`verify.interrupt`).
        """
        failures = []
        value = float("nan")
        for attempt in self.attempts:
            value, status = self.attempt(variant, sense, attempt)
            interrupt.check()  # CasADi aborts a solve on Ctrl-C but swallows the exception
            if status in (OK, INFEASIBLE):
                return value, status
            failures.append(status)
        return value, f"{self.name} {variant} {sense}: {'; retried: '.join(failures)}"

    def start(self, q: float, dq: float) -> tuple[float, float, bool, tuple[float, float]] | None:
        """``(q0, dq0, mirrored, a0)``: the frame state and step-0 interval of ``a_0``.

        ``None`` when the state is outside ``F`` or the interval is empty (infeasible
        without a solve).
        """
        if not in_feasible_set(q, dq, self.params.limits):
            return None
        q0, dq0, mirrored = to_frame(q, dq, self.params)
        a0 = first_step_bounds(q0, dq0, self.limits, self.params.dt)
        return (q0, dq0, mirrored, a0) if a0[0] <= a0[1] else None

    def solve(self, *state: float) -> OracleResult:
        start = time.perf_counter()
        state_values = self.state_values(state)
        q, dq = state_values[0], state_values[1]
        self.take_state(state_values)
        status, mirrored = INFEASIBLE, False
        begin = self.start(q, dq)
        if begin is not None:
            q0, dq0, mirrored, a0 = begin
            status = OK
            self.prepare(q0, dq0, a0)
        values, status = self.solve_variants(status)
        return horizon_result(values, status, mirrored, start)

    def take_state(self, values: tuple[float, ...]) -> None:
        """Record the values of the state beyond ``(q, dq)`` before the solve (none here)."""

    def solve_variants(self, status: str) -> tuple[dict[tuple[str, str], float], str]:
        """The optimal ``a_0`` of each ``(variant, sense)`` at the prepared state, and the
        status: nothing is solved unless ``status`` is ``OK`` on entry, and the first solve
        that is not optimal ends the solves."""
        values: dict[tuple[str, str], float] = {}
        # Outer first: it relaxes the inner problem, so its infeasibility ends the solve.
        for variant, sense in itertools.product(VARIANTS, SENSES):
            if status != OK:
                break
            values[variant, sense], status = self._solve_one(variant, sense)
        return values, status
