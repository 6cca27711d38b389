"""The error bounds have one set of names in code; the config keys map to it once."""

import ast
import dataclasses
from pathlib import Path

import numpy as np

from core import ErrorBounds
from verify.models.robust.keys import ERROR_FIELDS, StateErrors, error_bounds, error_values
from verify.sets.definition import ParameterSet

ROOT = Path(__file__).resolve().parents[2]

#: Distinct values, so that a swapped mapping shows.
VALUES = {"accel_error": 0.5, "position_error": 1e-3, "velocity_error": 2e-2}


def names(cls) -> tuple[str, ...]:
    return tuple(field.name for field in dataclasses.fields(cls))


def test_verify_names_the_errors_as_core_does():
    """``StateErrors`` and the config-key map are written apart from ``core.ErrorBounds``: each
    must name the three errors as core does, in core's order (``E, eq, edq``: docs/errors.md)."""
    assert names(ErrorBounds) == ("ddq", "q", "dq")
    assert names(StateErrors) == names(ErrorBounds)
    assert tuple(ERROR_FIELDS.values()) == names(ErrorBounds)
    assert list(ERROR_FIELDS) == ["accel_error", "position_error", "velocity_error"]


def test_each_config_key_reaches_its_error_bound():
    params = ParameterSet("p", -1.0, 1.0, 1.0, 10.0, 0.01, **VALUES)
    expected = {"ddq": 0.5, "q": 1e-3, "dq": 2e-2}  # E, eq, edq: docs/errors.md
    assert error_values(params) == expected
    for name, value in expected.items():
        np.testing.assert_array_equal(getattr(error_bounds(params), name), [value])
    assert StateErrors.of(params) == StateErrors(**expected)


def test_no_module_reads_an_error_key_as_an_attribute():
    """Code reads the errors of a set by the core names (``StateErrors.of``, ``error_bounds``
    of :mod:`verify.models.robust.keys`, which maps the keys through ``ERROR_FIELDS``), so no
    module of the packages reads a config key as an attribute."""
    readers = set()
    for package in ("verify", "controllers"):
        for path in (ROOT / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, ast.Attribute) and node.attr in ERROR_FIELDS:
                    readers.add(path.relative_to(ROOT).as_posix())
    assert readers == set()
