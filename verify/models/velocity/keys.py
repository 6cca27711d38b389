"""The velocity model's ``[[parameter_sets]]`` keys ``command`` and ``ddq_min``.

``command = "velocity"`` makes a *velocity set*: the joint is commanded a velocity held over
each step, ``q_{k+1} = q_k + dt v_k``, and the bounds under test are those of the next
command ``v_0`` at the state ``(q, dq_prev)`` (``core.velocity_bounds``,
``docs/velocity_oracles.md``); ``ddq_max`` and ``ddq_min`` bound the change of the command
per step over ``dt``. ``"acceleration"`` (the default, the paper's joint) is the key's
absence. A velocity set may have asymmetric limits, ``ddq_min`` (negative; absent:
``-ddq_max``). Velocity sets with error bounds, a jerk limit or ``settle`` are refused: no
program here covers them.
"""

from __future__ import annotations

from core import JointLimits
from verify.formatting import shortened
from verify.models.jerk_limited.keys import JERK_FIELD
from verify.models.robust.keys import ERROR_FIELDS
from verify.models.settle.keys import SETTLE_FIELD
from verify.sets.definition import RATE_RANGE, ConfigError, ParameterKey, ParameterSet, finite_float

#: The key of the commanded quantity.
COMMAND_FIELD = "command"
#: Its values: the paper's joint (the default) and the velocity-commanded joint.
ACCELERATION, VELOCITY = "acceleration", "velocity"
COMMANDS = (ACCELERATION, VELOCITY)
#: The key of the lower limit on the change of the command per step over ``dt`` [rad/s^2].
DDQ_MIN_FIELD = "ddq_min"
#: The keys a velocity set cannot carry, and why.
NOT_WITH_VELOCITY = (*ERROR_FIELDS, JERK_FIELD, SETTLE_FIELD)
WITH_OTHER_MODELS = (
    "cannot be combined with error bounds, jerk_max or settle: no velocity program covers them"
)


def parse_command(value: object, where: str) -> str:
    """``value`` if it is one of :data:`COMMANDS`, else :class:`ConfigError`."""
    if not isinstance(value, str) or value not in COMMANDS:
        raise ConfigError(f"{where} must be one of {list(COMMANDS)}, got {shortened(repr(value))}")
    return value


def parse_ddq_min(value: object, where: str) -> float:
    """``value`` as a negative float whose magnitude is in
    :data:`~verify.sets.definition.RATE_RANGE`, else :class:`ConfigError`."""
    number = finite_float(value)
    if number is None:
        raise ConfigError(f"{where} must be a finite number, got {shortened(repr(value))}")
    low, high = RATE_RANGE
    if not -high <= number <= -low:
        raise ConfigError(
            f"{where} = {shortened(repr(value))} must be negative, with a magnitude in "
            f"[{low:g}, {high:g}]"
        )
    return number


#: ``command`` as the velocity model declares it: only in a velocity set's entry.
COMMAND_KEY = ParameterKey(
    COMMAND_FIELD,
    ACCELERATION,
    parse_command,
    excludes=NOT_WITH_VELOCITY,
    exclusion=f"= {VELOCITY!r} {WITH_OTHER_MODELS}",
)
#: ``ddq_min``: only in the entry of a velocity set that carries it, a column of the report.
DDQ_MIN_KEY = ParameterKey(DDQ_MIN_FIELD, None, parse_ddq_min, unit="rad/s^2")


def is_velocity_set(params: ParameterSet) -> bool:
    """Whether the set is a velocity set (``command = "velocity"``)."""
    return params.options.get(COMMAND_FIELD) == VELOCITY


def ddq_min(params: ParameterSet) -> float:
    """The set's ``ddq_min`` (``-ddq_max`` where absent)."""
    value = params.options.get(DDQ_MIN_FIELD)
    return -params.ddq_max if value is None else float(value)


def command_steps(params: ParameterSet) -> tuple[float, float]:
    """``(h_d, h_u) = (-ddq_min dt, ddq_max dt)``: the largest decrease and increase of the
    command from one step to the next."""
    return -ddq_min(params) * params.dt, params.ddq_max * params.dt


def velocity_limits(params: ParameterSet) -> JointLimits:
    """The one-joint :class:`core.JointLimits` with the set's ``ddq_min``."""
    limits = params.limits
    return JointLimits(
        limits.q_min, limits.q_max, limits.dq_max, limits.ddq_max, ddq_min=ddq_min(params)
    )
