"""One-joint parameter sets: the unit a certification campaign samples and checks.

A parameter set is the six numbers of the DESIGN contract: ``q_min, q_max, dq_max,
ddq_max, dt`` and a ``name`` (symmetric acceleration limits, as in the paper).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from core import JointLimits, satisfies_discretization_condition

FIELDS = ("name", "q_min", "q_max", "dq_max", "ddq_max", "dt")


class ConfigError(ValueError):
    """A parameter set or campaign configuration is invalid; the message says where."""


@dataclass(frozen=True)
class ParameterSet:
    """Limits of one joint and the control time step."""

    name: str
    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    dt: float

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"parameter set name must be a non-empty string, got {self.name!r}")
        for field in FIELDS[1:]:
            value = getattr(self, field)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(f"parameter set {self.name!r}: {field} must be a number")
            if not math.isfinite(value):
                raise ConfigError(f"parameter set {self.name!r}: {field} must be finite")
            object.__setattr__(self, field, float(value))
        if self.dt <= 0.0:
            raise ConfigError(f"parameter set {self.name!r}: dt must be positive")
        try:
            self.limits  # noqa: B018 - validates the limits
        except ValueError as error:
            raise ConfigError(f"parameter set {self.name!r}: {error}") from None

    @classmethod
    def from_dict(cls, data: dict, where: str = "parameter set") -> ParameterSet:
        """Build from a TOML table; unknown or missing keys raise :class:`ConfigError`."""
        if not isinstance(data, dict):
            raise ConfigError(f"{where}: expected a table, got {type(data).__name__}")
        missing = [f for f in FIELDS if f not in data]
        unknown = sorted(set(data) - set(FIELDS))
        if missing or unknown:
            raise ConfigError(f"{where}: missing keys {missing}, unknown keys {unknown}")
        return cls(**{f: data[f] for f in FIELDS})

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def limits(self) -> JointLimits:
        """The one-joint :class:`core.JointLimits`."""
        return JointLimits(self.q_min, self.q_max, self.dq_max, self.ddq_max)

    @property
    def condition_11(self) -> bool:
        """Whether condition (11) holds, so that Algorithm 3 is claimed exact for (4)."""
        return bool(satisfies_discretization_condition(self.limits, self.dt)[0])

    @property
    def stopping_steps(self) -> int:
        """``N* = ceil(dq_max / (ddq_max dt)) + 2``: under (11) a viable state stops within it.

        See DESIGN §2: the truncated (4) with ``dq_N = 0`` is exact once ``N >= N*``.
        """
        return math.ceil(self.dq_max / (self.ddq_max * self.dt) - 1e-12) + 2
