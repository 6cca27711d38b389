"""Reading back the scenarios' printed summary tables, for the tests that check them."""

from __future__ import annotations

import pytest


def rows_of(lines: list[str], names) -> dict[str, list[str]]:
    """The cells after the method name of the first row of each method in ``names``."""
    rows: dict[str, list[str]] = {}
    for line in lines:
        name, *cells = line.split()
        if name in names and name not in rows:
            rows[name] = cells
    assert set(rows) == set(names), sorted(set(names) - set(rows))
    return rows


def assert_printed(cell: str, value, rel: float = 5e-3, abs_: float = 0.0) -> None:
    """``cell`` shows ``value``: ``-`` for ``None``, else the number to the printed digits."""
    if value is None:
        assert cell == "-"
    else:
        assert float(cell) == pytest.approx(value, rel=rel, abs=abs_)
