"""One-joint parameter sets: the unit a certification campaign samples and checks.

A parameter set is the six fields every config file's ``[[parameter_sets]]`` table holds,
``q_min, q_max, dq_max, ddq_max, dt`` and a ``name`` (symmetric acceleration limits, as in
the paper), and the optional keys of the bounds models (:attr:`ParameterSet.options`). Each
model declares its keys (:class:`ParameterKey`,
:attr:`verify.models.base.BoundsModel.parameter_keys`: name, default, validation, exclusions,
unit); the registry (:func:`verify.models.parameter_keys`) refuses a key no model declares
and a combination of keys no single model applies to. Which model a set is of, and so its
closed form, sampler, oracles, condition (:attr:`condition_11`) and horizon
(:attr:`stopping_steps`), is :attr:`ParameterSet.model`; what a key means is the declaring
model's (``verify/models/<model>/keys.py``).
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from core import ConditionWarning, InvalidLimitsError, JointLimits, acc_bounds
from verify.formatting import shortened

#: The module of the registry of bounds models (``model_of``, ``parameter_keys``), imported
#: by name on first use as the oracles' ``"module:Class"`` entries are: it builds on this
#: module, so this module cannot import it.
MODEL_REGISTRY = "verify.models"


FIELDS = ("name", "q_min", "q_max", "dq_max", "ddq_max", "dt")
#: The supported magnitudes (SI units: rad, rad/s, rad/s^2, s), far beyond any joint: inside
#: them every derived quantity of the campaign (one step's travel ``ddq_max dt^2``, braking
#: distances ``dq_max^2 / ddq_max``, the sampler's offsets of at least 1e-4 rad beyond a
#: limit) stays resolvable in double precision; outside them it silently need not.
MAX_ABS_POSITION = 1e6
RATE_RANGE = (1e-6, 1e6)  # dq_max and ddq_max
DT_RANGE = (1e-6, 10.0)
#: The smallest ``dq_max / (ddq_max dt)`` accepted: below it one step's velocity change
#: dwarfs the velocity limit, and the sampler's states just beyond it round onto it.
MIN_STOPPING_STEPS = 1e-6


def finite_float(value: object) -> float | None:
    """``value`` as a float when it is a number (not a bool) that a float holds finitely;
    ``None`` otherwise (a string, ``inf``, ``nan``, an integer beyond the range of a float)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        number = float(value)
    except OverflowError:  # an integer of more than 308 digits
        return None
    return number if math.isfinite(number) else None


def braking_capability(ddq_max: float, error: float) -> float:
    """``b = ddq_max - E``: the deceleration a full-braking command guarantees against every
    error ``|e(t)| <= E``, the braking of (8)-(9) in the robust kernel (``E = 0``: ``ddq_max``)."""
    return ddq_max - error


def full_braking_steps(dq_max: float, braking: float, dt: float) -> int:
    """``ceil(dq_max / (b dt))``: the steps of full braking ``b`` that stop any ``|dq| <= dq_max``
    (a quotient at most ``1e-12`` above an integer, a rounding, counts as that integer)."""
    return math.ceil(dq_max / (braking * dt) - 1e-12)


def stopping_horizon(dq_max: float, braking: float, dt: float) -> int:
    """``N* = ceil(dq_max / (b dt)) + 2``: under (11) a viable state of (4) stops within it,
    braking with ``b`` (:func:`braking_capability`), so the truncated (4) with ``dq_N = 0`` is
    exact once ``N >= N*`` (``docs/design.md``; robust: ``docs/robust_oracles.md``)."""
    return full_braking_steps(dq_max, braking, dt) + 2


def one_joint_limits(q_min: float, q_max: float, dq_max: float, ddq_max: float) -> JointLimits:
    """:class:`core.JointLimits` of a single joint (arrays of shape ``(1,)``)."""
    return JointLimits(*(np.array([float(x)]) for x in (q_min, q_max, dq_max, ddq_max)))


class ConfigError(ValueError):
    """A parameter set or campaign configuration is invalid; the message says where."""


