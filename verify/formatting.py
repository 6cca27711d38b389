"""Formatting of numbers, verdicts, times and absent values for tables and claims."""

from __future__ import annotations

import math

#: What a table cell shows for an absent value.
ABSENT = "–"
#: The verdict of a claim whose evidence is too thin to decide it either way.
UNDECIDED = "not enough evidence"


def shortened(text: str) -> str:
    """``text``, its middle elided when long (a 400-digit integer), for one-line messages."""
    return text if len(text) <= 24 else f"{text[:12]}...{text[-6:]} ({len(text)} characters)"


def num(value, digits: int = 3) -> str:
    """A number with ``digits`` significant digits (``ABSENT`` for None/NaN/non-numbers)."""
    if value is None or isinstance(value, bool):
        return ABSENT if value is None else str(value).lower()
    if isinstance(value, int):
        return str(value)
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(value):
        return ABSENT
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if value == 0.0:
        return "0"
    if 1e-3 <= abs(value) < 1e5:
        text = f"{value:.{digits}g}"
        return f"{value:.0f}" if "e" in text else text
    return f"{value:.{max(digits - 1, 0)}e}"


def percent(value, decimals: int = 1) -> str:
    """A fraction as a percentage."""
    if value is None:
        return ABSENT
    value = float(value)
    return ABSENT if math.isnan(value) else f"{100.0 * value:.{decimals}f} %"


def yes_no(value) -> str:
    """``yes``/``no``; ``ABSENT`` for None."""
    if value is None:
        return ABSENT
    return "yes" if value else "no"


def verdict(value) -> str:
    """A reproduction verdict: ``reproduced``, ``not reproduced`` or ``not measured``."""
    if value is None:
        return "not measured"
    if isinstance(value, str):
        return value
    return "reproduced" if value else "not reproduced"


def seconds(value) -> str:
    """A duration with an SI prefix (``1.23 ms``)."""
    if value is None:
        return ABSENT
    value = float(value)
    if math.isnan(value):
        return ABSENT
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if abs(value) >= scale:
            return f"{value / scale:.3g} {unit}"
    return f"{value:.3g} s"
