"""On-disk cache of sampled estimates on a robot model: Algorithm 4 and the held-torque drift.

Algorithm 4 (:func:`core.torque.torque_acc_bounds`) with the paper's ``N = 1e6`` takes
seconds, and so does the drift estimate of :mod:`controllers.robust.torque_drift`; scenarios and the
report reuse the results. An entry is keyed by a SHA-256 of everything the result depends on:

* the model: joint types, placements, body inertias, position/velocity/effort limits and
  gravity, hashed bit for bit (:func:`model_fingerprint`);
* the settings of the estimate (for Algorithm 4: ``n_samples``, ``seed``, ``tau_max`` and
  ``coupled_acc_max``, the variant);
* :data:`CACHE_FORMAT`, bumped whenever a sampler or the stored fields change.

The directory is ``cache_dir`` if given, else ``$VIABILITY_BOUNDS_CACHE``, else
``$XDG_CACHE_HOME/viability-bounds`` (``~/.cache/viability-bounds`` without it). Entries are
``<kind>-<key>.npz`` files of named arrays (:func:`cached_arrays`), written atomically
(temporary file, then rename), so concurrent runs never read a partial entry; where the
directory cannot be written (an unwritable ``HOME``) the result is computed and not kept.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

from core import torque

#: Version of the entry layout and of the sampler it was produced with.
CACHE_FORMAT = 1
#: Environment variable overriding the default cache directory.
CACHE_ENV = "VIABILITY_BOUNDS_CACHE"


def default_cache_dir() -> Path:
    """``$VIABILITY_BOUNDS_CACHE``, else the user cache directory (XDG) / viability-bounds."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "viability-bounds"


def model_fingerprint(model: pin.Model) -> str:
    """SHA-256 of the model data Algorithm 4 depends on (bitwise on the floats)."""
    digest = hashlib.sha256()

    def add(*values) -> None:
        for value in values:
            digest.update(np.ascontiguousarray(value, dtype=float).tobytes())

    for joint_id in range(1, model.njoints):
        digest.update(f"{model.names[joint_id]}:{model.joints[joint_id].shortname()}".encode())
        digest.update(str(model.parents[joint_id]).encode())
        inertia = model.inertias[joint_id]
        add(model.jointPlacements[joint_id].homogeneous, inertia.mass, inertia.lever)
        add(inertia.inertia)
    add(model.lowerPositionLimit, model.upperPositionLimit, model.velocityLimit)
    add(model.effortLimit, model.armature, model.gravity.vector)
    return digest.hexdigest()


def settings_key(model: pin.Model, *settings: str) -> str:
    """Hex key of an estimate on ``model`` with the given settings (module docstring)."""
    text = "|".join([f"format={CACHE_FORMAT}", model_fingerprint(model), *settings])
    return hashlib.sha256(text.encode()).hexdigest()


def array_text(value) -> str:
    """A float array (or scalar) as exact text for a key: the hex of its bytes."""
    return np.ascontiguousarray(value, dtype=float).tobytes().hex()


def cache_key(model: pin.Model, n_samples: int, seed: int, tau_max, coupled_acc_max) -> str:
    """Hex key of one Algorithm 4 run (module docstring)."""
    tau_max = np.broadcast_to(
        np.array(model.effortLimit if tau_max is None else tau_max, dtype=float), (model.nv,)
    )
    coupled = (
        "paper"
        if coupled_acc_max is None
        else array_text(np.broadcast_to(np.array(coupled_acc_max, dtype=float), (model.nv,)))
    )
    return settings_key(
        model,
        f"n={int(n_samples)}",
        f"seed={int(seed)}",
        f"tau_max={array_text(tau_max)}",
        f"coupled={coupled}",
    )


def cached_arrays(
    kind: str, key: str, compute: Callable[[], dict[str, np.ndarray]], cache_dir=None
) -> tuple[dict[str, np.ndarray], bool]:
    """The named arrays of entry ``<kind>-<key>``, computed by ``compute()`` on a miss.

    Returns the arrays and whether they came from the cache.
    """
    path = Path(cache_dir or default_cache_dir()) / f"{kind}-{key}.npz"
    if path.exists():
        with np.load(path) as entry:
            return {name: entry[name] for name in entry.files}, True
    fields = compute()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, temporary = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    except OSError:  # an unwritable cache directory (HOME): the result is only not kept
        return fields, False
    try:
        with os.fdopen(fd, "wb") as file:
            np.savez(file, allow_pickle=False, **fields)
        os.replace(temporary, path)
    except OSError:
        Path(temporary).unlink(missing_ok=True)
    return fields, False


_ARRAYS = ("lb", "ub", "lb_sample", "ub_sample", "tau_max")
_SCALARS = ("n_samples", "seed", "seconds", "workers")


def _fields(result: torque.TorqueAccBounds) -> dict[str, np.ndarray]:
    fields = {name: np.asarray(getattr(result, name)) for name in (*_ARRAYS, *_SCALARS)}
    coupled = result.coupled_acc_max
    fields["coupled_acc_max"] = np.empty(0) if coupled is None else coupled
    return fields


def _result(fields: dict[str, np.ndarray]) -> torque.TorqueAccBounds:
    coupled = fields["coupled_acc_max"]
    return torque.TorqueAccBounds(
        **{name: fields[name] for name in _ARRAYS},
        coupled_acc_max=coupled if coupled.size else None,
        n_samples=int(fields["n_samples"]),
        seed=int(fields["seed"]),
        seconds=float(fields["seconds"]),
        workers=int(fields["workers"]),
    )


def cached_torque_acc_bounds(
    model: pin.Model,
    n_samples: int,
    *,
    tau_max=None,
    seed: int = 0,
    coupled_acc_max=None,
    workers: int = 1,
    cache_dir: Path | str | None = None,
) -> tuple[torque.TorqueAccBounds, bool]:
    """:func:`core.torque.torque_acc_bounds`, read from the cache when present.

    Returns the result (``seconds`` is that of the run that produced it) and whether it
    came from the cache. ``workers`` does not affect the result, hence not the key.
    """
    key = cache_key(model, n_samples, seed, tau_max, coupled_acc_max)

    def compute() -> dict[str, np.ndarray]:
        return _fields(
            torque.torque_acc_bounds(
                model,
                n_samples,
                tau_max=tau_max,
                seed=seed,
                coupled_acc_max=coupled_acc_max,
                workers=workers,
            )
        )

    fields, hit = cached_arrays("algorithm4", key, compute, cache_dir)
    return _result(fields), hit
