"""Ctrl-C and SIGTERM: every command stops with exit 130, solvers included.

Python turns SIGINT into :class:`KeyboardInterrupt` in the main thread, but compiled code
may swallow it: CasADi checks for signals during an Ipopt solve, aborts the solve on one and
returns the status ``NonIpopt_Exception_Thrown`` without re-raising, so a retry loop would
simply start the next attempt (and the campaign would record a solver failure instead of
stopping); an exception raised inside a ctypes callback (numba compiling the kernel through
llvmlite) is printed as "ignored" and dropped. SIGTERM has no Python handler at all by
default (the process dies with 143).

:func:`handling` installs one handler for both signals, for the duration of a command: it
records the signal and raises :class:`KeyboardInterrupt`, so Python code stops where it is
as for Ctrl-C. Code that may follow a swallowed exception calls :func:`check`, which raises
:class:`KeyboardInterrupt` again when a signal arrived: after every solver attempt, before
every state a worker solves and every task result the campaign stores; a command that
returns anyway ends with 130 (:func:`verify.commands.main`); inside the block the
"Exception ignored" reports that follow a signal are not printed (one line only).
:func:`received` tells an
error handler whether an error is only the consequence of an interruption (a worker
process ended by the same signal).

A command with nothing to keep consistent (no store: ``bench``, ``simulate``, ``study``,
``claims``) does not rely on that: run from the command line (:func:`own_process`), inside
``handling(at_once=NAME)`` the handler flushes the standard streams and ends the process
with 130 at once, even while a library
(numba compiling a kernel, a solver) would swallow the exception; its artifacts are written
by renaming complete files, so none is left half written.

Before any command's handler is installed, :func:`own_process` (the first thing
``python -m verify`` runs, before even the command line is imported; for the
``viability-bounds`` script the first thing :func:`verify.cli.run` does, before numba or a
solver is imported) installs one that ends the process with 130 and
``python -m verify: interrupted`` at once: nothing is written yet. Only the interpreter's own
start-up, before the package runs, keeps the operating system's default.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from typing import Any

#: The signals that interrupt a command.
SIGNALS = (signal.SIGINT, signal.SIGTERM)

_received: list[int] = []
#: The commands, innermost last, whose handling ends the process at once on a signal.
_at_once: list[str | None] = []
#: Whether this process is the command line's (:func:`verify.cli.run`): only there may a
#: signal end the process at once; a caller of :func:`verify.commands.main` in its own
#: process (a test, a notebook) gets the exit code 130 back instead.
_owns_process: list[bool] = [False]


def own_process() -> None:
    """Declare this process the command line's and end it with 130 on a signal until a
    command's :func:`handling` takes over (called first thing by ``python -m verify`` and
    :func:`verify.cli.run`, before the heavy imports: a signal while numba or a solver is
    imported, or while the arguments are parsed, has nothing to keep consistent)."""
    _owns_process[0] = True
    if threading.current_thread() is threading.main_thread():
        for signum in SIGNALS:
            signal.signal(signum, _exit_at_once)


def _exit_at_once(signum: int, frame) -> None:
    _exit("python -m verify")


def _exit(name: str) -> None:
    """Print ``NAME: interrupted``, flush the standard streams and end the process with 130."""
    with contextlib.suppress(Exception):
        print(f"{name}: interrupted", file=sys.stderr)
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(130)


def _handle(signum: int, frame) -> None:
    _received.append(signum)
    if _owns_process[0] and _at_once and _at_once[-1] is not None:
        _exit(_at_once[-1])
    raise KeyboardInterrupt


def received() -> bool:
    """Whether an interrupting signal arrived since :func:`handling` was entered."""
    return bool(_received)


def check() -> None:
    """Raise :class:`KeyboardInterrupt` if an interrupting signal arrived (call it after a
    solver that may swallow the exception, see the module docstring)."""
    if _received:
        raise KeyboardInterrupt


@contextlib.contextmanager
def handling(at_once: str | None = None) -> Iterator[None]:
    """Handle SIGINT and SIGTERM as an interruption (see the module docstring) inside the
    block; the previous handlers are restored after it. Outside the main thread (where no
    handler can be installed) it does nothing. Nested blocks share the record. With
    ``at_once``, the name of a command without a store, a signal ends the process with 130
    at once (module docstring)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    outermost = signal.getsignal(signal.SIGINT) is not _handle
    if outermost:
        _received.clear()
    previous = {signum: signal.signal(signum, _handle) for signum in SIGNALS}
    _at_once.append(at_once)
    hook = sys.unraisablehook
    sys.unraisablehook = _quiet(hook)
    try:
        yield
    finally:
        sys.unraisablehook = hook
        _at_once.pop()
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if outermost:
            _received.clear()


def _quiet(hook: Callable[[Any], None]) -> Callable[[Any], None]:
    """``sys.unraisablehook`` that, once a signal arrived, drops silently what Python would
    report as "Exception ignored": the :class:`KeyboardInterrupt` a ctypes callback swallowed
    (numba compiling through llvmlite; :func:`check` raises it again) and the errors of
    destructors of objects it left half built. Before a signal, reports go to ``hook``."""

    def quiet(unraisable: Any) -> None:
        if not _received:
            hook(unraisable)

    return quiet
