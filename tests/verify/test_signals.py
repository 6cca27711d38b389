"""Ctrl-C and SIGTERM end every command with exit 130 (verify.interrupt), Ipopt included: a
real Ipopt solve that CasADi aborts on the signal, real CLI runs sent signals, and the store
of an interrupted campaign resumed to the certificate of an uninterrupted run."""

from __future__ import annotations

import importlib
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from tests.verify.conftest import DoubleOracle
from tests.verify.test_lock import wait_for
from verify import interrupt
from verify.artifacts.certificate import Certificate
from verify.campaign import CampaignConfig, run_campaign
from verify.claims import paper as paper_claims
from verify.commands import COMMANDS, main
from verify.oracles.ipopt import IpoptHorizonOracle
from verify.output import LOCK_NAME
from verify.sets.definition import ParameterSet

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]

#: The Fig. 3 joint at dt = 1 ms: N* = 202 steps, about a quarter of a second of Ipopt per
#: state, so a signal almost surely arrives inside a solve.
LONG_HORIZON_TOML = """
[[parameter_sets]]
name = "fig3_1ms"
q_min = -0.5
q_max = 0.5
dq_max = 2.0
ddq_max = 10.0
dt = 0.001
"""

#: Generous liveness limit [s] for a signalled process to exit (the runs take far longer).
EXIT_WITHIN = 30


def signal_soon(signum: int, delay: float = 0.5) -> threading.Timer:
    timer = threading.Timer(delay, os.kill, (os.getpid(), signum))
    timer.start()
    return timer


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_inside_an_ipopt_solve_raises(signum):
    """CasADi aborts Ipopt on the signal and swallows the KeyboardInterrupt (the solve
    returns NonIpopt_Exception_Thrown and the retry loop would go on): the oracle raises."""
    oracle = IpoptHorizonOracle(ParameterSet("long", -0.5, 0.5, 2.0, 10.0, 0.0002))
    solved = 0
    with interrupt.handling(), pytest.raises(KeyboardInterrupt):
        timer = signal_soon(signum)
        try:
            for _ in range(40):  # about 40 s uninterrupted
                oracle.solve(0.3, 1.0)
                solved += 1
        finally:
            timer.cancel()
    assert solved <= 2  # stopped at the signal, not after the loop
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    assert not interrupt.received()


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_sigterm_ends_every_command_with_130(command, tmp_path, monkeypatch, capsys):
    module = importlib.import_module(f"verify.commands.{COMMANDS[command][0]}")

    def run(args):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(60)
        return 0

    monkeypatch.setattr(module, "run", run)
    argv = [command, "--out", str(tmp_path / "out")]
    if command in ("study", "simulate"):
        argv.insert(1, {"study": "horizon", "simulate": "joint-space"}[command])
    assert main(argv) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == f"{command}: interrupted"


def test_a_swallowed_signal_still_ends_the_command_with_130(tmp_path, monkeypatch, capsys):
    """A command that returns after a solver swallowed the signal exits 130, not its code."""
    module = importlib.import_module("verify.commands.claims")

    def run(args):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(60)
        except KeyboardInterrupt:
            pass  # what CasADi does
        return 1

    monkeypatch.setattr(module, "run", run)
    assert main(["claims", "--out", str(tmp_path)]) == 130
    assert capsys.readouterr().err.strip() == "claims: interrupted"


def certify(out: Path, config: Path, *extra: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "verify",
        "certify",
        "--out",
        str(out),
        "--config",
        str(config),
        "--oracles",
        "ipopt",
        "--no-progress",
        *extra,
    ]


def stop(process: subprocess.Popen, signum: int, group: bool = False) -> str:
    """Send ``signum`` and return the stderr of the exit (within :data:`EXIT_WITHIN`)."""
    try:
        if group:
            os.killpg(process.pid, signum)
        else:
            process.send_signal(signum)
        _, stderr = process.communicate(timeout=EXIT_WITHIN)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    return stderr.decode()


@pytest.fixture
def long_config(tmp_path) -> Path:
    path = tmp_path / "long.toml"
    path.write_text(LONG_HORIZON_TOML)
    return path


