"""Test doubles shared by the campaign, certify and executor tests.

:class:`DoubleOracle` is the closed form itself (``infeasible`` outside ``Vc``): it tests the
campaign's machinery, not the mathematics, and its ``mode`` injects the failures a real
oracle can have. The factories are module-level so that process pools and Dask workers can
unpickle them by reference (``tests.verify.conftest``). :func:`forge` edits a stored row as a
careful forger would.
"""

from __future__ import annotations

import math
import sqlite3
import time
from pathlib import Path

import core
from verify.oracles.base import Oracle, OracleResult, Tolerance
from verify.status import INFEASIBLE
from verify.store import row_digest

#: The paper's Fig. 3 joint as a configuration file, for the command-line tests.
FIG3_TOML = """
[[parameter_sets]]
name = "fig3"
q_min = -0.5
q_max = 0.5
dq_max = 2.0
ddq_max = 10.0
dt = 0.1
"""

#: Oracle name -> the double's mode.
MODES = {
    "double": "exact",
    "other": "exact",
    "ipopt": "exact",
    "socp": "exact",
    "dense": "exact",
    "flaky": "flaky",
    "raising": "raising",
    "broken": "broken",
    "biased": "biased",
    "slow": "exact",
}


class DoubleOracle(Oracle):
    """The closed form, ``infeasible`` outside Vc; ``mode`` injects failures.

    ``flaky``: a solver failure at the velocity limit; ``raising``: an exception at the
    corner ``(q_max, 0)``; ``broken``: the constructor raises; ``biased``: ``ub`` off by 1e-3.
    """

    name = "double"

    def __init__(self, params, mode="exact", n_steps=None, delay=0.0):
        super().__init__(params)
        if mode == "broken":
            raise RuntimeError("cannot build")
        self.mode, self.n_steps, self.delay = mode, n_steps, delay

    def tolerance(self):
        return Tolerance(1e-9, f"test double ({self.mode})")

    def solve(self, *state):
        q, dq = state
        if self.delay:
            time.sleep(self.delay)
        p = self.params
        if self.mode == "flaky" and abs(dq) == p.dq_max:
            return OracleResult(math.nan, math.nan, status="Maximum_Iterations_Exceeded")
        if self.mode == "raising" and dq == 0.0 and q == p.q_max:
            raise ZeroDivisionError("corner")
        if not core.is_viable([q], [dq], p.limits)[0]:
            return OracleResult(math.nan, math.nan, status=INFEASIBLE, solve_time=1e-4)
        lb, ub = core.acc_bounds([q], [dq], p.limits, p.dt)
        shift = 1e-3 if self.mode == "biased" else 0.0
        return OracleResult(
            float(lb[0]),
            float(ub[0]) + shift,
            float(lb[0]) - 1.0,
            float(ub[0]) + 1.0,
            solve_time=1e-4,
        )


def double_factory(name, params, **options):
    """``build_oracle`` for the doubles: the mode by name (``slow`` sleeps 20 ms a state)."""
    delay = 0.02 if name == "slow" else 0.0
    return DoubleOracle(params, MODES[name], delay=delay, **options)


def socp_factory(name, params, **options):
    """The real SOCP oracle, whatever the name (a campaign of one real oracle)."""
    from verify.oracles.socp import SocpHorizonOracle

    return SocpHorizonOracle(params, **options)


def forge(store: Path, column: str, value: float, state_index: int) -> None:
    """Edit a row *and* recompute its digest, as a careful forger would."""
    with sqlite3.connect(store) as connection:
        connection.execute(
            f"UPDATE results SET {column} = ? WHERE state_index = ?", (value, state_index)
        )
        names = [c[1] for c in connection.execute("PRAGMA table_info(results)")][:-1]
        row = connection.execute(
            f"SELECT {', '.join(names)} FROM results WHERE state_index = ?", (state_index,)
        ).fetchone()
        connection.execute(
            "UPDATE results SET digest = ? WHERE state_index = ?", (row_digest(row), state_index)
        )
