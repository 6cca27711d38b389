"""The envelope model's ``[[parameter_sets]]`` keys: a velocity envelope of libfranka's form.

A jerk set (``jerk_max``) may carry the velocity envelope of :class:`core.VelocityEnvelope`
(``docs/velocity_envelope.md``): ``upper(q) = min(V, max(0, -offset + sqrt(2 decel (q_upper -
q)))) - margin`` and its mirror ``lower(q)``, at every sample. The keys, one per field of
:class:`core.VelocityEnvelope`:

* ``envelope_v_max`` (``V``, rad/s), ``envelope_offset`` (rad/s), ``envelope_decel``
  (rad/s^2), ``envelope_q_upper`` and ``envelope_q_lower`` (rad): all five or none;
* ``envelope_margin`` (rad/s, optional: absent is :class:`core.VelocityEnvelope`'s default,
  libfranka's 1e-3).

Each is a finite number; the set validates them as :class:`core.VelocityEnvelope` does.
The keys are in an envelope set's certificate entry (not in the others').
"""

from __future__ import annotations

from core import JointLimits, VelocityEnvelope
from verify.formatting import shortened
from verify.models.jerk_limited.keys import JERK_FIELD, has_jerk, jerk_limits
from verify.models.robust.keys import ERROR_FIELDS, WITH_ERRORS
from verify.models.settle.keys import SETTLE_FIELD
from verify.models.velocity.keys import COMMAND_FIELD
from verify.sets.definition import ConfigError, ParameterKey, ParameterSet, finite_float

#: The keys of the five fields every envelope gives, in the order of
#: :class:`core.VelocityEnvelope`.
REQUIRED_FIELDS = (
    "envelope_v_max",
    "envelope_offset",
    "envelope_decel",
    "envelope_q_upper",
    "envelope_q_lower",
)
#: The key of the margin (absent: :class:`core.VelocityEnvelope`'s default).
MARGIN_FIELD = "envelope_margin"
#: Every envelope key.
ENVELOPE_FIELDS = (*REQUIRED_FIELDS, MARGIN_FIELD)


def parse_number(value: object, where: str) -> float:
    """``value`` as a finite float, else :class:`ConfigError`."""
    number = finite_float(value)
    if number is None:
        raise ConfigError(f"{where} must be a finite number, got {shortened(repr(value))}")
    return number


def _key(name: str) -> ParameterKey:
    return ParameterKey(
        name,
        None,
        parse_number,
        excludes=(*ERROR_FIELDS, SETTLE_FIELD, COMMAND_FIELD),
        exclusion=f"{WITH_ERRORS}, settle or command: the envelope is certified for the "
        "jerk-limited bounds only",
    )


#: The keys as the envelope model declares them.
ENVELOPE_KEYS = tuple(_key(name) for name in ENVELOPE_FIELDS)


def has_envelope(params: ParameterSet) -> bool:
    """Whether the set carries a velocity envelope (any of its keys)."""
    return any(name in params.options for name in ENVELOPE_FIELDS)


def envelope(params: ParameterSet) -> VelocityEnvelope:
    """The set's one-joint :class:`core.VelocityEnvelope`.

    Raises:
        ConfigError: a required key is missing, or the values are not a valid envelope.
    """
    missing = [name for name in REQUIRED_FIELDS if name not in params.options]
    if missing:
        raise ConfigError(
            f"parameter set {params.name!r}: a velocity envelope needs {list(REQUIRED_FIELDS)}; "
            f"missing {missing}"
        )
    v_max, offset, decel, q_upper, q_lower = (params.options[name] for name in REQUIRED_FIELDS)
    margin = {"margin": params.options[MARGIN_FIELD]} if MARGIN_FIELD in params.options else {}
    try:
        return VelocityEnvelope(v_max, offset, decel, q_upper, q_lower, **margin)
    except ValueError as error:
        raise ConfigError(f"parameter set {params.name!r}: {error}") from None


def envelope_limits(params: ParameterSet) -> JointLimits:
    """The one-joint :class:`core.JointLimits` with the jerk limit and the envelope."""
    if not has_jerk(params):
        raise ConfigError(
            f"parameter set {params.name!r}: a velocity envelope needs a jerk limit "
            f"({JERK_FIELD}): only the jerk-limited bounds honour it"
        )
    return jerk_limits(params).with_velocity_envelope(envelope(params))
