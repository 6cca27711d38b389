"""The kernel's compilation: a process compiles only the entry points it calls, says so on
the ``core`` logger, and a second process loads them from the disk cache silently."""

import importlib
import pkgutil
import subprocess
import sys

import pytest

import core
from core import warm
from core.kernel import jit

pytestmark = pytest.mark.slow

_CALL = """
import numpy as np, core
limits = core.JointLimits(-1.0, 1.0, 2.0, 10.0)
print(core.AccBoundsCalculator(limits, 0.01)(np.zeros(1), np.zeros(1)))
"""


def _run(code: str, cache_dir) -> subprocess.CompletedProcess:
    env = {"NUMBA_CACHE_DIR": str(cache_dir), "PATH": "/usr/bin:/bin"}
    return subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )


def test_a_call_compiles_only_its_entry_and_a_second_process_loads_it(tmp_path):
    first = _run(_CALL, tmp_path)
    assert "[-10.]" in first.stdout
    compiled = [line for line in first.stderr.splitlines() if "compiling" in line]
    assert compiled == [
        f"core: compiling fill_state for this machine (a few seconds, once: cached in "
        f"{compiled[0].rsplit('cached in ', 1)[1]}"
    ]
    assert str(tmp_path) in compiled[0]
    second = _run(_CALL, tmp_path)
    assert second.stdout == first.stdout
    assert "compiling" not in second.stderr


def test_warm_up_lists_every_entry_point_of_the_kernel():
    """Every entry point defined anywhere in ``core`` (every module imported, whatever model
    folder it is in) is one of ``warm.entries()``, and nothing else is."""
    modules = [
        importlib.import_module(info.name) for info in pkgutil.walk_packages(core.__path__, "core.")
    ]
    decorated = {
        name for m in modules for name, value in vars(m).items() if isinstance(value, jit.Entry)
    }
    assert {e.__name__ for e in warm.entries()} == decorated
    assert {"fill_state", "fill_jerk_state", "fill_bounds_parallel"} <= decorated
    # Every entry point is compiled for its one signature.
    for entry in warm.entries():
        assert [str(s) for s in entry.dispatcher.signatures] != []
        assert len(entry.dispatcher.signatures) == 1
        assert entry.is_cached()
