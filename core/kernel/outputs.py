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
    """Whether two non-empty contiguous arrays share memory."""
    a_start, b_start = a.ctypes.data, b.ctypes.data
    return a_start < b_start + b.nbytes and b_start < a_start + a.nbytes


@kernel
def outputs_touch(lb, ub, x):
    """Whether ``lb`` or ``ub`` shares memory with the input ``x``."""
    return overlap(lb, x) or overlap(ub, x)


@kernel
def check_one_state(q, dq, lb, ub, n):
    """``DONE`` if ``q``, ``dq``, ``lb`` and ``ub`` hold ``n`` values (one state of ``n``
    joints) and the outputs share memory with nothing, otherwise the code of
    :mod:`core.kernel.layout` (``NOT_ONE_STATE``, ``OVERLAP``).

    Written out for the two arrays of the state rather than looped over a tuple, which
    numba compiles to a slower loop; an entry with more state arrays adds their checks
    (the sizes and :func:`outputs_touch`).
    """
    if q.size != n or dq.size != n or lb.size != n or ub.size != n:
        return NOT_ONE_STATE
    if overlap(lb, ub) or outputs_touch(lb, ub, q) or outputs_touch(lb, ub, dq):
        return OVERLAP
    return DONE


@kernel
def check_one_jerk_state(q, dq, ddq_prev, lb, ub, n):
    """:func:`check_one_state` for the jerk-limited state ``(q, dq, ddq_prev)``."""
    code = check_one_state(q, dq, lb, ub, n)
    if code != DONE:
        return code
    if ddq_prev.size != n:
        return NOT_ONE_STATE
    if outputs_touch(lb, ub, ddq_prev):
        return OVERLAP
    return DONE
