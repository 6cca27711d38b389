"""The command line: every command is registered, and the console script is ``python -m verify``."""

from __future__ import annotations

import subprocess
import sys
from importlib.metadata import entry_points

import verify.cli
from verify.artifacts import registry
from verify.commands import COMMANDS, build_parser
from verify.commands.run_all import STAGES


def test_the_console_script_runs_the_same_main():
    (script,) = [e for e in entry_points(group="console_scripts") if e.name == "viability-bounds"]
    assert script.load() is verify.cli.run
    listed = subprocess.run(
        [sys.executable, "-m", "verify", "--help"], capture_output=True, text=True, check=True
    ).stdout
    for name in COMMANDS:
        assert name in listed


def test_all_runs_every_registered_producer_before_the_report():
    stages = [" ".join(stage) for stage, _ in STAGES]
    assert stages[-1] == "report"
    producers = {" ".join(spec.command) for spec in registry.ALL}
    assert producers <= set(stages)
    # the data flow: certify before the studies that read its store, the claims after all
    # the artifacts they judge
    assert stages.index("certify") < stages.index("study outside-11")
    assert stages.index("certify") < stages.index("study conservativeness")
    for judged in (
        "certify",
        "simulate joint-space",
        "simulate task-space",
        "simulate joint-space-jerk",
        "bench",
    ):
        assert stages.index(judged) < stages.index("claims")


def test_every_stage_parses():
    parser = build_parser()
    for stage, takes_quick in STAGES:
        args = parser.parse_args([*stage, "--out", "x", *(["--quick"] if takes_quick else [])])
        assert args.module in {module for module, _ in COMMANDS.values()}
