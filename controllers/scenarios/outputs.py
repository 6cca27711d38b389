"""What a scenario returns: its summary (JSON-ready) and its trajectories (for ``.npz``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ScenarioOutput:
    """A scenario's results: ``summary`` holds ``ok``, ``scenario``, ``quick``, ``methods``
    (the metrics of each bounds method) and ``parameters``; ``arrays`` the trajectories as
    ``f"{method}/{field}"``. Writing them is the caller's job (``python -m verify simulate``).
    """

    summary: dict
    arrays: dict[str, np.ndarray]


def format_number(value, spec: str) -> str:
    """``value`` formatted with ``spec``, or ``-`` where it was not measured (``None``)."""
    return "-" if value is None else format(value, spec)
