"""Benchmark of Algorithm 4 on the Baxter arm against a plain per-sample loop."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from controllers.robot import baxter_arm
from core.torque import parallel_workers, torque_acc_bounds

from .entries import Entry
from .timing import measure

#: The paper's figure: N = 1e6 samples in "about 5 minutes of computation time".
PAPER_SECONDS_PER_MILLION = 300.0


def plain_loop(model: pin.Model, n_samples: int, seed: int = 0):
    """Algorithm 4 as printed: one state at a time, one joint at a time."""
    rng = np.random.default_rng(seed)
    data = model.createData()
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    tau = model.effortLimit
    lb = np.full(model.nv, -np.inf)
    ub = np.full(model.nv, np.inf)
    for _ in range(n_samples):
        q = rng.uniform(lower, upper)
        dq = rng.uniform(-model.velocityLimit, model.velocityLimit)
        mass = pin.crba(model, data, q)
        bias = pin.nonLinearEffects(model, data, q, dq)
        for j in range(model.nv):
            ub[j] = min(ub[j], (tau[j] - bias[j]) / mass[j, j])
            lb[j] = max(lb[j], (-tau[j] - bias[j]) / mass[j, j])
    return lb, ub


def torque_bounds(quick: bool = False) -> Entry:
    """Samples per second of ``core.torque`` against the per-sample loop, same process."""
    model = baxter_arm()
    n_samples = 20_000 if quick else 1_000_000
    loop_samples = 2_000 if quick else 20_000
    workers = parallel_workers(n_samples)
    timing = measure(
        lambda: torque_acc_bounds(model, n_samples, workers=workers), repeats=3, min_time=0.0
    )
    loop = measure(lambda: plain_loop(model, loop_samples), repeats=3, min_time=0.0)
    per_million = timing.median / n_samples * 1e6
    return Entry(
        "torque_bounds",
        f"Algorithm 4 on the 7-DoF Baxter arm, N = {n_samples} (core.torque, all cores)",
        timing,
        n_samples,
        "sample",
        "per-sample loop of pinocchio.crba + nonLinearEffects",
        loop,
        loop_samples,
        extra={
            "seconds_per_million": per_million,
            "paper_seconds_per_million": PAPER_SECONDS_PER_MILLION,
            "speedup_over_paper": PAPER_SECONDS_PER_MILLION / per_million,
        },
    )
