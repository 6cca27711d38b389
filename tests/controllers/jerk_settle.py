"""The marker of the tests that need the jerk-limited settling bounds
(``core.JerkAccBoundsCalculator(..., settle=True)``), written apart from the controllers:
they run once that API is there and are skipped, saying why, before."""

import inspect

import pytest

import core

needs_jerk_settle = pytest.mark.skipif(
    "settle" not in inspect.signature(core.JerkAccBoundsCalculator).parameters,
    reason="core.JerkAccBoundsCalculator has no settle= yet (written apart, to be merged)",
)
