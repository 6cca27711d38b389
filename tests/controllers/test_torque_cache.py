"""The on-disk cache of Algorithm 4 results."""

import numpy as np
import pinocchio as pin
import pytest

from controllers import torque_bounds_cache as cache
from core import torque


@pytest.fixture
def model():
    model = pin.buildSampleModelManipulator()
    model.velocityLimit = np.full(model.nv, 2.0)
    model.effortLimit = np.full(model.nv, 100.0)
    return model


def test_hit_returns_identical_arrays_without_recomputation(model, tmp_path, monkeypatch):
    first, hit = cache.cached_torque_acc_bounds(model, 300, seed=1, cache_dir=tmp_path)
    assert not hit
    assert len(list(tmp_path.glob("algorithm4-*.npz"))) == 1

    def forbidden(*args, **kwargs):
        raise AssertionError("recomputed despite a cache entry")

    monkeypatch.setattr(torque, "torque_acc_bounds", forbidden)
    again, hit = cache.cached_torque_acc_bounds(model, 300, seed=1, cache_dir=tmp_path)
    assert hit
    for name in ("lb", "ub", "lb_sample", "ub_sample", "tau_max"):
        np.testing.assert_array_equal(getattr(again, name), getattr(first, name))
    assert (again.n_samples, again.seed, again.seconds) == (300, 1, first.seconds)
    assert again.coupled_acc_max is None


def test_coupled_variant_round_trips(model, tmp_path):
    first, _ = cache.cached_torque_acc_bounds(model, 100, coupled_acc_max=1.5, cache_dir=tmp_path)
    again, hit = cache.cached_torque_acc_bounds(model, 100, coupled_acc_max=1.5, cache_dir=tmp_path)
    assert hit
    np.testing.assert_array_equal(again.coupled_acc_max, np.full(model.nv, 1.5))
    np.testing.assert_array_equal(again.ub, first.ub)


def test_key_depends_on_model_and_settings(model):
    key = cache.cache_key(model, 100, 0, None, None)
    assert key == cache.cache_key(model, 100, 0, model.effortLimit, None)
    others = {
        cache.cache_key(model, 101, 0, None, None),
        cache.cache_key(model, 100, 1, None, None),
        cache.cache_key(model, 100, 0, 99.0, None),
        cache.cache_key(model, 100, 0, None, 0.0),
    }
    heavier = model.copy()
    inertia = heavier.inertias[2]
    heavier.inertias[2] = pin.Inertia(inertia.mass * 1.01, inertia.lever, inertia.inertia)
    others.add(cache.cache_key(heavier, 100, 0, None, None))
    assert key not in others and len(others) == 5


def test_default_directory(monkeypatch, tmp_path):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path / "here"))
    assert cache.default_cache_dir() == tmp_path / "here"
    monkeypatch.delenv(cache.CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.default_cache_dir() == tmp_path / "viability-bounds"


def test_an_unwritable_cache_directory_computes_and_keeps_nothing(tmp_path):
    """A cache directory under a file (as with HOME=/dev/null) cannot be created: the
    estimate is computed, equal to the uncached one, and no entry is kept."""
    blocked = tmp_path / "file"
    blocked.write_text("not a directory")
    result, hit = cache.cached_arrays("x", "k", lambda: {"a": np.arange(3.0)}, blocked / "c")
    assert not hit
    np.testing.assert_array_equal(result["a"], [0.0, 1.0, 2.0])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
