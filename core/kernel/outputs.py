"""Checks of the arrays an entry point is given, cheap enough for every single-state call.

The entry points write their bounds into the arrays they are passed. Those must not share
memory with each other or with the state they read, or a bound would overwrite an input
before it is read (or another bound). Contiguous arrays (the only kind the entry points
are compiled for) share memory exactly when their byte ranges intersect.

Each single-state entry (:func:`core.kernel.batch.fill_state`,
:func:`core.jerk.kernel.batch.fill_jerk_state`) writes its checks out itself, the sizes and
then :func:`overlap` pair by pair, and returns ``NOT_ONE_STATE`` or ``OVERLAP``
(:mod:`core.kernel.layout`) before writing anything: a helper taking the arrays and
returning the code compiles to a call, which the single-state path does not pay
(docs/realtime.md).
"""

from __future__ import annotations

from core.kernel.jit import kernel


@kernel
def overlap(a, b):
    """Whether two non-empty contiguous arrays share memory."""
    a_start, b_start = a.ctypes.data, b.ctypes.data
    return a_start < b_start + b.nbytes and b_start < a_start + a.nbytes
