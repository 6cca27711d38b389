"""Compile the kernel ahead of the first control step: every entry point, once per machine.

A process that finds no machine code for the package's sources in numba's disk cache
compiles each entry point on its first call (:class:`core.kernel.jit.Entry`), on the first
step of a controller started on a fresh machine (docs/results.md measures it).
:func:`warm_up` does it ahead of time, in the process that will control (so the step itself
loads nothing) or once at deployment (``python -m core.warm``, which fills the cache that
later processes load from; ``NUMBA_CACHE_DIR`` moves it).
"""

from __future__ import annotations

import time


def entries() -> list:
    """Every entry point of the kernel (:class:`core.kernel.jit.Entry`), in module order."""
    from core.jerk.kernel import batch as jerk_batch
    from core.kernel import batch, jit, parallel
    from core.velocity import kernel as velocity_kernel

    modules = (batch, parallel, jerk_batch, velocity_kernel)
    return [value for m in modules for value in vars(m).values() if isinstance(value, jit.Entry)]


def warm_up() -> dict[str, float]:
    """Compile (or load from the cache) every entry point; seconds taken by each, by name."""
    seconds = {}
    for entry in entries():
        start = time.perf_counter()
        entry.dispatcher  # noqa: B018 (the property compiles)
        seconds[entry.__name__] = time.perf_counter() - start
    return seconds


if __name__ == "__main__":
    taken = warm_up()
    print(f"core: {len(taken)} kernel entry points ready in {sum(taken.values()):.1f} s")
