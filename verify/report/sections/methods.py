"""The per-method table of the scenario sections (Fig. 4 and Fig. 5)."""

from __future__ import annotations

from verify.formatting import ABSENT, num

from ..document import Table


def method_table(methods: dict, columns, caption: str) -> Table:
    rows = []
    for name, entry in methods.items():
        if "error" in entry:
            rows.append([name, f"error: {entry['error']}"] + [ABSENT] * (len(columns) - 1))
            continue
        rows.append([name] + [num(entry.get(key)) for _, key in columns])
    return Table(["method", *(label for label, _ in columns)], rows, caption)
