"""Benchmarks of the first call of each calculator in a new process: the kernel compiled
(an empty disk cache) or loaded (a warm one).

Each entry runs a fresh interpreter that imports :mod:`core`, builds one calculator for a
7-joint arm and calls it once; the time is taken inside that process, from before
``import numpy`` to the first result (interpreter start excluded). Cold: ``NUMBA_CACHE_DIR``
is an empty directory, so the entry points the call needs are compiled
(:class:`core.kernel.jit.Entry` compiles only those). Warm: the same directory after one
run, so their machine code is loaded from disk. The warm time is the entry's figure and the
cold one its baseline, so ``ratio`` is what the cache saves.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

import numpy as np

from .entries import Entry
from .timing import Timing

#: What a new process runs: ``argv[1]`` names the calculator; seconds as JSON on stdout.
_FIRST_CALL = """
import json, sys, time
start = time.perf_counter()
import numpy as np
import core
imported = time.perf_counter()
n = 7
limits = core.JointLimits(np.full(n, -2.0), np.full(n, 2.0), np.full(n, 2.0), 12.0)
state = (np.zeros(n), np.zeros(n))
if sys.argv[1] == "robust":
    calculator = core.RobustAccBoundsCalculator(limits, 0.01, core.ErrorBounds(ddq=0.5))
elif sys.argv[1] == "jerk":
    jerk = core.JointLimits(limits.q_min, limits.q_max, limits.dq_max, 12.0, dddq_max=5000.0)
    calculator, state = core.JerkAccBoundsCalculator(jerk, 0.001), (*state, np.zeros(n))
else:
    calculator = core.AccBoundsCalculator(limits, 0.01)
calculator(*state)
done = time.perf_counter()
print(json.dumps({"import": imported - start, "first_call": done - start}))
"""

#: The calculators timed, by entry name: (argument of the script, what is built).
CALCULATORS = {
    "core_first_call": ("nominal", "AccBoundsCalculator (Algorithm 3)"),
    "robust_first_call": ("robust", "RobustAccBoundsCalculator"),
    "jerk_first_call": ("jerk", "JerkAccBoundsCalculator"),
}


def _run(model: str, cache_dir: str) -> dict:
    env = os.environ | {"NUMBA_CACHE_DIR": cache_dir}
    result = subprocess.run(
        [sys.executable, "-c", _FIRST_CALL, model],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(result.stdout)


def first_call(name: str, quick: bool = False) -> Entry:
    """The entry ``name`` of :data:`CALCULATORS`: warm-cache first call, cold as baseline."""
    model, built = CALCULATORS[name]
    with tempfile.TemporaryDirectory() as cache_dir:
        cold = [_run(model, cache_dir)]
        warm = [_run(model, cache_dir) for _ in range(2 if quick else 5)]
    if not quick:
        with tempfile.TemporaryDirectory() as cache_dir:
            cold.append(_run(model, cache_dir))
    return Entry(
        name,
        f"import core + {built} + first 7-joint call in a new process, kernel loaded from a "
        "warm disk cache",
        Timing.from_samples([run["first_call"] for run in warm]),
        1,
        "process",
        "the same with a cold (empty) cache: the entry points it calls are compiled",
        Timing.from_samples([run["first_call"] for run in cold]),
        1,
        extra={"import_core": {"median": float(np.median([run["import"] for run in warm]))}},
    )


def core_first_call(quick: bool = False) -> Entry:
    """Algorithm 3's calculator (:func:`first_call`)."""
    return first_call("core_first_call", quick)


def robust_first_call(quick: bool = False) -> Entry:
    """The robust calculator (:func:`first_call`)."""
    return first_call("robust_first_call", quick)


def jerk_first_call(quick: bool = False) -> Entry:
    """The jerk-limited calculator (:func:`first_call`)."""
    return first_call("jerk_first_call", quick)
