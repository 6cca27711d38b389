"""Checks of the arrays an entry point is given, cheap enough for every single-state call.

The entry points write their bounds into the arrays they are passed. Those must not share
memory with each other or with the state they read, or a bound would overwrite an input
before it is read (or another bound). Contiguous arrays (the only kind the entry points
are compiled for) share memory exactly when their byte ranges intersect.
"""

from __future__ import annotations

from .jit import kernel
from .layout import DONE, NOT_ONE_STATE, OVERLAP


@kernel
def overlap(a, b):
    """Whether two contiguous arrays share memory."""
    if a.size == 0 or b.size == 0:
        return False
    a_start, b_start = a.ctypes.data, b.ctypes.data
    return a_start < b_start + b.nbytes and b_start < a_start + a.nbytes


@kernel
def check_one_state(inputs, lb, ub, n):
    """``DONE`` if every array of the tuple ``inputs`` and ``lb``, ``ub`` hold ``n`` values
    (one state of ``n`` joints) and the outputs share memory with nothing, otherwise the
    code of :mod:`core.kernel.layout` (``NOT_ONE_STATE``, ``OVERLAP``)."""
    if lb.size != n or ub.size != n:
        return NOT_ONE_STATE
    for x in inputs:
        if x.size != n:
            return NOT_ONE_STATE
    if overlap(lb, ub):
        return OVERLAP
    for x in inputs:
        if overlap(lb, x) or overlap(ub, x):
            return OVERLAP
    return DONE
