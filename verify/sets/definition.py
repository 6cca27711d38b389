"""One-joint parameter sets: the unit a certification campaign samples and checks.

A parameter set is the six fields of a config file's ``[[parameter_sets]]`` table (whose
keys for the optional fields below are the API's names, ``ddq_error``, ``q_error``,
``dq_error``, ``dddq_max``: :mod:`verify.sets.config_file`; the fields, the stored
configuration and the certificate keep the names below):
``q_min, q_max, dq_max, ddq_max, dt`` and a ``name`` (symmetric acceleration limits, as in
the paper), and optionally the three error bounds of the robust bounds (:data:`ERROR_FIELDS`,
default 0): ``accel_error`` (``E``, rad/s^2, on the applied acceleration at every instant of
a step), ``position_error`` and ``velocity_error`` (on the measured state). A set with any
nonzero error is *robust*: its closed form is :func:`core.robust_acc_bounds`, its condition
(11) the robust one (:func:`core.satisfies_robust_discretization_condition`) and its oracles
the robust ones (:func:`verify.oracles.build_oracle`). A robust set whose robust kernel is
empty is refused (:class:`ConfigError`).

A set may also carry a jerk limit, :data:`JERK_FIELD` ``jerk_max`` (``J``, rad/s^3, > 0; absent
or ``None``: unlimited). A *jerk set* constrains successive commands by
``|a_k - a_{k-1}| <= J dt``; its states are ``(q, dq, ddq_prev)``, its horizon oracles are those
of :mod:`verify.models.jerk_limited.horizon` and its stopping horizon is
:attr:`ParameterSet.stopping_steps` (``docs/jerk_oracles.md``). Jerk and
error bounds together are refused: no program here covers both.

A nominal or jerk set may be a *settle set*, :data:`SETTLE_FIELD` ``settle = True``: its bounds
under test are the settling bounds (``core.acc_bounds(..., settle=True)``, for a jerk set
``core.jerk_acc_bounds(..., settle=True)``), the commands from which the joint can still come
to rest inside its limits with a stop that ends at rest at a sample without reversing; its
oracles are the settle ones (``docs/settling_oracles.md``).
Settling bounds with error bounds are refused (no robust settling bounds exist).

The fields are the union of the keys of the bounds models (:mod:`verify.models`): which
model a set is of, and so its closed form, sampler, oracles, condition (:attr:`condition_11`)
and horizon (:attr:`stopping_steps`), is :attr:`ParameterSet.model`.
"""

from __future__ import annotations

import importlib
import math
import warnings
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from core import (
    BoundsError,
    ConditionWarning,
    ErrorBounds,
    InvalidLimitsError,
    JointLimits,
    RobustAccBoundsCalculator,
    acc_bounds,
)
from verify.formatting import shortened

#: The module of the registry of bounds models (``model_of``), imported by name on first
#: use as the oracles' ``"module:Class"`` entries are: it builds on this module, so this
#: module cannot import it.
MODEL_REGISTRY = "verify.models"


FIELDS = ("name", "q_min", "q_max", "dq_max", "ddq_max", "dt")
#: The optional error bounds of a robust set (default 0.0, finite, >= 0): each config key
#: and the :class:`core.ErrorBounds` field it is (``E``, ``eq``, ``edq``). The one place the
#: two names meet; iterating gives the config keys.
ERROR_FIELDS = {"accel_error": "ddq", "position_error": "q", "velocity_error": "dq"}
#: The optional jerk limit of a jerk set (rad/s^3; ``None`` = unlimited).
JERK_FIELD = "jerk_max"
#: The optional flag of a settle set (``True``: the settling bounds are under test).
SETTLE_FIELD = "settle"
#: The supported magnitudes (SI units: rad, rad/s, rad/s^2, s), far beyond any joint: inside
#: them every derived quantity of the campaign (one step's travel ``ddq_max dt^2``, braking
#: distances ``dq_max^2 / ddq_max``, the sampler's offsets of at least 1e-4 rad beyond a
#: limit) stays resolvable in double precision; outside them it silently need not.
MAX_ABS_POSITION = 1e6
RATE_RANGE = (1e-6, 1e6)  # dq_max and ddq_max
DT_RANGE = (1e-6, 10.0)
#: ``jerk_max`` [rad/s^3]: the jerk sampler's recovery distance ``ddq_max^3 / J^2`` and the
#: stopping steps ``ddq_max / (J dt)`` stay finite inside it (Franka's arms: 5000 to 10000).
JERK_RANGE = (1e-6, 1e12)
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


def braking_capability(ddq_max: float, accel_error: float) -> float:
    """``b = ddq_max - E``: the deceleration a full-braking command guarantees against every
    error ``|e(t)| <= E``, the braking of (8)-(9) in the robust kernel (``E = 0``: ``ddq_max``)."""
    return ddq_max - accel_error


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
        return cls(**params.error_values)


