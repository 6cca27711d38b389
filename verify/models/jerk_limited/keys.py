"""The jerk-limited model's ``[[parameter_sets]]`` key ``jerk_max`` and what it derives.

``jerk_max`` (``J``, rad/s^3, in :data:`JERK_RANGE`; absent: unlimited). A *jerk set*
constrains successive commands by ``|a_k - a_{k-1}| <= J dt``; its states are
``(q, dq, ddq_prev)`` (``docs/jerk_oracles.md``). Jerk and error bounds together are refused:
no program here covers both.
"""

from __future__ import annotations

import math

from core import JointLimits
from verify.formatting import shortened
from verify.models.robust.keys import ERROR_FIELDS, WITH_ERRORS
from verify.sets.definition import ConfigError, ParameterKey, ParameterSet, finite_float

#: The key of the jerk limit.
JERK_FIELD = "jerk_max"
#: ``jerk_max`` [rad/s^3]: the jerk sampler's recovery distance ``ddq_max^3 / J^2`` and the
#: stopping steps ``ddq_max / (J dt)`` stay finite inside it (Franka's arms: 5000 to 10000).
JERK_RANGE = (1e-6, 1e12)


def parse_jerk(value: object, where: str) -> float:
    """``value`` as a float in :data:`JERK_RANGE`, else :class:`ConfigError`."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where} must be a number, got {type(value).__name__} {value!r}")
    number = finite_float(value)
    low, high = JERK_RANGE
    if number is None or not low <= number <= high:
        raise ConfigError(
            f"{where} = {shortened(repr(value))} is outside the supported range "
            f"[{low:g}, {high:g}]; rescale the units"
        )
    return number


#: The key as the jerk model declares it: in every certificate entry (``null`` but in a jerk
#: set's), a column of the report.
JERK_KEY = ParameterKey(
    JERK_FIELD,
    None,
    parse_jerk,
    excludes=tuple(ERROR_FIELDS),
    exclusion=WITH_ERRORS,
    listed=True,
    unit="rad/s^3",
    condition="the jerk condition",
)


def has_jerk(params: ParameterSet) -> bool:
    """Whether the set has a jerk limit (its states are ``(q, dq, ddq_prev)``)."""
    return JERK_FIELD in params.options


def jerk_step(params: ParameterSet) -> float:
    """``J dt``: the largest change of the command from one step to the next (inf if none)."""
    jerk = params.options.get(JERK_FIELD)
    return math.inf if jerk is None else jerk * params.dt


def jerk_limits(params: ParameterSet) -> JointLimits:
    """The one-joint :class:`core.JointLimits` with the jerk limit ``dddq_max``."""
    if not has_jerk(params):
        raise ValueError(f"parameter set {params.name!r} has no jerk limit")
    limits = params.limits
    return JointLimits(
        limits.q_min,
        limits.q_max,
        limits.dq_max,
        limits.ddq_max,
        dddq_max=params.options[JERK_FIELD],
    )
