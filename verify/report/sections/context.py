"""What every section builder gets: the loaded artifacts and where figures go."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..inputs import ReportInputs


@dataclass
class Context:
    """The inputs of a section builder."""

    inputs: ReportInputs
    fig_dir: Path
    log: Callable[[str], None] = print
    #: The titles of the sections that failed to build (for the overview).
    failed: list[str] = field(default_factory=list)

    def ref(self, name: str) -> str:
        """Path of a figure relative to the report."""
        return f"{self.fig_dir.name}/{name}"