@dataclass(frozen=True)
class ParameterKey:
    """One optional ``[[parameter_sets]]`` key of a bounds model, declared by the model.

    ``parse(value, where)`` returns the normalised value or raises :class:`ConfigError`
    (``where`` names the set and the key); a value equal to ``default`` is the key's absence.
    ``always``: the key is in every set's :meth:`ParameterSet.to_dict` and certificate entry,
    with ``default`` where absent; otherwise only in the sets that carry it, except that a
    ``listed`` key is in every certificate entry (``null`` where absent).
    ``excludes``: keys it cannot be combined with (no model applies to both), refused with
    ``"<where> <exclusion>"``. ``unit``: the unit of its column in the report's parameter-set
    table, ``None`` for no column.
    """

    name: str
    default: Any
    parse: Callable[[object, str], Any]
    always: bool = False
    excludes: tuple[str, ...] = ()
    exclusion: str = ""
    listed: bool = False
    unit: str | None = None
    #: The name of the condition (11) of the model the key selects, as the certificate
    #: names it (:attr:`verify.artifacts.certificate.ParameterSetVerdict.condition`).
    condition: str | None = None


def non_negative_number(value: object, where: str) -> float:
    """``value`` as a finite float ``>= 0`` (:func:`finite_float`), else :class:`ConfigError`."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where} must be a number")
    number = finite_float(value)
    if number is None:
        raise ConfigError(f"{where} must be finite in a float, got {shortened(repr(value))}")
    if number < 0:
        raise ConfigError(f"{where} must be >= 0")
    return number


def _registry() -> Any:
    return importlib.import_module(MODEL_REGISTRY)


@dataclass(frozen=True, init=False)
class ParameterSet:
    """Limits of one joint, the control time step and the models' optional keys.

    ``ParameterSet(name, q_min, q_max, dq_max, ddq_max, dt, **keys)``: ``keys`` (or a
    mapping ``options``) are the keys the models declare; :attr:`options` holds those whose
    value is not the key's default, and each reads as an attribute (its default where
    absent), so :func:`dataclasses.replace` sets or clears one by name.
    """

    name: str
    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    dt: float
    options: Mapping[str, Any] = field(default_factory=dict, hash=False)

    def __init__(
        self,
        name: str,
        q_min: float,
        q_max: float,
        dq_max: float,
        ddq_max: float,
        dt: float,
        options: Mapping[str, Any] | None = None,
        **keys: Any,
    ) -> None:
        for key, value in zip(FIELDS, (name, q_min, q_max, dq_max, ddq_max, dt), strict=True):
            object.__setattr__(self, key, value)
        object.__setattr__(self, "options", {**(options or {}), **keys})
        self.__post_init__()

    def __getattr__(self, key: str) -> Any:
        """A model's key (:class:`ParameterKey`): its value, the default where absent."""
        declared = _registry().parameter_keys() if not key.startswith("_") else {}
        if key not in declared:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {key!r}")
        return self.__dict__.get("options", {}).get(key, declared[key].default)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"parameter set name must be a non-empty string, got {self.name!r}")
        if not self.name.isprintable():  # names are printed: no control or ANSI characters
            raise ConfigError(
                f"parameter set name {self.name!r} holds a control character; use printable "
                "characters only"
            )
        for key in FIELDS[1:]:
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(f"parameter set {self.name!r}: {key} must be a number")
            number = finite_float(value)
            if number is None:
                raise ConfigError(
                    f"parameter set {self.name!r}: {key} must be finite in a float, got "
                    f"{shortened(repr(value))}"
                )
            object.__setattr__(self, key, number)
        object.__setattr__(self, "options", self._checked_options())
        if self.dt <= 0.0:
            raise ConfigError(f"parameter set {self.name!r}: dt must be positive")
        try:
            self.limits  # noqa: B018 - validates the limits
        except InvalidLimitsError as error:
            raise ConfigError(f"parameter set {self.name!r}: {error}") from None
        self._check_scale()
        try:
            model = self.model
        except ValueError as error:
            raise ConfigError(str(error)) from None
        model.check(self)

    def _checked_options(self) -> dict[str, Any]:
        """The models' keys normalised, the defaults dropped, in the registry's order;
        refuses a key no model declares and the combinations the keys exclude."""
        declared = _registry().parameter_keys()
        unknown = [key for key in self.options if key not in declared]
        if unknown:
            raise ConfigError(
                f"parameter set {self.name!r}: unknown key {unknown[0]!r}; the known keys "
                f"are {[*FIELDS, *declared]}"
            )
        options = {}
        for key, spec in declared.items():
            if key in self.options and self.options[key] is not spec.default:
                value = spec.parse(self.options[key], f"parameter set {self.name!r}: {key}")
                if value != spec.default:
                    options[key] = value
        for key in options:
            spec = declared[key]
            if any(other in options for other in spec.excludes):
                raise ConfigError(f"parameter set {self.name!r}: {key} {spec.exclusion}")
        return options

    def _check_scale(self) -> None:
        """Refuse limits outside the supported magnitudes (:data:`MAX_ABS_POSITION`,
        :data:`RATE_RANGE`, :data:`DT_RANGE`, :data:`MIN_STOPPING_STEPS`), and limits on which
        Algorithm 3 is not finite at the corners of the state box."""
        where = f"parameter set {self.name!r}"
        ranges = {
            "q_min": (-MAX_ABS_POSITION, MAX_ABS_POSITION),
            "q_max": (-MAX_ABS_POSITION, MAX_ABS_POSITION),
            "dq_max": RATE_RANGE,
            "ddq_max": RATE_RANGE,
            "dt": DT_RANGE,
        }
        for key, (low, high) in ranges.items():
            value = getattr(self, key)
            if not low <= value <= high:
                raise ConfigError(
                    f"{where}: field {key!r} = {value:g} is outside the supported range "
                    f"[{low:g}, {high:g}]; rescale the units"
                )
        steps = self.dq_max / (self.ddq_max * self.dt)
        if steps < MIN_STOPPING_STEPS:
            raise ConfigError(
                f"{where}: dq_max / (ddq_max dt) = {steps:g}: one step changes the velocity by "
                f"more than {1 / MIN_STOPPING_STEPS:g} times dq_max; lower dt"
            )
        q = np.array(
            [self.q_min, self.q_min, self.q_max, self.q_max, 0.5 * (self.q_min + self.q_max)]
        )
        dq = np.array([-self.dq_max, self.dq_max, -self.dq_max, self.dq_max, 0.0])
        try:
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", ConditionWarning)
                lb, ub = acc_bounds(q[:, None], dq[:, None], self.limits, self.dt)
        except (ValueError, ArithmeticError) as error:
            raise ConfigError(f"{where}: Algorithm 3 fails on these limits ({error})") from None
        if not (np.isfinite(lb).all() and np.isfinite(ub).all()):
            raise ConfigError(
                f"{where}: Algorithm 3 is not finite at the corners of the state box; "
                "rescale the units"
            )

    def replace(self, **changes: Any) -> ParameterSet:
        """The set with ``changes`` to its fields or its models' keys (a key set to its
        default is cleared), validated as a new set."""
        return dataclasses.replace(self, **changes)

    def model_keys(self) -> dict[str, Any]:
        """The models' keys as :meth:`to_dict` and the certificate carry them: every key
        declared ``always`` (its default where absent) and the others the set carries."""
        declared = _registry().parameter_keys()
        return {
            key: self.options.get(key, spec.default)
            for key, spec in declared.items()
            if spec.always or key in self.options
        }

    def certificate_keys(self) -> dict[str, Any]:
        """The models' keys as the set's certificate entry carries them: :meth:`model_keys`
        and every ``listed`` key (``None`` where absent)."""
        declared = _registry().parameter_keys()
        listed = {key: None for key, spec in declared.items() if spec.listed}
        return {**listed, **self.model_keys()}

    def to_dict(self) -> dict:
        """The set as a config file's ``[[parameter_sets]]`` table holds it: the six fields
        and :meth:`model_keys`."""
        return {**{key: getattr(self, key) for key in FIELDS}, **self.model_keys()}

    @property
    def limits(self) -> JointLimits:
        """The one-joint :class:`core.JointLimits`."""
        return one_joint_limits(self.q_min, self.q_max, self.dq_max, self.ddq_max)

    @property
    def model(self) -> Any:
        """The set's :class:`verify.models.base.BoundsModel` (:func:`verify.models.model_of`)."""
        return _registry().model_of(self)

    @property
    def condition_11(self) -> bool:
        """Whether the model's condition (11) holds, so that the closed form is claimed exact
        for (4) (:meth:`verify.models.base.BoundsModel.condition`)."""
        return self.model.condition(self)

    @property
    def stopping_steps(self) -> int:
        """The model's stopping horizon ``N*``
        (:meth:`verify.models.base.BoundsModel.stopping_steps`)."""
        return self.model.stopping_steps(self)
