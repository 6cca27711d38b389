"""The output directory's lock (verify.output) and concurrent, killed and interrupted runs of
the real CLI (the dense-time oracle slowed down by tests/verify/slow_oracle.py)."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.verify.conftest import FIG3_TOML as FIG3
from verify.artifacts.certificate import Certificate
from verify.output import LOCK_NAME, LockError, OutputLock, check_out_dir
from verify.store import STORE_NAME

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]


def test_second_holder_is_refused_naming_the_first(tmp_path):
    with OutputLock(tmp_path, "certify"):
        holder = json.loads((tmp_path / LOCK_NAME).read_text())
        assert holder == {"pid": os.getpid(), "command": "certify"}
        with pytest.raises(LockError) as error, OutputLock(tmp_path, "audit"):
            pass
        assert str(error.value) == (
            f"{tmp_path} is in use by process {os.getpid()} (certify); wait for it to finish "
            "or choose another --out"
        )
    assert not (tmp_path / LOCK_NAME).exists()
    with OutputLock(tmp_path, "audit"):  # released: free again
        pass


def test_stale_lock_file_is_taken_over(tmp_path):
    (tmp_path / LOCK_NAME).write_text(json.dumps({"pid": 999999, "command": "certify"}))
    notes = []
    with OutputLock(tmp_path, "certify", notes.append):
        assert json.loads((tmp_path / LOCK_NAME).read_text())["pid"] == os.getpid()
    assert notes == [
        "took over the lock left by process 999999 (certify), which no longer holds it"
    ]


def test_check_out_dir_writes_nothing(tmp_path):
    check_out_dir(tmp_path / "a" / "b")
    assert list(tmp_path.iterdir()) == []


def slow_certify(out: Path, config: Path, *extra: str, samples: int = 60) -> list[str]:
    """A real certify run of about ``samples * DELAY`` = 3 s, which commits every 2 s."""
    return [
        sys.executable,
        "-m",
        "tests.verify.slow_oracle",
        "certify",
        "--out",
        str(out),
        "--config",
        str(config),
        "--samples",
        str(samples),
        "--chunk-size",
        "2",
        "--workers",
        "1",
        "--oracles",
        "slow",
        "--no-progress",
        *extra,
    ]


def run(command: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300)


def wait_for(process: subprocess.Popen, out: Path, tasks: int = 0) -> None:
    """Until the running campaign holds its lock and has committed ``tasks`` tasks."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if (out / LOCK_NAME).exists():
            try:
                store = f"file:{out / STORE_NAME}?mode=ro"  # polling never creates the store
                with sqlite3.connect(store, uri=True) as connection:
                    if connection.execute("SELECT COUNT(*) FROM tasks").fetchone()[0] >= tasks:
                        return
            except sqlite3.Error:
                pass
        time.sleep(0.05)
    raise AssertionError("the campaign finished or stalled before the expected point")


@pytest.fixture
def config(tmp_path) -> Path:
    path = tmp_path / "fig3.toml"
    path.write_text(FIG3)
    return path


def test_second_run_into_a_directory_in_use_exits_2_and_first_completes(tmp_path, config):
    out = tmp_path / "out"
    first = subprocess.Popen(
        slow_certify(out, config), cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    try:
        wait_for(first, out)
        second = run(slow_certify(out, config, "--force"))  # would replace: the lock refuses
        assert second.returncode == 2 and "Traceback" not in second.stderr
        assert second.stderr.strip().splitlines()[-1] == (
            f"certify: error: {out} is in use by process {first.pid} (certify); wait for it to "
            "finish or choose another --out"
        )
        stdout, stderr = first.communicate(timeout=300)
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    assert first.returncode == 0, stderr.decode()
    assert b"certified: true" in stdout
    assert not (out / LOCK_NAME).exists()


def test_kill_9_then_resume_gives_the_identical_certificate(tmp_path, config):
    out = tmp_path / "killed"
    process = subprocess.Popen(slow_certify(out, config), cwd=ROOT, stderr=subprocess.DEVNULL)
    try:
        wait_for(process, out, tasks=3)
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert process.returncode == -signal.SIGKILL
    assert (out / LOCK_NAME).exists()  # left behind by the killed run, but not held
    resumed = run(slow_certify(out, config, "--resume"))
    assert resumed.returncode == 0, resumed.stderr
    assert f"took over the lock left by process {process.pid} (certify)" in resumed.stderr
    full = run(slow_certify(tmp_path / "full", config))
    assert full.returncode == 0
    assert (
        Certificate.read(out).without_timing()
        == Certificate.read(tmp_path / "full").without_timing()
    )


def test_interrupt_exits_130_with_one_line(tmp_path, config):
    out = tmp_path / "out"
    process = subprocess.Popen(
        slow_certify(out, config), cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    try:
        wait_for(process, out)
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert process.returncode == 130
    text = stderr.decode()
    assert "Traceback" not in text
    assert text.strip().splitlines()[-1] == (
        f"certify: interrupted; finished tasks are in {out}/campaign.sqlite, rerun with "
        "--resume (and the same options) to continue"
    )
    assert not (out / LOCK_NAME).exists()


def test_ctrl_c_to_the_process_group_with_a_worker_pool(tmp_path, config):
    """A terminal's Ctrl-C reaches every worker too: they ignore it, the run exits 130 with
    its one line and no worker prints a traceback."""
    out = tmp_path / "out"
    command = [
        sys.executable,
        "-m",
        "verify",
        "certify",
        "--out",
        str(out),
        "--config",
        str(config),
        "--samples",
        "2000",
        "--chunk-size",
        "5",
        "--workers",
        "2",
        "--oracles",
        "dense",
        "--no-progress",
    ]
    process = subprocess.Popen(
        command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
    )
    try:
        wait_for(process, out)
        time.sleep(1.0)  # the pool is up and solving
        os.killpg(process.pid, signal.SIGINT)
        _, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    text = stderr.decode()
    assert process.returncode == 130, text
    assert "Traceback" not in text and "KeyboardInterrupt" not in text
    assert text.strip().splitlines()[-1].startswith("certify: interrupted; finished tasks are in")
