"""``python -m verify``: one sub-command per module of :mod:`verify.commands`.

Every command takes ``--out DIR`` (default ``reports/``), prints a short summary and exits
with one of :data:`EXIT_CODES`. A usage, configuration, store or I/O error ends with one line
on stderr naming the file or option and what to do (never a traceback), and creates nothing:
commands whose module sets ``MAKES_OUT_DIR`` create ``--out`` themselves once their inputs are
validated; for the others it is created here. Command modules are imported only when their
command runs, so that ``--help`` does not pay for CasADi, cvxpy or pinocchio.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

#: name -> (module under verify.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "certify": ("certify", "certify Algorithm 3 against the numerical oracles"),
    "audit": ("audit", "re-solve stored states and check the store and certificate agree"),
    "simulate": ("simulate", "run the joint-space (Fig. 4) or task-space (Fig. 5) scenario"),
    "report": ("report", "build the comparison report (index.html, report.md, figures)"),
    "bench": ("bench", "time the core, oracles and controllers against baselines"),
    "all": ("run_all", "the main job: certify, both simulations, bench and report"),
}

#: The exit codes of every command.
EXIT_CODES = {
    0: "success (certify: certified; audit: everything agrees)",
    1: "the check failed (certify: not certified; audit: a disagreement)",
    2: "usage, configuration, store or I/O error (one line on stderr)",
    130: "interrupted (Ctrl-C or SIGTERM)",
}
USAGE_ERROR = 2
INTERRUPTED = 130


class ArgumentParser(argparse.ArgumentParser):
    """argparse with a one-line error: ``PROG: error: MESSAGE (see PROG --help)``, exit 2."""

    def error(self, message: str):
        self.exit(USAGE_ERROR, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def count(text: str) -> int:
    """An ``argparse`` type: an integer >= 1 (states, workers, chunk sizes, samples)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def seed(text: str) -> int:
    """An ``argparse`` type: an integer >= 0 (a random seed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog="python -m verify",
        description="Certify, compare and benchmark exact joint acceleration bounds.",
        epilog="exit codes: " + "; ".join(f"{k} {v}" for k, v in EXIT_CODES.items()),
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
    return importlib.import_module(f"verify.commands.{module}")


def _one_line(error: BaseException) -> str:
    text = str(error) or type(error).__name__
    return " ".join(text.split())


def main(argv: list[str] | None = None) -> int:
    from core import BoundsError
    from verify.artifacts.base import ArtifactError
    from verify.executors.base import ExecutorError
    from verify.output import make_out_dir
    from verify.parameters import ConfigError

    try:
        args = build_parser().parse_args(argv)
    except SystemExit as done:  # --help, or a usage error already printed on one line
        return done.code if isinstance(done.code, int) else USAGE_ERROR
    module = _command_module(args.module)
    try:
        if not getattr(module, "MAKES_OUT_DIR", False):
            make_out_dir(args.out)
        return int(module.run(args) or 0)
    except (ConfigError, ArtifactError, ExecutorError, BoundsError) as error:
        print(f"{args.command}: error: {_one_line(error)}", file=sys.stderr)
    except OSError as error:
        where = f"{error.filename}: " if error.filename else ""
        print(
            f"{args.command}: error: {where}{error.strerror or _one_line(error)}", file=sys.stderr
        )
    except KeyboardInterrupt:
        print(f"{args.command}: interrupted", file=sys.stderr)
        return INTERRUPTED
    return USAGE_ERROR
