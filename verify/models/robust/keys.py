"""The robust model's ``[[parameter_sets]]`` keys, the error bounds of a set, and what they
derive: :class:`StateErrors`, the one-joint :class:`core.ErrorBounds` and the braking
``ddq_max - E``.

``accel_error`` (``E``, rad/s^2, on the applied acceleration at every instant of a step),
``position_error`` and ``velocity_error`` (on the measured state): finite, ``>= 0``, default
0. A set with any nonzero error is *robust* (:func:`is_robust`): its closed form is
:func:`core.robust_acc_bounds` and its condition (11) the robust one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from core import ErrorBounds
from verify.sets.definition import (
    ParameterKey,
    ParameterSet,
    braking_capability,
    non_negative_number,
)

#: Each config key and the :class:`core.ErrorBounds` field it is (``E``, ``eq``, ``edq``). The
#: one place the two names meet; iterating gives the config keys.
ERROR_FIELDS = {"accel_error": "ddq", "position_error": "q", "velocity_error": "dq"}
#: The keys as the robust model declares them: in every set's entry, 0 where absent.
ERROR_KEYS = tuple(
    ParameterKey(key, 0.0, non_negative_number, always=True, condition="the robust condition")
    for key in ERROR_FIELDS
)
#: The end of the refusal of a key that no model applies to together with error bounds.
WITH_ERRORS = f"cannot be combined with error bounds {list(ERROR_FIELDS)}"


@dataclass(frozen=True)
class StateErrors:
    """Error bounds of one joint, named as the fields of :class:`core.ErrorBounds`.

    ``ddq`` (``E``) bounds ``|e(t)|`` (rad/s^2) inside every step; ``q`` and ``dq``
    (``eq``, ``edq``) are the half-widths of the state box around the measured state at
    step 0.
    """

    ddq: float = 0.0
    q: float = 0.0
    dq: float = 0.0

    def __post_init__(self) -> None:
        for field in (f.name for f in fields(self)):
            value = float(getattr(self, field))
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"StateErrors.{field} must be finite and >= 0, got {value}")
            object.__setattr__(self, field, value)

    @property
    def zero(self) -> bool:
        return self.ddq == self.q == self.dq == 0.0

    @classmethod
    def of(cls, params: ParameterSet) -> StateErrors:
        """The errors a parameter set carries (its config keys mapped by :data:`ERROR_FIELDS`)."""
        return cls(**error_values(params))


def error_values(params: ParameterSet) -> dict[str, float]:
    """The error bounds of ``params`` by their :class:`core.ErrorBounds` names."""
    return {name: params.options.get(key, 0.0) for key, name in ERROR_FIELDS.items()}


def error_bounds(params: ParameterSet) -> ErrorBounds:
    """The error bounds as a one-joint :class:`core.ErrorBounds`."""
    return ErrorBounds(**{name: np.array([v]) for name, v in error_values(params).items()})


def is_robust(params: ParameterSet) -> bool:
    """Whether any error bound of ``params`` is nonzero (the robust bounds apply)."""
    return any(key in params.options for key in ERROR_FIELDS)


def braking(params: ParameterSet) -> float:
    """:func:`~verify.sets.definition.braking_capability` ``ddq_max - E`` of the set's
    ``accel_error`` (the braking of (8)-(9) in ``K_E``)."""
    return braking_capability(params.ddq_max, params.options.get("accel_error", 0.0))
