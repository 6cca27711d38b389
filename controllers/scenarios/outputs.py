"""What every scenario writes: ``<stem>.json`` (the summary) and ``<stem>_trajectories.npz``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def write_outputs(out_dir: Path, stem: str, summary: dict, arrays: dict) -> None:
    """Write the summary as JSON and the trajectories (``method/field`` keys) as npz."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / f"{stem}.json").write_text(json.dumps(summary, indent=2) + "\n")
    np.savez(out_dir / f"{stem}_trajectories.npz", **arrays)


def format_number(value, spec: str) -> str:
    """``value`` formatted with ``spec``, or ``-`` where it was not measured (``None``)."""
    return "-" if value is None else format(value, spec)
