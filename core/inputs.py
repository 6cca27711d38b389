"""The compiled kernel's side of the Python API: normalised inputs, checked outputs.

The kernel (:mod:`core.kernel`) is compiled for one argument type per parameter: flat,
contiguous, writable float64 arrays. Everything here brings the caller's arrays to that
form (copying only when needed), so no call compiles a new specialisation.
"""

from __future__ import annotations

from types import ModuleType

import numpy as np

from .exceptions import BoundsError
from .limits import broadcast_state_shape


def drivers() -> ModuleType:
    """:mod:`core.kernel.batch`, imported (with numba) on first use, not with :mod:`core`."""
    from .kernel import batch

    return batch


def flat(array: np.ndarray) -> np.ndarray:
    """A contiguous array as a flat view."""
    return array if array.ndim == 1 else array.reshape(-1)


def _kernel_array(array: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``array`` broadcast to ``shape`` as a writable contiguous float64 array, flat."""
    if array.shape != shape or not array.flags.carray:
        array = np.array(np.broadcast_to(array, shape), dtype=np.float64, order="C")
    return flat(array)


def kernel_state(q, dq, n_joints: int) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    """``(q, dq)`` as the compiled kernel takes them, and their broadcast shape.

    Both become flat, contiguous, writable float64 arrays of the broadcast shape's size
    (copied only when they are not already), so the kernel sees one argument type whatever
    the caller passes. The kernel checks finiteness (see :func:`core.limits.check_finite`).
    The first test is the controller's case, one state of ``n`` joints, which passes as is.
    """
    q = np.asarray(q, dtype=np.float64)
    dq = np.asarray(dq, dtype=np.float64)
    shape = q.shape
    if shape == dq.shape == (n_joints,) and q.flags.carray and dq.flags.carray:
        return q, dq, shape
    shape = broadcast_state_shape(q, dq, n_joints)
    return _kernel_array(q, shape), _kernel_array(dq, shape), shape


def output_pair(out, shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Caller-provided ``(lb, ub)``: a pair of arrays of ``shape``.

    Their type (writable, C-contiguous float64) is checked by the kernel's entry point,
    whose ``TypeError`` :func:`reject_output` turns into a :class:`BoundsError`.
    """
    try:
        lb, ub = out
        ok = lb.shape == shape and ub.shape == shape
    except (TypeError, ValueError, AttributeError):
        ok = False
    if not ok:
        raise BoundsError(f"out must be a pair (lb, ub) of arrays of shape {shape}")
    return lb, ub


def reject_output(error: TypeError) -> BoundsError:
    """The error for ``out`` arrays that are not writable C-contiguous float64 arrays."""
    return BoundsError(f"out arrays must be writable C-contiguous float64 arrays ({error})")
