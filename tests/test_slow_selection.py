"""The ``slow`` selection of ``tests/conftest.py`` names files that exist."""

from __future__ import annotations

from tests.conftest import SLOW_MODULES, TESTS


def test_every_slow_module_exists():
    missing = sorted(m for m in SLOW_MODULES if not (TESTS / m).is_file())
    assert not missing, f"SLOW_MODULES names files that are gone: {missing}"
