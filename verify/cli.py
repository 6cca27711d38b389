"""The command line: ``python -m verify COMMAND`` and the ``viability-bounds`` script.

The commands are in :mod:`verify.commands`.
"""

from __future__ import annotations

import sys

from verify.commands import COMMANDS, build_parser, main

__all__ = ["COMMANDS", "build_parser", "main", "run"]


def run() -> None:
    """Entry point of the ``viability-bounds`` console script."""
    sys.exit(main())
