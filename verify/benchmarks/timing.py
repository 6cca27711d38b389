"""Timing primitives: robust statistics of repeated runs, a description of the machine, and
how loaded it was while they ran."""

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


def _busy_cpu_seconds() -> float | None:
    """CPU time every process of the machine has spent since boot [s], from ``/proc/stat``
    (user, nice, system, irq, softirq and steal: all but idle and iowait); ``None`` where
    there is no such file."""
    try:
        with open("/proc/stat", encoding="utf-8") as stat:
            ticks = [int(v) for v in stat.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    if len(ticks) < 8:
        return None
    user, nice, system, _idle, _iowait, irq, softirq, steal = ticks
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _own_cpu_seconds() -> float:
    """CPU time of this process and of its finished children [s]."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


class LoadMeter:
    """How loaded the machine is around a run, measured from its start to :meth:`result`:
    the 1-, 5- and 15-minute load averages before and after (``os.getloadavg``; the run
    itself adds about one runnable process to the second), and the share of all cores the
    *other* processes kept busy meanwhile (the machine's busy CPU time minus this process's,
    over wall time x cores; ``None`` without ``/proc/stat``)."""

    def __init__(self) -> None:
        self._wall = time.perf_counter()
        self._busy = _busy_cpu_seconds()
        self._own = _own_cpu_seconds()
        self._before = os.getloadavg()

    def result(self) -> dict:
        """``cores``, ``loadavg_before``, ``loadavg_after`` and ``others_cpu_share``."""
        cores = os.cpu_count() or 1
        wall = time.perf_counter() - self._wall
        busy = _busy_cpu_seconds()
        others = None
        if busy is not None and self._busy is not None and wall > 0:
            own = _own_cpu_seconds() - self._own
            others = max(0.0, busy - self._busy - own) / (wall * cores)
        return {
            "cores": cores,
            "loadavg_before": list(self._before),
            "loadavg_after": list(os.getloadavg()),
            "others_cpu_share": others,
        }