@dataclass(frozen=True)
class ParameterSet:
    """Limits of one joint, the control time step and the error bounds (robust sets)."""

    name: str
    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    dt: float
    accel_error: float = 0.0
    position_error: float = 0.0
    velocity_error: float = 0.0
    jerk_max: float | None = None
    settle: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"parameter set name must be a non-empty string, got {self.name!r}")
        if not self.name.isprintable():  # names are printed: no control or ANSI characters
            raise ConfigError(
                f"parameter set name {self.name!r} holds a control character; use printable "
                "characters only"
            )
        for field in (*FIELDS[1:], *ERROR_FIELDS):
            value = getattr(self, field)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(f"parameter set {self.name!r}: {field} must be a number")
            number = finite_float(value)
            if number is None:
                raise ConfigError(
                    f"parameter set {self.name!r}: {field} must be finite in a float, got "
                    f"{shortened(repr(value))}"
                )
            if field in ERROR_FIELDS and number < 0:
                raise ConfigError(f"parameter set {self.name!r}: {field} must be >= 0")
            object.__setattr__(self, field, number)
        if self.dt <= 0.0:
            raise ConfigError(f"parameter set {self.name!r}: dt must be positive")
        self._check_jerk()
        self._check_settle()
        try:
            self.limits  # noqa: B018 - validates the limits
        except InvalidLimitsError as error:
            raise ConfigError(f"parameter set {self.name!r}: {error}") from None
        self._check_scale()
        if self.robust:
            self._check_robust_kernel()

    def _check_jerk(self) -> None:
        """``jerk_max``: ``None`` or a number in :data:`JERK_RANGE`, and not with errors."""
        value = self.jerk_max
        if value is None:
            return
        where = f"parameter set {self.name!r}: {JERK_FIELD}"
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{where} must be a number, got {type(value).__name__} {value!r}")
        number = finite_float(value)
        low, high = JERK_RANGE
        if number is None or not low <= number <= high:
            raise ConfigError(
                f"{where} = {shortened(repr(value))} is outside the supported range "
                f"[{low:g}, {high:g}]; rescale the units"
            )
        if self.robust:
            raise ConfigError(f"{where} cannot be combined with error bounds {list(ERROR_FIELDS)}")
        object.__setattr__(self, "jerk_max", number)

    def _check_settle(self) -> None:
        """``settle``: a bool; not with error bounds."""
        where = f"parameter set {self.name!r}: {SETTLE_FIELD}"
        if not isinstance(self.settle, bool):
            raise ConfigError(f"{where} must be true or false, got {self.settle!r}")
        if not self.settle:
            return
        if self.robust:
            raise ConfigError(
                f"{where} cannot be combined with error bounds {list(ERROR_FIELDS)}: there "
                "are no robust settling bounds to certify"
            )

    def _check_robust_kernel(self) -> None:
        """Refuse errors for which no measured state has a robust interval (core says why).

        A set outside its condition is a valid set (:attr:`condition_11` says so and the
        certificate judges it), so the :class:`core.ConditionWarning` is silenced here and in
        :meth:`_check_scale`."""
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConditionWarning)
                RobustAccBoundsCalculator(self.limits, self.dt, self.errors)
        except BoundsError as error:
            raise ConfigError(f"parameter set {self.name!r}: {error}") from None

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
        for field, (low, high) in ranges.items():
            value = getattr(self, field)
            if not low <= value <= high:
                raise ConfigError(
                    f"{where}: field {field!r} = {value:g} is outside the supported range "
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

    def to_dict(self) -> dict:
        """The fields as a config file's ``[[parameter_sets]]`` table holds them: the nine
        of every set, ``jerk_max`` for a jerk set only and ``settle`` for a settle set only."""
        data = asdict(self)
        if self.jerk_max is None:
            del data[JERK_FIELD]
        if not self.settle:
            del data[SETTLE_FIELD]
        return data

    @property
    def error_values(self) -> dict[str, float]:
        """The error bounds by their :class:`core.ErrorBounds` names (``ddq``, ``q``, ``dq``)."""
        return {name: getattr(self, key) for key, name in ERROR_FIELDS.items()}

    @property
    def errors(self) -> ErrorBounds:
        """The error bounds as a one-joint :class:`core.ErrorBounds`."""
        return ErrorBounds(**{name: np.array([v]) for name, v in self.error_values.items()})

    @property
    def robust(self) -> bool:
        """Whether any error bound is nonzero (the robust bounds apply)."""
        return any(getattr(self, field) != 0.0 for field in ERROR_FIELDS)

    @property
    def jerk(self) -> bool:
        """Whether the set has a jerk limit (its states are ``(q, dq, ddq_prev)``)."""
        return self.jerk_max is not None

    @property
    def jerk_step(self) -> float:
        """``J dt``: the largest change of the command from one step to the next (inf if none)."""
        return math.inf if self.jerk_max is None else self.jerk_max * self.dt

    @property
    def braking(self) -> float:
        """:func:`braking_capability` ``ddq_max - E`` of the set's ``accel_error``."""
        return braking_capability(self.ddq_max, self.accel_error)

    @property
    def limits(self) -> JointLimits:
        """The one-joint :class:`core.JointLimits`."""
        return one_joint_limits(self.q_min, self.q_max, self.dq_max, self.ddq_max)

    @property
    def jerk_limits(self) -> JointLimits:
        """The one-joint :class:`core.JointLimits` with the jerk limit ``dddq_max``."""
        if self.jerk_max is None:
            raise ValueError(f"parameter set {self.name!r} has no jerk limit")
        limits = self.limits
        return JointLimits(
            limits.q_min, limits.q_max, limits.dq_max, limits.ddq_max, dddq_max=self.jerk_max
        )

    @property
    def model(self) -> Any:
        """The set's :class:`verify.models.base.BoundsModel` (:func:`verify.models.model_of`)."""
        return importlib.import_module(MODEL_REGISTRY).model_of(self)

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