def test_certify_with_ipopt_alone_stops_at_ctrl_c_and_resumes(tmp_path, long_config):
    """The case of the report: the first Ctrl-C during an Ipopt solve used to be swallowed
    (recorded as a solver failure, the run went on and exited 1). Twelve tasks: the signal
    comes after the first."""
    options = ("--samples", "24", "--chunk-size", "2", "--workers", "1")
    out = tmp_path / "out"
    process = subprocess.Popen(
        certify(out, long_config, *options),
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    wait_for(process, out, tasks=1)
    text = stop(process, signal.SIGINT)
    assert process.returncode == 130, text
    assert "Traceback" not in text
    assert text.strip().splitlines()[-1].startswith("certify: interrupted; finished tasks are in")
    assert not (out / LOCK_NAME).exists()
    resumed = subprocess.run(
        certify(out, long_config, *options, "--resume"), cwd=ROOT, capture_output=True, text=True
    )
    assert resumed.returncode == 0, resumed.stderr
    full = subprocess.run(
        certify(tmp_path / "full", long_config, *options), cwd=ROOT, capture_output=True
    )
    assert full.returncode == 0
    resumed_certificate = Certificate.read(out)
    assert resumed_certificate.certified
    assert resumed_certificate.without_timing() == (
        Certificate.read(tmp_path / "full").without_timing()
    )


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_does_not_wait_for_the_running_tasks_of_a_worker_pool(
    tmp_path, long_config, signum
):
    """Tasks of 200 states (about 30 s of Ipopt each) on two workers: a signal to the process
    group (workers ignore Ctrl-C, SIGTERM ends them) ends the run at once (the workers are
    killed, not waited for), without leftovers."""
    out = tmp_path / "out"
    process = subprocess.Popen(
        certify(out, long_config, "--samples", "400", "--chunk-size", "200", "--workers", "2"),
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    wait_for(process, out)
    time.sleep(3.0)  # the workers are up and solving
    text = stop(process, signum, group=True)
    assert process.returncode == 130, text
    assert "Traceback" not in text
    assert text.strip().splitlines()[-1].startswith("certify: interrupted; finished tasks are in")
    assert not group_alive(process.pid, within=5.0)  # no worker outlives the run


def group_alive(group: int, within: float) -> bool:
    """Whether a process of ``group`` is still there after ``within`` seconds (the resource
    tracker of multiprocessing ends when the run's pipe closes, a moment after it)."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return False
        time.sleep(0.05)
    return True


@pytest.mark.parametrize(
    "argv",
    [("bench", "--quick"), ("simulate", "joint-space", "--quick"), ("all", "--quick")],
    ids=["bench", "simulate", "all"],
)
def test_sigterm_to_a_real_command_exits_130(tmp_path, argv):
    """SIGTERM used to end bench and simulate with 143; ``all`` stops at the interrupted
    stage instead of going on with the next."""
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "verify", *argv, "--out", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    deadline = time.monotonic() + 120
    while not out.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)  # --out exists once the command runs, with its handler installed
    time.sleep(0.2)  # well before a quick scenario ends (about a second, kernels cached)
    try:
        process.send_signal(signal.SIGTERM)
        stdout, stderr = process.communicate(timeout=EXIT_WITHIN)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert process.returncode == 130, stderr.decode()
    assert "Traceback" not in stderr.decode()
    if argv[0] == "all":
        assert b"== python -m verify study" not in stdout


class SwallowingOracle(DoubleOracle):
    """The closed form, but its first solve receives a Ctrl-C and swallows it, as CasADi
    and numba's compile callbacks do."""

    swallowed = 0

    def solve(self, *state):
        if not SwallowingOracle.swallowed:
            SwallowingOracle.swallowed = 1
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(5)
            except KeyboardInterrupt:
                pass
        return super().solve(*state)


def swallowing_factory(name, params, **options):
    return SwallowingOracle(params, **options)


def test_a_signal_a_library_swallowed_stops_the_campaign_at_the_next_state(tmp_path):
    config = CampaignConfig(parameter_sets=(paper_claims.FIG3,), samples=40, oracles=("double",))
    solved = []
    original = SwallowingOracle.solve

    def counting(self, q, dq):
        solved.append((q, dq))
        return original(self, q, dq)

    SwallowingOracle.swallowed = 0
    with (
        pytest.MonkeyPatch.context() as patch,
        interrupt.handling(),
        pytest.raises(KeyboardInterrupt),
    ):
        patch.setattr(SwallowingOracle, "solve", counting)
        run_campaign(config, tmp_path, progress=False, oracle_factory=swallowing_factory)
    assert len(solved) == 1  # the swallowed signal ended the task at the next state
