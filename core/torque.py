"""Algorithm 4 (Estimate Acceleration Bounds From Torque Bounds), Section IV.

With the dynamics (30), ``tau = M(q) ddq + h(q, dq)``, the torque limit ``|tau_j| <= tau_max_j``
bounds the acceleration of joint ``j`` by

    (-tau_max_j - h_j - c_j) / M_jj  <=  ddq_j  <=  (tau_max_j - h_j - c_j) / M_jj,

where ``c_j = sum_{k != j} M_jk ddq_k`` is the coupling with the other joints. Algorithm 4
samples ``N`` states uniformly in the position box and the velocity box, takes ``c_j = 0``
(the other joints do not accelerate) and keeps, per joint, the tightest bound over the
samples: ``ub = min``, ``lb = max``. The result is a worst case over the samples, not over
the whole box, and it is empty (``lb > ub``) for a joint whose bias torque exceeds its limit
somewhere in the box, as gravity does at Baxter's shoulder ``right_s1``
(``docs/design.md``, "Algorithm 4 on Baxter").

The conservative variant (``coupled_acc_max=a``) assumes only ``|ddq_k| <= a_k`` for
``k != j`` and takes the worst coupling, ``|c_j| <= sum_{k != j} |M_jk| a_k``. For every
sampled state, any ``ddq`` with ``lb_j <= ddq_j <= ub_j`` and ``|ddq_k| <= a_k`` (``k != j``)
then needs ``|tau_j| <= tau_max_j``; for all joints jointly this holds once the resulting
bounds themselves satisfy ``max(|lb_k|, |ub_k|) <= a_k``
(:attr:`TorqueAccBounds.self_consistent`).

Sampling is reproducible by sample index: sample ``i`` consumes the ``2 n`` uniform doubles
number ``2 n i`` to ``2 n (i + 1) - 1`` of ``numpy.random.PCG64(seed)``, the first ``n`` for
``q`` and the last ``n`` for ``dq``. Chunks jump to their first sample with
``PCG64.advance``, so the result depends on ``(seed, n_samples)`` only, never on the chunk
size or the number of worker processes; ties are broken toward the lowest sample index.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from core.exceptions import BoundsError, InvalidLimitsError
from core.limits import FloatArray

#: Samples per chunk: the unit of work of a worker process and of the vectorised bookkeeping.
CHUNK_SIZE = 16384
#: Below this many samples a process pool costs more than it saves.
PARALLEL_MIN_SAMPLES = 200_000


@dataclass(frozen=True, eq=False)
class TorqueAccBounds:
    """Algorithm 4 with its provenance.

    Attributes:
        lb: Estimated lower acceleration bounds [rad/s^2], shape ``(n,)``.
        ub: Estimated upper acceleration bounds.
        lb_sample: Per joint, index of the sample that set ``lb`` (see :func:`sample_states`).
        ub_sample: Per joint, index of the sample that set ``ub``.
        tau_max: The torque limits used [N m].
        coupled_acc_max: ``a`` of the conservative variant, or ``None`` (the paper's variant).
        n_samples: Number of sampled states ``N``.
        seed: Seed of the sampler.
        seconds: Wall-clock time of the estimate.
        workers: Number of processes that evaluated the samples.
    """

    lb: np.ndarray
    ub: np.ndarray
    lb_sample: np.ndarray
    ub_sample: np.ndarray
    tau_max: np.ndarray
    coupled_acc_max: np.ndarray | None
    n_samples: int
    seed: int
    seconds: float
    workers: int

    @property
    def empty(self) -> np.ndarray:
        """Per joint, whether the estimated interval is empty (``lb > ub``)."""
        return self.lb > self.ub

    @property
    def empty_joints(self) -> list[int]:
        """Indices of the joints whose interval is empty."""
        return np.flatnonzero(self.empty).tolist()

    @property
    def self_consistent(self) -> bool:
        """Whether the conservative variant's assumption holds for its own output.

        True for the paper's variant (it assumes nothing about the other joints).
        """
        if self.coupled_acc_max is None:
            return True
        magnitude = np.maximum(np.abs(self.lb), np.abs(self.ub))
        return bool(np.all(~self.empty & (magnitude <= self.coupled_acc_max)))


def sample_states(
    model: pin.Model, start: int, count: int, seed: int = 0
) -> tuple[FloatArray, FloatArray]:
    """States ``start`` to ``start + count - 1`` of Algorithm 4's sampler, as ``(q, dq)``.

    ``q`` is uniform in ``[lowerPositionLimit, upperPositionLimit]`` and ``dq`` in
    ``[-velocityLimit, velocityLimit]``; each array has shape ``(count, nv)``.
    """
    lower, upper, dq_max = _state_box(model)
    n = lower.size
    bit_generator = np.random.PCG64(seed)
    bit_generator.advance(2 * n * start)
    u = np.random.Generator(bit_generator).random((count, 2 * n))
    q = lower + (upper - lower) * u[:, :n]
    dq = dq_max * (2.0 * u[:, n:] - 1.0)
    return q, dq


def _require(ok: np.ndarray, field: str, requirement: str, array: np.ndarray) -> None:
    """Raise :class:`InvalidLimitsError` for ``field`` at the first joint where ``ok`` fails."""
    bad = np.flatnonzero(~ok)
    if bad.size:
        j = int(bad[0])
        raise InvalidLimitsError(f"{field} {requirement}", field=field, joint=j, value=array[j])


def _state_box(model: pin.Model) -> tuple[FloatArray, FloatArray, FloatArray]:
    if model.nq != model.nv:
        raise InvalidLimitsError(
            f"Algorithm 4 needs nq == nv (revolute/prismatic joints), got {model}",
            field="model",
        )
    box = {
        name: np.array(getattr(model, name), dtype=float)
        for name in ("lowerPositionLimit", "upperPositionLimit", "velocityLimit")
    }
    for name, array in box.items():
        _require(
            np.isfinite(array),
            f"model.{name}",
            f"must be finite to sample states, got {array}",
            array,
        )
    return box["lowerPositionLimit"], box["upperPositionLimit"], box["velocityLimit"]


def _chunk_bounds(model, data, start, count, seed, tau_max, coupled_acc_max):
    """Algorithm 4 on one chunk: per-joint ``(lb, lb_index, ub, ub_index)`` over the chunk."""
    q, dq = sample_states(model, start, count, seed)
    n = q.shape[1]
    mass = np.empty((count, n, n))
    bias = np.empty((count, n))
    crba, bias_forces = pin.crba, pin.nonLinearEffects  # local names: the loop is the cost
    for i in range(count):
        mass[i] = crba(model, data, q[i])
        bias[i] = bias_forces(model, data, q[i], dq[i])
    # crba fills the upper triangle (the lower one is not guaranteed): symmetrise from it.
    mass = np.triu(mass) + np.swapaxes(np.triu(mass, 1), 1, 2)
    diagonal = np.diagonal(mass, axis1=1, axis2=2)
    coupling = 0.0
    if coupled_acc_max is not None:
        coupling = np.abs(mass) @ coupled_acc_max - diagonal * coupled_acc_max
    upper = (tau_max - bias - coupling) / diagonal
    lower = (-tau_max - bias + coupling) / diagonal
    joints = np.arange(n)
    ub_index = np.argmin(upper, axis=0)
    lb_index = np.argmax(lower, axis=0)
    return lower[lb_index, joints], start + lb_index, upper[ub_index, joints], start + ub_index


#: The model and its Data in a worker process (set once by :func:`_init_worker`).
_worker: tuple[pin.Model, pin.Data] | None = None


def _init_worker(model: pin.Model) -> None:
    global _worker
    _worker = (model, model.createData())


def _worker_chunk(args: tuple) -> tuple:
    assert _worker is not None, "worker not initialised"
    return _chunk_bounds(*_worker, *args)


def parallel_workers(n_samples: int) -> int:
    """The processes worth forking for ``n_samples``: every usable core once ``n_samples >=
    PARALLEL_MIN_SAMPLES``, else 1 (for a caller of :func:`torque_acc_bounds` that wants them)."""
    if n_samples < PARALLEL_MIN_SAMPLES:
        return 1
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def torque_acc_bounds(
    model: pin.Model,
    n_samples: int,
    *,
    tau_max: npt.ArrayLike | None = None,
    seed: int = 0,
    coupled_acc_max: npt.ArrayLike | None = None,
    workers: int = 1,
) -> TorqueAccBounds:
    """Algorithm 4 on a ``pinocchio.Model``, with the samples that set each bound.

    Args:
        model: Fixed-base model with finite position and velocity limits (``nq == nv``).
        n_samples: Number ``N`` of sampled states (positive).
        tau_max: Torque limits, scalar or shape ``(nv,)``; ``model.effortLimit`` by default.
        seed: Seed of the sampler (see the module docstring).
        coupled_acc_max: ``a`` of the conservative variant (scalar or ``(nv,)``), or ``None``
            for the paper's variant (other joints at zero acceleration).
        workers: Processes evaluating the chunks (forked, where the platform can fork); 1, the
            default, evaluates them in this process (:func:`parallel_workers` suggests a
            number). The result does not depend on it.

    Returns:
        :class:`TorqueAccBounds`; joints with ``lb > ub`` are flagged in ``empty``.
    """
    began = time.perf_counter()
    n_samples = int(n_samples)
    if n_samples <= 0:
        raise BoundsError(f"n_samples must be positive, got {n_samples}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise BoundsError(f"workers must be a positive integer, got {workers!r}")
    _state_box(model)
    tau_max = np.broadcast_to(
        np.array(model.effortLimit if tau_max is None else tau_max, dtype=float), (model.nv,)
    ).copy()
    _require(
        np.isfinite(tau_max) & (tau_max > 0.0),
        "tau_max",
        f"must be finite and positive, got {tau_max}",
        tau_max,
    )
    if coupled_acc_max is not None:
        coupled_acc_max = np.broadcast_to(np.array(coupled_acc_max, dtype=float), (model.nv,))
        _require(
            np.isfinite(coupled_acc_max) & (coupled_acc_max >= 0.0),
            "coupled_acc_max",
            f"must be finite and >= 0, got {coupled_acc_max}",
            coupled_acc_max,
        )
        coupled_acc_max = coupled_acc_max.copy()
    chunks = [
        (start, min(CHUNK_SIZE, n_samples - start), seed, tau_max, coupled_acc_max)
        for start in range(0, n_samples, CHUNK_SIZE)
    ]
    workers = min(workers, len(chunks))
    if workers > 1 and "fork" in multiprocessing.get_all_start_methods():
        # fork: the children need not re-import the caller's __main__ (``python -m verify``).
        context = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(workers, context, _init_worker, (model,)) as pool:
            results = list(pool.map(_worker_chunk, chunks))
    else:
        workers = 1
        data = model.createData()
        results = [_chunk_bounds(model, data, *chunk) for chunk in chunks]
    lb, lb_sample, ub, ub_sample = (np.stack(column) for column in zip(*results, strict=True))
    # Over chunks (in sample order), argmax/argmin return the first, i.e. lowest, index.
    joints = np.arange(model.nv)
    best_lb, best_ub = np.argmax(lb, axis=0), np.argmin(ub, axis=0)
    return TorqueAccBounds(
        lb=lb[best_lb, joints],
        ub=ub[best_ub, joints],
        lb_sample=lb_sample[best_lb, joints],
        ub_sample=ub_sample[best_ub, joints],
        tau_max=tau_max,
        coupled_acc_max=coupled_acc_max,
        n_samples=n_samples,
        seed=int(seed),
        seconds=time.perf_counter() - began,
        workers=workers,
    )


def acc_bounds_from_torque(
    model: pin.Model,
    n_samples: int,
    *,
    tau_max: npt.ArrayLike | None = None,
    seed: int = 0,
    **options: Any,
) -> tuple[FloatArray, FloatArray]:
    """Algorithm 4: ``(ddq_lb, ddq_ub)`` estimated from the torque limits (the core contract).

    Joints whose interval is empty keep ``lb > ub``; use :func:`torque_acc_bounds` to see
    which, and for ``coupled_acc_max`` and ``workers`` (accepted here as ``options`` too).
    """
    result = torque_acc_bounds(model, n_samples, tau_max=tau_max, seed=seed, **options)
    return result.lb, result.ub
