"""The sub-commands of ``python -m verify`` (and of the ``viability-bounds`` script).

Each command module defines ``add_arguments(parser)`` (cheap: no heavy imports at module
level) and ``run(args) -> int`` (the exit code). Every command takes ``--out DIR`` (default
``reports/``), prints a short summary and exits non-zero on failure. Command modules are
imported only when their command runs, so that ``--help`` does not pay for CasADi, cvxpy or
pinocchio.
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

#: name -> (module under verify.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "certify": ("certify", "certify Algorithm 3 against the numerical oracles"),
    "study": ("study", "run a study of the report: horizon, conservativeness or outside-11"),
    "simulate": ("simulate", "run the joint-space (Fig. 4) or task-space (Fig. 5) scenario"),
    "bench": ("bench", "time the core, oracles and controllers against baselines"),
    "claims": ("claims", "judge the paper's claims on the artifacts"),
    "report": ("report", "render the artifacts as a report (index.html, report.md, figures)"),
    "all": ("run_all", "the main job: every stage in order, then the report"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m verify",
        description="Certify, compare and benchmark exact joint acceleration bounds.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text)
        command.add_argument(
            "--out", type=Path, default=Path("reports"), help="output directory (default: reports)"
        )
        command.set_defaults(module=module)
        _command_module(module).add_arguments(command)
    return parser


def _command_module(module: str):
    return importlib.import_module(f"{__name__}.{module}")


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` and run the command; returns its exit code."""
    args = build_parser().parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    return int(_command_module(args.module).run(args) or 0)
