"""Timing primitives: robust statistics of repeated runs and a description of the machine."""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Timing:
    """Seconds per call over ``repeats`` measurements of ``number`` calls each."""

    median: float
    q1: float
    q3: float
    minimum: float
    repeats: int
    number: int

    @property
    def spread(self) -> float:
        """Interquartile range relative to the median."""
        return (self.q3 - self.q1) / self.median if self.median > 0 else 0.0

    def as_dict(self) -> dict:
        return asdict(self) | {"spread": self.spread}

    @classmethod
    def from_samples(cls, samples: list[float], number: int = 1) -> Timing:
        """Statistics of measurements taken elsewhere (seconds per call, ``number`` calls each)."""
        q1, median, q3 = np.percentile(samples, [25, 50, 75])
        return cls(float(median), float(q1), float(q3), float(min(samples)), len(samples), number)


def measure(fn: Callable[[], object], *, repeats: int = 7, min_time: float = 0.05) -> Timing:
    """Time ``fn``: calibrate ``number`` so that one measurement lasts ``min_time``, then repeat."""
    fn()  # warm-up: caches, lazy imports, solver set-up
    number = 1
    while True:
        start = time.perf_counter()
        for _ in range(number):
            fn()
        elapsed = time.perf_counter() - start
        if elapsed >= min_time or number >= 1 << 20:
            break
        number *= max(2, int(min_time / max(elapsed, 1e-9)))
    samples = [elapsed / number]
    for _ in range(repeats - 1):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number)
    return Timing.from_samples(samples, number)


def machine() -> dict:
    """Processor, core count and library versions, recorded with every benchmark."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
    }
