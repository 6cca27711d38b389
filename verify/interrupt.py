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
returns anyway ends with 130 (:func:`verify.commands.main`). :func:`received` tells an
error handler whether an error is only the consequence of an interruption (a worker
process ended by the same signal).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

#: The signals that interrupt a command.
SIGNALS = (signal.SIGINT, signal.SIGTERM)

_received: list[int] = []


def _handle(signum: int, frame) -> None:
    _received.append(signum)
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
def handling() -> Iterator[None]:
    """Handle SIGINT and SIGTERM as an interruption (see the module docstring) inside the
    block; the previous handlers are restored after it. Outside the main thread (where no
    handler can be installed) it does nothing. Nested blocks share the record."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    outermost = signal.getsignal(signal.SIGINT) is not _handle
    if outermost:
        _received.clear()
    previous = {signum: signal.signal(signum, _handle) for signum in SIGNALS}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if outermost:
            _received.clear()
