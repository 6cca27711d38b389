"""The per-method table of the scenario sections (Fig. 4 and Fig. 5)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from controllers.scenarios.metrics import MethodError, Metrics
from verify.formatting import ABSENT, num

from ..document import Table


@dataclass(frozen=True)
class Beyond:
    """A column showing a margin metric (positive inside the limit, negative beyond it) as
    the distance beyond the limit, its negation: above 0 is violated, as in the violation
    columns and in the figures' axes of the distance beyond a limit."""

    field: str

    def of(self, entry: Metrics) -> float | None:
        margin = entry.value(self.field)
        return None if margin is None else -margin


def _value(entry: Metrics, key: str | Beyond):
    return key.of(entry) if isinstance(key, Beyond) else entry.value(key)


def method_table(methods: Mapping[str, Metrics | MethodError], columns, caption: str) -> Table:
    """One row per method with the metrics named by ``columns`` (``(label, field)`` pairs,
    ``field`` a metric's name or a :class:`Beyond`); a failed method shows its error. A field
    its metrics do not have raises :class:`~controllers.scenarios.metrics.UnknownMetricError`
    (the section fails, rather than showing the column as not measured)."""
    rows = []
    for name, entry in methods.items():
        if isinstance(entry, MethodError):
            rows.append([name, f"error: {entry.error}"] + [ABSENT] * (len(columns) - 1))
            continue
        rows.append([name] + [num(_value(entry, key)) for _, key in columns])
    return Table(["method", *(label for label, _ in columns)], rows, caption)
