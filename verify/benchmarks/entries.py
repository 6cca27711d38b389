"""Benchmark entries: a measured figure, its baseline from the same process, and their ratio."""

from __future__ import annotations

from dataclasses import dataclass, field

from .timing import Timing


@dataclass(frozen=True)
class Entry:
    """One line of ``benchmarks.json``.

    ``items`` is how many units of work (joint-states, samples, solves, steps) one call
    does, so that rates are comparable across entries; ``ratio`` is baseline / measured
    per item: above 1 the measured code is faster than its baseline.
    """

    name: str
    description: str
    timing: Timing
    items: int
    unit: str
    baseline_name: str
    baseline: Timing
    baseline_items: int
    extra: dict = field(default_factory=dict)

    @property
    def per_item(self) -> float:
        return self.timing.median / self.items

    @property
    def baseline_per_item(self) -> float:
        return self.baseline.median / self.baseline_items

    @property
    def ratio(self) -> float:
        return self.baseline_per_item / self.per_item

    def as_dict(self) -> dict:
        return {
            "description": self.description,
            "median": self.timing.median,
            "spread": self.timing.spread,
            "timing": self.timing.as_dict(),
            "items": self.items,
            "unit": self.unit,
            "seconds_per_item": self.per_item,
            "items_per_second": 1.0 / self.per_item,
            "baseline": {
                "name": self.baseline_name,
                "median": self.baseline.median,
                "items": self.baseline_items,
                "seconds_per_item": self.baseline_per_item,
                "timing": self.baseline.as_dict(),
            },
            "ratio": self.ratio,
            **self.extra,
        }
