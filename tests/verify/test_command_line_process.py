"""``python -m verify`` as a process: a signal at any moment, even before a command's
handlers are installed, is exit 130 and one line; a read-only install with an unwritable
``HOME`` still compiles the kernel (slow: subprocesses)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]


def catches_sigterm(pid: int) -> bool:
    """Whether process ``pid`` has a handler for SIGTERM (``SigCgt`` of ``/proc/PID/status``):
    Python installs none of its own, so it is the command line's first one."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    return False


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("delay", [0.0, 0.1, 0.3])
def test_a_signal_early_in_the_run_is_exit_130_and_one_line(tmp_path, signum, delay):
    """Sent ``delay`` after the first handler is in place: while Python imports the command
    line, numba or the solvers, or parses the arguments (within the first 0.2 s or so)."""
    argv = [sys.executable, "-m", "verify", "certify", "--quick", "--workers", "1"]
    process = subprocess.Popen(
        [*argv, "--no-progress", "--out", str(tmp_path / "out")],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    start = time.monotonic()
    while not catches_sigterm(process.pid) and time.monotonic() - start < 60:
        time.sleep(0.001)
    time.sleep(delay)
    process.send_signal(signum)
    _, err = process.communicate(timeout=120)
    # The one line of the interruption, after certify's own opening line if it got that far.
    lines = [line for line in err.strip().splitlines() if " parameter sets x " not in line]
    assert process.returncode == 130, err[-2000:]
    assert len(lines) == 1 and "interrupted" in lines[0], lines
    assert "Traceback" not in err and "Exception" not in err
    if delay == 0.0:  # before the command runs: the first handler, not the command's
        assert lines == ["python -m verify: interrupted"]


def test_a_read_only_install_with_an_unwritable_home_still_compiles(tmp_path):
    """Neither the package's ``__pycache__`` (a file blocks each one) nor ``HOME`` (under a
    file) can hold numba's cache: the kernel is compiled into a directory of the process,
    removed at its exit, and the bounds are Algorithm 3's (the Fig. 3 box at rest)."""
    copy = tmp_path / "install"
    shutil.copytree(ROOT / "core", copy / "core", ignore=shutil.ignore_patterns("__pycache__"))
    for directory in [copy / "core", *(p for p in (copy / "core").rglob("*") if p.is_dir())]:
        (directory / "__pycache__").write_text("not a directory")
    temp = tmp_path / "tmp"
    temp.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "XDG_"))}
    env.update(HOME="/dev/null", TMPDIR=str(temp), PYTHONPATH=str(copy))
    code = (
        "import core; lb, ub = core.acc_bounds([0.0], [0.0], core.JointLimits("
        "q_min=-0.5, q_max=0.5, dq_max=2.0, ddq_max=10.0), 0.1); print(lb[0], ub[0])"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.split() == ["-10.0", "10.0"]
    assert list(temp.iterdir()) == []  # the process's cache directory is gone
