"""Per-joint vectors: the validated float arrays of limits and errors, and equality by value.

:func:`joint_vector` reads every field of :class:`core.JointLimits`,
:class:`core.VelocityEnvelope` and :class:`core.ErrorBounds`; :class:`ValueEquality` gives
those frozen dataclasses equality and hash by value.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import fields
from functools import cached_property

import numpy as np
import numpy.typing as npt

from core.exceptions import InputFieldError, InvalidLimitsError

#: The arrays of the core: float64, any shape.
FloatArray = npt.NDArray[np.float64]


def real_array(name: str, value: object, error: type[InputFieldError]) -> FloatArray:
    """``value`` as a float64 array, or ``error`` naming ``name`` if it is not real numbers.

    Integers and floats (Python or numpy, and sequences of them) are taken; ``None``,
    booleans, complex values, strings and other objects are refused, none of them converted
    (``float(True)`` would be 1.0, a complex value would lose its imaginary part).
    """
    if isinstance(value, np.ndarray) and value.dtype == np.float64:
        return value
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as failure:
        raise error(f"{name} must be numeric: {failure}", field=name) from None
    kind = raw.dtype.kind
    mixed = isinstance(value, list | tuple) and any(isinstance(x, bool | np.bool_) for x in value)
    if kind in "iuf" and not mixed:
        return raw.astype(np.float64)
    if kind == "b" or mixed:
        what = "booleans"
    elif kind == "c":
        what = "complex numbers"
    elif kind == "O" and any(x is None for x in raw.flat):
        what = "None, not a number"
    else:
        what = f"not a number ({raw.dtype})"
    shown = f": {value!r}" if raw.ndim == 0 else ""
    raise error(f"{name} must be real numbers, got {what}{shown}", field=name)


def joint_vector(
    name: str,
    value: npt.ArrayLike,
    error: type[InputFieldError] = InvalidLimitsError,
    *,
    admits: Callable[[FloatArray], npt.NDArray[np.bool_]] = np.isfinite,
    refusal: str = "is not finite ({value})",
) -> FloatArray:
    """``value`` as a read-only 1-D float64 array (a scalar becomes length 1), one entry per
    joint, or ``error`` naming ``name``.

    ``value`` must be real numbers (:func:`real_array`) of at most one dimension, with every
    entry admitted by ``admits`` (by default: finite); the first entry refused raises
    ``error`` with the message ``f"{name}[{joint}] "`` followed by ``refusal`` (formatted
    with ``value``), the joint and the value. The fields of :class:`JointLimits` (jerk limit
    included) and of :class:`core.ErrorBounds` are read by it.
    """
    array = np.atleast_1d(np.array(real_array(name, value, error)))
    if array.ndim > 1:
        raise error(f"{name} must be a scalar or a 1-D array, got shape {array.shape}", field=name)
    bad = np.flatnonzero(~admits(array))
    if bad.size:
        j = int(bad[0])
        refused = array[j]
        raise error(
            f"{name}[{j}] {refusal.format(value=refused)}", field=name, joint=j, value=refused
        )
    array.setflags(write=False)
    return array


class ValueEquality:
    """Equality and hash by value for the frozen dataclasses of read-only arrays.

    Two instances are equal when every dataclass field is (arrays: same dtype, shape and
    bytes, so ``-0.0`` and ``0.0`` differ, as they may in the kernel's results), so the
    caches keyed by limits or errors hit for equal values, not only for the same object.
    """

    @cached_property
    def _value_key(self) -> tuple[object, ...]:
        def key(value: object) -> object:
            if isinstance(value, np.ndarray):
                return value.dtype.str, value.shape, value.tobytes()
            return value

        names = [f.name for f in fields(self)]  # type: ignore[arg-type]
        return tuple((name, key(getattr(self, name))) for name in names)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._value_key == other._value_key

    def __hash__(self) -> int:
        return hash(self._value_key)
