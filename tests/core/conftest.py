"""Test helpers for ``core``: registers ``reference.py`` as the module ``core_reference``,
``jerk_reference.py`` as ``jerk_reference`` and ``support.py`` (the helpers that build
``core`` objects, which the references must not import) as ``core_support``.

Pytest runs with ``--import-mode=importlib``, so sibling modules of the tests are not on
``sys.path``. The helpers are loaded here, under names that cannot clash
with helpers of other test packages, before any test module of this folder is imported.
"""

import importlib.util
import sys
from pathlib import Path

_HELPERS = {
    "core_reference": "reference.py",
    "jerk_reference": "jerk_reference.py",
    "core_support": "support.py",
}

for _name, _file in _HELPERS.items():
    if _name not in sys.modules:
        _spec = importlib.util.spec_from_file_location(_name, Path(__file__).with_name(_file))
        _module = importlib.util.module_from_spec(_spec)
        sys.modules[_name] = _module
        _spec.loader.exec_module(_module)
