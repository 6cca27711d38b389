"""The settling models' ``[[parameter_sets]]`` key ``settle``.

A nominal or jerk set may be a *settle set*, ``settle = true``: its bounds under test are the
settling bounds (``core.acc_bounds(..., settle=True)``, for a jerk set
``core.jerk_acc_bounds(..., settle=True)``), the commands from which the joint can still come
to rest inside its limits with a stop that ends at rest at a sample without reversing
(``docs/settling_oracles.md``). Settling bounds with error bounds are refused (no robust
settling bounds exist).
"""

from __future__ import annotations

from verify.models.robust.keys import ERROR_FIELDS, WITH_ERRORS
from verify.sets.definition import ConfigError, ParameterKey, ParameterSet

#: The key of the flag (``True``: the settling bounds are under test).
SETTLE_FIELD = "settle"


def parse_settle(value: object, where: str) -> bool:
    """``value`` if it is a bool, else :class:`ConfigError`."""
    if not isinstance(value, bool):
        raise ConfigError(f"{where} must be true or false, got {value!r}")
    return value


#: The key as the settling models declare it: only in a settle set's entry.
SETTLE_KEY = ParameterKey(
    SETTLE_FIELD,
    False,
    parse_settle,
    excludes=tuple(ERROR_FIELDS),
    exclusion=f"{WITH_ERRORS}: there are no robust settling bounds to certify",
)


def settles(params: ParameterSet) -> bool:
    """Whether the set is a settle set (its settling bounds are under test)."""
    return bool(params.options.get(SETTLE_FIELD, False))
