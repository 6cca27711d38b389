"""``benchmarks.json``: each timed entry beside a baseline timed in the same run, and how
loaded the machine was while they ran."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from verify.artifacts import registry
from verify.artifacts.base import OMIT_NONE, Artifact

#: A run is *loaded* when, per core, the 1-minute load average before it or the other
#: processes' share of the cores during it is above this: times are then longer and noisier
#: than on an idle machine, and a ratio may drop below 1 for that alone.
LOADED_PER_CORE = 0.5


@dataclass(frozen=True)
class MachineLoad:
    """The machine's load around the run (:class:`verify.benchmarks.timing.LoadMeter`):
    the 1-, 5- and 15-minute load averages before and after it (the run counts for about
    one process in the second), and the share of all cores other processes kept busy
    meanwhile (``None`` where it cannot be measured)."""

    cores: int
    loadavg_before: list[float]
    loadavg_after: list[float]
    others_cpu_share: float | None

    @property
    def before_per_core(self) -> float:
        """The 1-minute load average before the run, per core."""
        return self.loadavg_before[0] / max(self.cores, 1)

    @property
    def after_per_core(self) -> float:
        """The 1-minute load average after the run (the run included), per core."""
        return self.loadavg_after[0] / max(self.cores, 1)

    @property
    def loaded(self) -> bool:
        """Whether the run was loaded (:data:`LOADED_PER_CORE`)."""
        others = self.others_cpu_share
        return self.before_per_core > LOADED_PER_CORE or (
            others is not None and others > LOADED_PER_CORE
        )


@dataclass(frozen=True)
class BenchResults(Artifact):
    """What ``python -m verify bench`` measured: entries (with their baseline and ratio),
    scaling curves, the machine they ran on, whether it was a quick run and the machine's
    load meanwhile (absent from files written before it was recorded)."""

    SPEC = registry.BENCHMARKS

    machine: dict[str, Any]
    quick: bool
    entries: dict[str, dict[str, Any]]
    curves: dict[str, dict[str, Any]]
    load: MachineLoad | None = field(default=None, metadata=OMIT_NONE)

    def entry(self, name: str, key: str) -> Any:
        """``entries[name][key]``, ``None`` where the entry or the key is absent."""
        return self.entries.get(name, {}).get(key)
