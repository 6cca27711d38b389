"""``benchmarks.json``: each timed entry beside a baseline timed in the same run."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from verify.artifacts import registry
from verify.artifacts.base import Artifact


@dataclass(frozen=True)
class BenchResults(Artifact):
    """What ``python -m verify bench`` measured: entries (with their baseline and ratio),
    scaling curves and the machine they ran on."""

    SPEC = registry.BENCHMARKS

    machine: dict[str, Any]
    quick: bool
    entries: dict[str, dict[str, Any]]
    curves: dict[str, dict[str, Any]]

    def entry(self, name: str, key: str) -> Any:
        """``entries[name][key]``, ``None`` where the entry or the key is absent."""
        return self.entries.get(name, {}).get(key)
