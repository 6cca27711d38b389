"""The per-method table of the scenario sections (Fig. 4 and Fig. 5)."""

from __future__ import annotations

from collections.abc import Mapping

from controllers.scenarios.metrics import MethodError, Metrics
from verify.formatting import ABSENT, num

from ..document import Table


def method_table(methods: Mapping[str, Metrics | MethodError], columns, caption: str) -> Table:
    """One row per method with the metrics named by ``columns`` (``(label, field)`` pairs);
    a failed method shows its error. A field its metrics do not have raises
    :class:`~controllers.scenarios.metrics.UnknownMetricError` (the section fails, rather than
    showing the column as not measured)."""
    rows = []
    for name, entry in methods.items():
        if isinstance(entry, MethodError):
            rows.append([name, f"error: {entry.error}"] + [ABSENT] * (len(columns) - 1))
            continue
        rows.append([name] + [num(entry.value(key)) for _, key in columns])
    return Table(["method", *(label for label, _ in columns)], rows, caption)
