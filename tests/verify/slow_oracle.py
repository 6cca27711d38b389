"""The dense-time oracle made slow, for CLI runs that must still be running when a second
run, a signal or a kill arrives.

``python -m tests.verify.slow_oracle ARGS`` (from the repository root) is
``python -m verify ARGS`` with this oracle registered as ``slow``: real numbers, real CLI.
"""

from __future__ import annotations

import sys
import time

import verify.oracles
from verify.commands import main
from verify.oracles.dense_time import DenseTimeOracle

#: Seconds added to every solve.
DELAY = 0.05


class SlowDenseOracle(DenseTimeOracle):
    """:class:`DenseTimeOracle`, ``DELAY`` seconds slower per state."""

    def solve(self, *state):
        time.sleep(DELAY)
        return super().solve(*state)


if __name__ == "__main__":
    verify.oracles.ORACLES["slow"] = "tests.verify.slow_oracle:SlowDenseOracle"
    sys.exit(main())
