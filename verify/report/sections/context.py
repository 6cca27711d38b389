"""What every section builder gets: the loaded artifacts and where figures go."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..document import Figure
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

    def trajectory_figure(
        self, name: str, absent: list[str] | None, label: str, caption: str
    ) -> list[str | Figure]:
        """The blocks of a plot of methods' trajectories written to ``name``.

        ``absent``: the methods the plot lacks, or ``None`` if it was not drawn (no block).
        Otherwise the figure, then a line ``"<label>: no trajectory for ..."`` if any lack.
        """
        if absent is None:
            return []
        blocks: list[str | Figure] = [Figure(self.ref(name), caption)]
        if absent:
            blocks.append(f"{label}: no trajectory for {', '.join(absent)}.")
        return blocks
