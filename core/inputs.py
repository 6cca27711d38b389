"""The compiled kernel's side of the Python API: normalised inputs, checked outputs.

The kernel (:mod:`core.kernel`) is compiled for one argument type per parameter: flat,
contiguous, writable float64 arrays. Everything here brings the caller's state arrays to
that form (copying only when needed), so no call compiles a new specialisation, and checks
the caller's ``out=`` arrays, which are written as given or refused, never copied.
"""

from __future__ import annotations

from collections.abc import Sequence
from types import ModuleType

import numpy as np
import numpy.typing as npt

from core.exceptions import InvalidOutputError, InvalidStateError
from core.limits import FloatArray, broadcast_state_shape, check_finite
from core.vectors import real_array

Mask = npt.NDArray[np.bool_]


def drivers() -> ModuleType:
    """:mod:`core.kernel.batch`, imported (with numba) on first use, not with :mod:`core`."""
    from core.kernel import batch

    return batch


def flat(array: npt.NDArray[np.generic]) -> npt.NDArray[np.generic]:
    """A contiguous array as a flat view."""
    return array if array.ndim == 1 else array.reshape(-1)


def _kernel_array(array: FloatArray, shape: tuple[int, ...]) -> FloatArray:
    """``array`` broadcast to ``shape`` as a writable contiguous float64 array, flat."""
    if array.shape != shape or not array.flags.carray:
        array = np.array(np.broadcast_to(array, shape), dtype=np.float64, order="C")
    return array if array.ndim == 1 else array.reshape(-1)


def kernel_states(
    states: Sequence[npt.ArrayLike], names: Sequence[str], n_joints: int
) -> tuple[list[FloatArray], tuple[int, ...]]:
    """The state arrays (``q``, ``dq``, ...) as the compiled kernel takes them, and their
    broadcast shape.

    Each becomes a flat, contiguous, writable float64 array of the broadcast shape's size
    (copied only when it is not one already). The kernel checks finiteness; see
    :func:`raise_non_finite`. Values that are not real numbers (:func:`core.vectors.real_array`)
    and shapes that do not broadcast with the joint axis raise
    :class:`~core.exceptions.InvalidStateError` naming the arrays (``names``).
    """
    arrays = [real_array(name, x, InvalidStateError) for name, x in zip(names, states, strict=True)]
    one_state = (n_joints,)
    for array in arrays:
        if array.shape != one_state or not array.flags.carray:
            break
    else:  # the controller's case: one state, already in the kernel's form
        return arrays, one_state
    shape = broadcast_state_shape(n_joints, **dict(zip(names, arrays, strict=True)))
    return [_kernel_array(array, shape) for array in arrays], shape


def raise_non_finite(
    arrays: Sequence[FloatArray], names: Sequence[str], shape: tuple[int, ...]
) -> None:
    """Raise the :class:`~core.exceptions.InvalidStateError` of
    :func:`core.limits.check_finite` for the kernel's flat arrays, once it reported a
    non-finite state."""
    check_finite(**{name: array.reshape(shape) for name, array in zip(names, arrays, strict=True)})


def output_pair(
    out: object, shape: tuple[int, ...], states: dict[str, object]
) -> tuple[FloatArray, FloatArray]:
    """The caller's ``out=(lb, ub)``, checked: the arrays the bounds are written into.

    Raises :class:`~core.exceptions.InvalidOutputError` unless ``out`` is a pair of
    writable C-contiguous float64 arrays of ``shape`` that share memory neither with each
    other nor with any of the caller's state arrays (``states``, by name). Such arrays are
    written as they are; nothing is copied (a copy would leave the caller's arrays
    unwritten).
    """
    if not (isinstance(out, tuple | list) and len(out) == 2):
        raise InvalidOutputError(
            f"out must be a pair (lb, ub) of arrays, got {type(out).__name__}", field="out"
        )
    for name, array in zip(("lb", "ub"), out, strict=True):
        if not isinstance(array, np.ndarray):
            raise InvalidOutputError(
                f"out {name} must be a numpy array, got {type(array).__name__}", field=name
            )
        if array.dtype != np.float64 or array.shape != shape:
            raise InvalidOutputError(
                f"out {name} must be a float64 array of shape {shape}, "
                f"got {array.dtype} of shape {array.shape}",
                field=name,
            )
        if not array.flags.c_contiguous:
            raise InvalidOutputError(
                f"out {name} must be C-contiguous (not Fortran-ordered, transposed or strided)",
                field=name,
            )
        if not array.flags.writeable:
            raise InvalidOutputError(f"out {name} is read-only", field=name)
    lb, ub = out
    if np.shares_memory(lb, ub):
        raise InvalidOutputError("out lb and ub share memory", field="out")
    for state_name, state in states.items():
        for name, array in (("lb", lb), ("ub", ub)):
            if isinstance(state, np.ndarray) and np.shares_memory(array, state):
                raise InvalidOutputError(
                    f"out {name} shares memory with the state {state_name}", field=name
                )
    return lb, ub


def repair_mask(mask: object, shape: tuple[int, ...], others: dict[str, object]) -> Mask:
    """The caller's ``repaired=`` array, checked like ``out=`` (:func:`output_pair`): a
    writable C-contiguous boolean array of ``shape`` sharing memory with none of ``others``
    (the state and the bounds, by name), or :class:`~core.exceptions.InvalidOutputError`."""
    if not isinstance(mask, np.ndarray):
        raise InvalidOutputError(
            f"repaired must be a numpy array, got {type(mask).__name__}", field="repaired"
        )
    if mask.dtype != np.bool_ or mask.shape != shape:
        raise InvalidOutputError(
            f"repaired must be a boolean array of shape {shape}, "
            f"got {mask.dtype} of shape {mask.shape}",
            field="repaired",
        )
    if not (mask.flags.c_contiguous and mask.flags.writeable):
        raise InvalidOutputError("repaired must be writable and C-contiguous", field="repaired")
    for name, other in others.items():
        if isinstance(other, np.ndarray) and np.shares_memory(mask, other):
            raise InvalidOutputError(f"repaired shares memory with {name}", field="repaired")
    return mask
