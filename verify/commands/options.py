"""The argument types and parser class every command shares: counts are >= 1, seeds >= 0,
and a usage error is one line on stderr with exit 2 (:data:`USAGE_ERROR`)."""

from __future__ import annotations

import argparse
from pathlib import Path

#: The exit codes of every command.
EXIT_CODES = {
    0: "success (certify: certified; audit: everything agrees)",
    1: "the check failed (certify: not certified; audit: a disagreement)",
    2: "usage, configuration, store or I/O error (one line on stderr)",
    130: "interrupted (Ctrl-C or SIGTERM)",
}
USAGE_ERROR = 2
INTERRUPTED = 130


def one_line(text: str) -> str:
    """``text`` as one printable line: whitespace runs become one space, and every other
    character that is not printable (line and record separators included) its escape."""
    text = " ".join(text.split())
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class ArgumentParser(argparse.ArgumentParser):
    """argparse with a one-line error: ``PROG: error: MESSAGE (see PROG --help)``, exit 2."""

    def error(self, message: str):
        message = one_line(message)
        self.exit(USAGE_ERROR, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _integer(text: str, minimum: int, expected: str) -> int:
    """``text`` as an integer ``>= minimum``, else the ``argparse`` type error."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
    return value


def out_dir(text: str) -> Path:
    """An ``argparse`` type: ``--out DIR``, a non-empty path (``--out ""`` would otherwise
    mean the current directory)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a directory, got an empty name")
    return Path(text)


def count(text: str) -> int:
    """An ``argparse`` type: an integer >= 1 (states, workers, chunk sizes, samples)."""
    return _integer(text, 1, "a positive integer")


def seed(text: str) -> int:
    """An ``argparse`` type: an integer >= 0 (a random seed)."""
    return _integer(text, 0, "an integer >= 0")


#: ``--qp``: how the controllers solve their QPs (``controllers.qp.QP_PATHS``, repeated here so
#: that ``--help`` imports no solver): Clarabel on the data cvxpy compiled once, or cvxpy itself.
QP_PATHS = ("direct", "cvxpy")


def add_qp_argument(parser) -> None:
    """``--qp {direct,cvxpy}`` (default ``direct``)."""
    parser.add_argument(
        "--qp",
        choices=QP_PATHS,
        default=QP_PATHS[0],
        help="QP solve path: direct (Clarabel on cvxpy's compiled data, default) or cvxpy "
        "(Problem.solve, the reference)",
    )
