"""The command line: ``python -m verify COMMAND`` and the ``viability-bounds`` script.

The commands are in :mod:`verify.commands`.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys

from verify import interrupt
from verify.commands import COMMANDS, build_parser, main
from verify.commands.options import INTERRUPTED

__all__ = ["COMMANDS", "build_parser", "main", "run"]


def run() -> None:
    """Entry point of the ``viability-bounds`` console script (and of ``python -m verify``).

    An interrupted command (exit 130) has committed what it keeps, released its lock and
    ended its workers; the process then ends at once (:func:`os._exit`, after flushing the
    standard streams) instead of running the interpreter's shutdown, which a
    ``KeyboardInterrupt`` raised at an arbitrary point (inside a library's import or lock)
    can leave waiting on that lock forever or turn into a death by SIGINT. A command that
    finished ends with its own code even if a signal arrives during the shutdown.
    """
    interrupt.own_process()
    code = main()
    if code == INTERRUPTED:
        if "multiprocessing" in sys.modules:  # release a pool's semaphores, as at exit
            import multiprocessing.util

            multiprocessing.util._run_finalizers()  # type: ignore[attr-defined]
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(code)
    # The command is done: a signal now (the interpreter's shutdown resets the handlers, so
    # it would kill the process with no line) is left pending, and the exit code is the
    # command's.
    signal.pthread_sigmask(signal.SIG_BLOCK, interrupt.SIGNALS)
    sys.exit(code)
