"""The compiled kernel's side of the Python API: normalised inputs, checked outputs.

The kernel (:mod:`core.kernel`) is compiled for one argument type per parameter: flat,
contiguous, writable float64 arrays. Everything here brings the caller's arrays to that
form (copying only when needed), so no call compiles a new specialisation.
"""

from __future__ import annotations

from types import ModuleType

import numpy as np
import numpy.typing as npt

from .exceptions import BoundsError
from .limits import FloatArray, broadcast_state_shape


def drivers() -> ModuleType:
    """:mod:`core.kernel.batch`, imported (with numba) on first use, not with :mod:`core`."""
    from .kernel import batch

    return batch


def flat(array: npt.NDArray[np.generic]) -> npt.NDArray[np.generic]:
    """A contiguous array as a flat view."""
    return array if array.ndim == 1 else array.reshape(-1)


def _kernel_array(array: FloatArray, shape: tuple[int, ...]) -> FloatArray:
    """``array`` broadcast to ``shape`` as a writable contiguous float64 array, flat."""
    if array.shape != shape or not array.flags.carray:
        array = np.array(np.broadcast_to(array, shape), dtype=np.float64, order="C")
    return array if array.ndim == 1 else array.reshape(-1)


def kernel_state(
    q: npt.ArrayLike, dq: npt.ArrayLike, n_joints: int
) -> tuple[FloatArray, FloatArray, tuple[int, ...]]:
    """``(q, dq)`` as the compiled kernel takes them, and their broadcast shape.

    Both become flat, contiguous, writable float64 arrays of the broadcast shape's size
    (copied only when they are not already), so the kernel sees one argument type whatever
    the caller passes. The kernel checks finiteness (see :func:`core.limits.check_finite`).
    The first test is the controller's case, one state of ``n`` joints, which passes as is.
    """
    q_array = np.asarray(q, dtype=np.float64)
    dq_array = np.asarray(dq, dtype=np.float64)
    shape = q_array.shape
    if shape == dq_array.shape == (n_joints,) and q_array.flags.carray and dq_array.flags.carray:
        return q_array, dq_array, shape
    shape = broadcast_state_shape(q_array, dq_array, n_joints)
    return _kernel_array(q_array, shape), _kernel_array(dq_array, shape), shape


def output_pair(out: object, shape: tuple[int, ...]) -> tuple[FloatArray, FloatArray]:
    """Caller-provided ``(lb, ub)``: a pair of arrays of ``shape``.

    Their type (writable, C-contiguous float64) is checked by the kernel's entry point,
    whose ``TypeError`` :func:`reject_output` turns into a :class:`BoundsError`.
    """
    if isinstance(out, tuple | list) and len(out) == 2:
        lb, ub = out
        arrays = isinstance(lb, np.ndarray) and isinstance(ub, np.ndarray)
        if arrays and lb.shape == ub.shape == shape:
            return lb, ub
    raise BoundsError(f"out must be a pair (lb, ub) of arrays of shape {shape}")


def reject_output(error: TypeError) -> BoundsError:
    """The error for ``out`` arrays that are not writable C-contiguous float64 arrays."""
    return BoundsError(f"out arrays must be writable C-contiguous float64 arrays ({error})")
