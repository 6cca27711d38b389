"""What the report reads: the outputs of certify, simulate and bench in one directory.

:func:`ensure_outputs` runs the command of every output that is missing (``--quick`` when the
report is quick); :func:`load_inputs` reads what is there. A section whose input is absent,
unreadable or lacks a field says so in the report (:func:`missing`) instead of failing.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: output file -> the command (argv after ``python -m verify``) that writes it.
PRODUCERS: dict[str, list[str]] = {
    "certificate.json": ["certify"],
    "joint_space.json": ["simulate", "joint-space"],
    "task_space.json": ["simulate", "task-space"],
    "benchmarks.json": ["bench"],
}
#: Files written beside the JSON by the same commands.
COMPANIONS = {
    "certificate.json": "campaign.sqlite",
    "joint_space.json": "joint_space_trajectories.npz",
    "task_space.json": "task_space_trajectories.npz",
}


@dataclass
class ProducerRun:
    """What :func:`ensure_outputs` did about one output file."""

    file: str
    command: str
    action: str  # "present", "ran", "missing" (not run) or "failed"
    exit_code: int | None = None
    seconds: float | None = None

    def describe(self) -> str:
        if self.action == "present":
            return "present"
        if self.action == "missing":
            return "missing (not run)"
        return f"{self.action}: `python -m verify {self.command}` exit {self.exit_code} in " + (
            f"{self.seconds:.1f} s"
        )


def ensure_outputs(
    out: Path,
    quick: bool,
    run_missing: bool = True,
    log: Callable[[str], None] = print,
) -> list[ProducerRun]:
    """Run the command of each missing output into ``out`` (``--quick`` if ``quick``).

    A command counts as ``ran`` when its output exists afterwards, whatever its exit code
    (``certify`` exits 1 when the closed form is not certified, and still writes its
    certificate); ``failed`` when it does not.
    """
    from verify.cli import main

    runs = []
    for name, argv in PRODUCERS.items():
        command = " ".join(argv)
        if (out / name).is_file():
            runs.append(ProducerRun(name, command, "present"))
            continue
        if not run_missing:
            runs.append(ProducerRun(name, command, "missing"))
            continue
        full = [*argv, "--out", str(out)] + (["--quick"] if quick else [])
        log(f"report: {name} missing, running python -m verify {' '.join(full)}")
        start = time.perf_counter()
        try:
            code = main(full)
        except SystemExit as error:  # argparse or a command calling sys.exit
            code = error.code if isinstance(error.code, int) else 1
        except Exception as error:  # a crashing producer must not stop the report
            log(f"report: {command} raised {type(error).__name__}: {error}")
            code = 1
        seconds = time.perf_counter() - start
        action = "ran" if (out / name).is_file() else "failed"
        runs.append(ProducerRun(name, command, action, code, seconds))
    return runs


def _read_json(path: Path) -> tuple[dict | None, str | None]:
    if not path.is_file():
        return None, f"`{path.name}` is absent"
    try:
        return json.loads(path.read_text(encoding="utf-8")), None
    except (OSError, ValueError) as error:
        return None, f"`{path.name}` is unreadable ({type(error).__name__}: {error})"


@dataclass
class ReportInputs:
    """The loaded outputs; ``None`` where absent, with the reason in ``problems``."""

    out: Path
    certificate: dict | None = None
    joint_space: dict | None = None
    task_space: dict | None = None
    benchmarks: dict | None = None
    problems: dict[str, str] = field(default_factory=dict)
    runs: list[ProducerRun] = field(default_factory=list)
    _npz: dict[str, dict | None] = field(default_factory=dict)

    def trajectories(self, name: str) -> dict[str, np.ndarray] | None:
        """``name`` (e.g. ``"joint_space_trajectories.npz"``) as a dict of arrays, or None."""
        if name not in self._npz:
            path = self.out / name
            try:
                with np.load(path) as data:
                    self._npz[name] = {key: data[key] for key in data.files}
            except (OSError, ValueError) as error:
                self.problems[name] = f"`{name}` is absent or unreadable ({error})"
                self._npz[name] = None
        return self._npz[name]

    @property
    def store_path(self) -> Path | None:
        path = self.out / "campaign.sqlite"
        return path if path.is_file() else None


def load_inputs(out: Path, runs: list[ProducerRun] | None = None) -> ReportInputs:
    """Read every JSON output in ``out``."""
    inputs = ReportInputs(out=out, runs=runs or [])
    for name, attribute in (
        ("certificate.json", "certificate"),
        ("joint_space.json", "joint_space"),
        ("task_space.json", "task_space"),
        ("benchmarks.json", "benchmarks"),
    ):
        data, problem = _read_json(out / name)
        setattr(inputs, attribute, data)
        if problem:
            inputs.problems[name] = problem
    return inputs


def missing(what: str, file: str, inputs: ReportInputs | None = None) -> str:
    """The paragraph a section shows when its input is absent."""
    reason = inputs.problems.get(file) if inputs else None
    command = PRODUCERS.get(file)
    hint = f" (written by `python -m verify {' '.join(command)}`)" if command else ""
    because = f": {reason}" if reason else ""
    return f"Not available: {what} needs `{file}`{hint}{because}."


def get(data, *keys, default=None):
    """``data[k0][k1]...``, or ``default`` if any level is absent or not a mapping."""
    for key in keys:
        if (isinstance(data, dict) and key in data) or (
            isinstance(data, list) and isinstance(key, int) and -len(data) <= key < len(data)
        ):
            data = data[key]
        else:
            return default
    return data
