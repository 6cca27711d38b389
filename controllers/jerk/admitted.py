"""What each method gives up or risks: its interval against the exact jerk-limited one.

At a state ``(q, dq, ddq_prev)`` of the jerk viability kernel the exact interval
``E = [lb*, ub*]`` (:func:`core.jerk_acc_bounds`) holds every acceleration from which all
limits can still be met forever. A method admitting ``M = [lb, ub]`` gives up
``E \\ M`` (commands that were safe) and risks ``M \\ E`` (commands after which a violation
is unavoidable). Over seeded states drawn uniformly in the limit box (position, velocity,
previous acceleration), kept where they are jerk viable and ``E`` is wider than
:data:`MIN_WIDTH`, per joint:

* ``admitted_share``: the mean of ``|M ∩ E| / |E|``;
* ``unsafe_share``: the share of states where ``M`` reaches beyond ``E`` by more than
  :data:`UNSAFE_TOLERANCE`;

recorded as the typed :class:`~controllers.scenarios.metrics.AdmittedShare`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import core
from core import JointLimits

from ..scenarios.metrics import AdmittedShare
from .providers import JerkMethod

#: Exact intervals narrower than this [rad/s^2] are left out (a share of a point is 0/0).
MIN_WIDTH = 1e-9
#: ``M`` beyond ``E`` by more than this [rad/s^2] admits an unsafe command.
UNSAFE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class SampledStates:
    """Jerk-viable states, ``(count, n)`` each, and the mask of the joint-states kept, with
    the exact interval at each."""

    q: np.ndarray
    dq: np.ndarray
    ddq_prev: np.ndarray
    kept: np.ndarray
    exact_lb: np.ndarray
    exact_ub: np.ndarray


def sample_states(limits: JointLimits, dt: float, count: int, seed: int) -> SampledStates:
    """``count`` states per joint, uniform in the limit box, seeded (``numpy.random.PCG64``)."""
    if count < 1:
        raise ValueError(f"count must be at least 1, got {count}")
    rng = np.random.Generator(np.random.PCG64(seed))
    shape = (count, limits.n_joints)
    q = rng.uniform(limits.q_min, limits.q_max, shape)
    dq = rng.uniform(-limits.dq_max, limits.dq_max, shape)
    ddq_prev = rng.uniform(limits.ddq_min, limits.ddq_max, shape)
    lb, ub = core.jerk_acc_bounds(q, dq, ddq_prev, limits, dt)
    viable = np.asarray(core.is_jerk_viable(q, dq, ddq_prev, limits, dt))
    return SampledStates(q, dq, ddq_prev, viable & (ub - lb > MIN_WIDTH), lb, ub)


def admitted_share(method: JerkMethod, states: SampledStates) -> AdmittedShare | None:
    """``method``'s shares over ``states``; ``None`` for a method without an interval."""
    interval = method.interval(states.q, states.dq, states.ddq_prev)
    if interval is None:
        return None
    lb, ub, _ = interval
    kept = states.kept
    overlap = np.minimum(ub, states.exact_ub) - np.maximum(lb, states.exact_lb)
    width = states.exact_ub - states.exact_lb
    share = np.divide(np.clip(overlap, 0.0, None), width, out=np.zeros_like(width), where=kept)
    beyond = (lb < states.exact_lb - UNSAFE_TOLERANCE) | (ub > states.exact_ub + UNSAFE_TOLERANCE)
    counts = kept.sum(axis=0)
    share, beyond = np.where(kept, share, 0.0), np.where(kept, beyond, 0.0)
    total = max(int(counts.sum()), 1)
    return AdmittedShare(
        states=int(counts.sum()),
        admitted_share=float(share.sum() / total),
        unsafe_share=float(beyond.sum() / total),
        per_joint_admitted_share=(share.sum(axis=0) / np.maximum(counts, 1)).tolist(),
        per_joint_unsafe_share=(beyond.sum(axis=0) / np.maximum(counts, 1)).tolist(),
    )
