"""Algorithm 4 for the Fig. 5 scenario: the torque limits it uses and its cached runs.

The torque limits are the URDF effort limits, except ``right_s1`` raised from 50 to 100 N m
(:data:`TORQUE_LIMIT_OVERRIDES`): with 50 N m, gravity at the shoulder exceeds the limit in
part of the state box, Algorithm 4 returns an empty interval for that joint and the arm
cannot even hold itself still there (``docs/design.md``, "Algorithm 4 on Baxter"). The real
Baxter balances that joint with springs that the URDF does not model. Results come from
:mod:`controllers.torque_bounds_cache`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from core.torque import TorqueAccBounds, parallel_workers

from ..robot import arm_joint_names
from ..torque_bounds_cache import cached_torque_acc_bounds

TORQUE_LIMIT_OVERRIDES = {"right_s1": 100.0}
#: Samples of Algorithm 4: the paper's N = 1e6, and a smaller run for --quick.
N_SAMPLES = 1_000_000
QUICK_N_SAMPLES = 50_000
SEED = 0


def torque_limits(model: pin.Model) -> np.ndarray:
    """The URDF effort limits with :data:`TORQUE_LIMIT_OVERRIDES` (module docstring)."""
    tau_max = np.array(model.effortLimit, dtype=float)
    names = list(model.names)
    for joint, value in TORQUE_LIMIT_OVERRIDES.items():
        tau_max[model.joints[names.index(joint)].idx_v] = value
    return tau_max


def algorithm4(
    model: pin.Model, tau_max, n_samples: int, cache_dir=None
) -> tuple[TorqueAccBounds, bool]:
    """Algorithm 4 (paper's variant, seed :data:`SEED`) through the on-disk cache, on
    :func:`core.torque.parallel_workers` processes."""
    return cached_torque_acc_bounds(
        model,
        n_samples,
        tau_max=tau_max,
        seed=SEED,
        workers=parallel_workers(n_samples),
        cache_dir=cache_dir,
    )


def algorithm4_summary(result: TorqueAccBounds, cached: bool) -> dict:
    """JSON view of an Algorithm 4 result, per joint by name."""
    names = arm_joint_names("right")
    return {
        "tau_max": dict(zip(names, result.tau_max.tolist(), strict=True)),
        "lb": dict(zip(names, result.lb.tolist(), strict=True)),
        "ub": dict(zip(names, result.ub.tolist(), strict=True)),
        "lb_sample": dict(zip(names, result.lb_sample.tolist(), strict=True)),
        "ub_sample": dict(zip(names, result.ub_sample.tolist(), strict=True)),
        "empty_joints": [names[j] for j in result.empty_joints],
        "samples": result.n_samples,
        "seed": result.seed,
        "seconds": result.seconds,
        "workers": result.workers,
        "from_cache": cached,
    }
