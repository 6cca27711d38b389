"""The sub-commands of ``python -m verify`` (and of the ``viability-bounds`` script).

Each command module defines ``add_arguments(parser)`` (cheap: no heavy imports at module
level) and ``run(args) -> int`` (the exit code), and ``CHOICES`` when it has sub-commands
(its positional argument's choices, listed in the top-level help). Every command takes
``--out DIR`` (default ``reports/``; an empty name is a usage error), prints a short
summary and exits with one of :data:`~verify.commands.options.EXIT_CODES`. A usage,
configuration, store or I/O error ends with one line on stderr naming the file or option
and what to do (never a traceback), and creates nothing: a command module that sets
``MAKES_OUT_DIR`` creates ``--out`` itself once its inputs are validated; for the others
:func:`main` creates it. Command modules are imported only when their command runs, so
that ``--help`` does not pay for CasADi, cvxpy or pinocchio.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

from verify import interrupt
from verify.commands.options import (
    EXIT_CODES,
    INTERRUPTED,
    USAGE_ERROR,
    ArgumentParser,
    one_line,
    out_dir,
)

#: name -> (module under verify.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "certify": ("certify", "certify Algorithm 3 against the numerical oracles"),
    "audit": ("audit", "re-solve stored states and check the store and certificate agree"),
    "study": ("study", "run a study of the report"),
    "simulate": (
        "simulate",
        "run a scenario (Fig. 4, Fig. 5, the jerk-limited Panda)",
    ),
    "bench": ("bench", "time the core, oracles and controllers against baselines"),
    "claims": ("claims", "judge the paper's claims on the artifacts"),
    "report": ("report", "render the artifacts as a report (index.html, report.md, figures)"),
    "all": ("run_all", "the main job: every stage in order, then the report"),
}


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m verify",
        description="Certify, compare and benchmark exact joint acceleration bounds.",
        epilog="exit codes: " + "; ".join(f"{k} {v}" for k, v in EXIT_CODES.items()),
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        choices = getattr(_command_module(module), "CHOICES", None)
        if choices:  # the sub-commands, so that the top-level help lists every one
            help_text = f"{help_text}: {' | '.join(choices)}"
        command = sub.add_parser(name, help=help_text, description=help_text)
        command.add_argument(
            "--out",
            type=out_dir,
            default=Path("reports"),
            help="output directory (default: reports)",
        )
        command.set_defaults(module=module)
        _command_module(module).add_arguments(command)
    return parser


def _command_module(module: str):
    return importlib.import_module(f"{__name__}.{module}")


def _one_line(error: BaseException) -> str:
    return one_line(str(error) or type(error).__name__)


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` and run the command; returns its exit code (never raises for a usage,
    configuration, store or I/O error, nor for Ctrl-C or SIGTERM: :mod:`verify.interrupt`)."""
    from controllers.peers import MissingPeerError
    from core import BoundsError
    from verify.artifacts.base import ArtifactError
    from verify.executors.base import ExecutorError
    from verify.output import make_out_dir
    from verify.sets.definition import ConfigError

    try:
        args = build_parser().parse_args(argv)
    except SystemExit as done:  # --help, or a usage error already printed on one line
        return done.code if isinstance(done.code, int) else USAGE_ERROR
    except KeyboardInterrupt:
        print("python -m verify: interrupted", file=sys.stderr)
        return INTERRUPTED
    module = _command_module(args.module)
    at_once = args.command if getattr(module, "STOPS_AT_ONCE", False) else None
    with interrupt.handling(at_once):
        try:
            if not getattr(module, "MAKES_OUT_DIR", False):
                make_out_dir(args.out)
            code = int(module.run(args) or 0)
            if code != INTERRUPTED:  # a signal some solver swallowed still ends it with 130
                interrupt.check()
            return code
        except (
            ConfigError,
            ArtifactError,
            ExecutorError,
            BoundsError,
            MissingPeerError,
            OSError,
        ) as error:
            if not interrupt.received():  # else only a consequence (a worker ended by it)
                print(f"{args.command}: error: {_error_line(error)}", file=sys.stderr)
                return USAGE_ERROR
        except KeyboardInterrupt:
            pass
        print(f"{args.command}: interrupted", file=sys.stderr)
        return INTERRUPTED


def _error_line(error: Exception) -> str:
    if isinstance(error, OSError):
        where = f"{error.filename}: " if error.filename else ""
        return f"{one_line(where)}{error.strerror or _one_line(error)}"
    return _one_line(error)
