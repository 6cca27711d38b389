"""The per-method table of the scenario sections (Fig. 4, Fig. 5, the jerk-limited Panda)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from controllers.scenarios.metrics import MethodError, Metrics
from verify.formatting import ABSENT, num

from ..document import Table
from ..trajectories import VIOLATED


@dataclass(frozen=True)
class Beyond:
    """A column showing a margin metric (positive inside the limit, negative beyond it) as
    the distance beyond the limit, its negation: above 0 is violated, as in the violation
    columns and in the figures' axes of the distance beyond a limit."""

    field: str

    def of(self, entry: Metrics) -> float | None:
        margin = entry.value(self.field)
        return None if margin is None else -margin


@dataclass(frozen=True)
class Settled:
    """A column showing a field of the method's settling metrics
    (:class:`~controllers.scenarios.metrics.SettlingMetrics`, its ``settling``); where the
    field is ``None`` the column shows ``none`` (e.g. "never" for the time to rest). A rest
    gap is a margin: ``beyond`` shows it negated, as :class:`Beyond` does."""

    field: str
    none: str = ABSENT
    beyond: bool = False

    def of(self, entry: Metrics) -> float | str | None:
        value = entry.value("settling").value(self.field)
        if value is None:
            return self.none
        return -value if self.beyond else value


#: The settling columns every scenario table shows (docs/metrics.md, "Settling").
SETTLING_COLUMNS = (
    ("RMS acceleration after contact [rad/s^2]", Settled("acceleration_rms_after_contact")),
    ("time to rest [s]", Settled("rest_time", "never")),
    (f"rest position beyond the limit [rad] ({VIOLATED})", Settled("rest_gap", beyond=True)),
    ("the same / range", Settled("rest_gap_relative", beyond=True)),
)


def _value(entry: Metrics, key: str | Beyond | Settled):
    return key.of(entry) if isinstance(key, Beyond | Settled) else entry.value(key)


def method_table(methods: Mapping[str, Metrics | MethodError], columns, caption: str) -> Table:
    """One row per method with the metrics named by ``columns`` (``(label, field)`` pairs,
    ``field`` a metric's name, a :class:`Beyond` or a :class:`Settled`); a failed method
    shows its error. A field its metrics do not have raises
    :class:`~controllers.scenarios.metrics.UnknownMetricError` (the section fails, rather
    than showing the column as not measured)."""
    rows = []
    for name, entry in methods.items():
        if isinstance(entry, MethodError):
            rows.append([name, f"error: {entry.error}"] + [ABSENT] * (len(columns) - 1))
            continue
        rows.append([name] + [num(_value(entry, key)) for _, key in columns])
    return Table(["method", *(label for label, _ in columns)], rows, caption)
